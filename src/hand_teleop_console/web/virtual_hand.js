/**
 * Virtual hand for users without a Leap: the panel (pad, sliders, keys) sets the palm target,
 * orientation and grab strength; vhand_worker.js publishes hand_teleop_msgs/Human_Orion on
 * /leap_motion_input from them at ~vhand_rate Hz while "enable" is ticked (off by default).
 * Reaching moves the arm only while grab >= c1 (a closed fist engages the clutch).
 */
import { state, guard, setText, reportError } from './state.js';

const PAD_RANGE = { x: 0.25, z: 0.2 }; // m, half-extent of the pad around the home position
const HEIGHT_RANGE = 0.25;             // m, +- around the home height
const STEP = 0.01;                     // m per key press / wheel notch
const FIST_KEYS = new Set(['f', 'F']);  // held on the focused pad = fist (Space is the page's STOP key)
const HOMES = { left: [-0.12, 1.0, 0.35], right: [0.12, 1.0, 0.35] };  // Unity m (PlanParams.palm_home)

export class VirtualHand {
  constructor(bridgeUrl, config) {
    this.side = config.vhand_hand === 'right' ? 'right' : 'left';
    this.rate = config.vhand_rate_hz || 90;
    this.home = HOMES[this.side].slice();
    this.target = this.home.slice();
    this.palm = this.home.slice();
    this.clutchKey = false;
    this.c1 = 0.9;
    this.el = (id) => document.getElementById(id);
    this.panel = this.el('vhand-panel');
    this.enable = this.el('vhand-enable');
    this.present = this.el('vhand-present');
    this.grab = this.el('vhand-grab');
    this.clutch = this.el('vhand-clutch');
    this.pad = this.el('vhand-pad');
    this.enable.checked = !!config.virtual_hand;

    this.worker = new Worker('/vhand_worker.js');
    this.worker.onerror = (e) => { e.preventDefault(); reportError('virtual hand worker', e.message || 'failed'); };
    this.worker.onmessage = guard('virtual hand report', (ev) => this._onWorker(ev.data));
    this.worker.postMessage({ type: 'config', url: bridgeUrl, rate: this.rate, side: this.side, home: this.home });

    const changed = guard('virtual hand', () => this._changed());
    for (const id of ['vhand-enable', 'vhand-present', 'vhand-clutch']) this.el(id).addEventListener('change', changed);
    for (const id of ['vhand-grab', 'vhand-yaw', 'vhand-pitch', 'vhand-roll']) this.el(id).addEventListener('input', changed);
    this._bindPad();
    this._changed();
  }

  /** Untick "enable" (e.g. a session replay started: two sources on /leap_motion_input fight). */
  disable(reason) {
    if (!this.enable.checked) return;
    this.enable.checked = false;
    this._changed();
    setText('vhand-info', `disabled: ${reason}`);
  }

  setClutchThreshold(c1) {
    if (typeof c1 === 'number' && c1 > 0 && c1 <= 1) this.c1 = c1;
    this._changed();
  }

  grabStrength() {
    const slider = Number(this.grab.value);
    const fist = Math.min(1, Math.max(0.97, this.c1 + 0.03));   // a closed fist, clearly above c1
    return this.clutch.checked || this.clutchKey ? Math.max(slider, fist) : slider;
  }

  _bindPad() {
    const pad = this.pad;
    let last = null;
    pad.addEventListener('pointerdown', guard('pad', (e) => {
      last = [e.clientX, e.clientY];
      pad.setPointerCapture?.(e.pointerId);
      pad.focus();
    }));
    pad.addEventListener('pointermove', guard('pad', (e) => {
      if (!last || !(e.buttons & 1)) { last = null; return; }
      const sx = (2 * PAD_RANGE.x) / (pad.clientWidth || 260);
      const sz = (2 * PAD_RANGE.z) / (pad.clientHeight || 200);
      this._move(0, (e.clientX - last[0]) * sx);
      this._move(2, -(e.clientY - last[1]) * sz);   // screen up = operator forward (+z)
      last = [e.clientX, e.clientY];
    }));
    const up = () => { last = null; };
    pad.addEventListener('pointerup', up);
    pad.addEventListener('pointercancel', up);
    pad.addEventListener('wheel', guard('pad', (e) => {
      e.preventDefault();
      this._move(1, e.deltaY < 0 ? STEP : -STEP);
    }), { passive: false });
    pad.addEventListener('keydown', guard('pad keys', (e) => {
      const moves = { ArrowLeft: [0, -STEP], ArrowRight: [0, STEP], ArrowUp: [2, STEP], ArrowDown: [2, -STEP],
        PageUp: [1, STEP], PageDown: [1, -STEP] };
      if (moves[e.key]) { this._move(...moves[e.key]); e.preventDefault(); }
      if (FIST_KEYS.has(e.key)) { this.clutchKey = true; e.preventDefault(); this._changed(); }
    }));
    pad.addEventListener('keyup', guard('pad keys', (e) => {
      if (FIST_KEYS.has(e.key)) { this.clutchKey = false; this._changed(); }
    }));
    pad.addEventListener('blur', guard('pad', () => { this.clutchKey = false; this._changed(); }));
  }

  _move(axis, delta) {
    const range = axis === 1 ? HEIGHT_RANGE : (axis === 0 ? PAD_RANGE.x : PAD_RANGE.z);
    const v = this.target[axis] + delta;
    this.target[axis] = Math.min(this.home[axis] + range, Math.max(this.home[axis] - range, v));
    this._changed();
  }

  /** Send the current input to the worker and redraw the panel. */
  _changed() {
    const grab = this.grabStrength();
    const rad = (id) => (Number(this.el(id).value) * Math.PI) / 180;
    this.worker.postMessage({ type: 'input', enabled: this.enable.checked, present: this.present.checked,
      target: this.target.slice(), grab, rpy: [rad('vhand-yaw'), rad('vhand-pitch'), rad('vhand-roll')] });
    this.panel.dataset.enabled = String(this.enable.checked);
    setText('vhand-grab-value', grab.toFixed(2));
    const dot = this.el('vhand-dot');
    dot.style.left = `${50 + (50 * (this.target[0] - this.home[0])) / PAD_RANGE.x}%`;
    dot.style.top = `${50 - (50 * (this.target[2] - this.home[2])) / PAD_RANGE.z}%`;
    dot.dataset.fist = String(grab >= this.c1);
    this.el('vhand-height-bar').style.height = `${50 + (50 * (this.target[1] - this.home[1])) / HEIGHT_RANGE}%`;
    setText('vhand-info', `${this.side} hand \u00b7 ${this.enable.checked ? `publishing at ${this.rate} Hz` : 'not publishing'}`
      + ` \u00b7 reaching clutch engages at grab \u2265 ${this.c1.toFixed(2)}`
      + (grab >= this.c1 ? ' \u2014 FIST (arm follows in reaching mode)' : ''));
    this._showPalm();
  }

  _onWorker(m) {
    if (m.type === 'error') { reportError('virtual hand', m.text); return; }
    state.vhandPublished = m.published;
    state.vhandRateHz = m.rateHz;
    state.vhandMaxGapMs = m.maxGapMs;
    state.vhandConnected = m.connected;
    if (m.palm) this.palm = m.palm;
    this._showPalm();
  }

  _showPalm() {
    const f = (v) => v.toFixed(3);
    setText('vhand-readout', `palm (Unity m) x ${f(this.palm[0])} y ${f(this.palm[1])} z ${f(this.palm[2])}`
      + ` \u00b7 sent ${state.vhandPublished}` + (this.enable.checked && state.vhandRateHz ? ` (${state.vhandRateHz.toFixed(0)} Hz)` : ''));
  }
}
