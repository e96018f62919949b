/**
 * Status panel (hand_teleop_msgs/TeleopStatus on /teleop/status, SModelRobotInput), the control
 * panels (mode buttons -> /system_mode, software stop -> /teleop/software_stop, gripper ->
 * /teleop/gripper_command) and grasp feedback (alert + WebAudio cue). Every button shows the state
 * the robot side reports, never the one it asked for: a click only marks it data-pending="true", and
 * a command that cannot be sent (bridge down) is marked data-sent="false" with "not sent" at once.
 *
 * The software stop is a latch: STOP (button, Esc, or Space outside text fields) only ever publishes
 * true; releasing it (publishing false) takes holding "release" for RELEASE_HOLD_MS.
 */
import { state, guard, setText, bytes } from './state.js';
import { ageText } from './freshness.js';
import { ALARM_EVENTS } from './vocabulary.js';   // recent_events names that are limits/faults

const PENDING_TIMEOUT_MS = 5000;
export const RELEASE_HOLD_MS = 1000;
const STOP_TEXT = { released: 'released: the arm follows the hand', stopping: 'STOP engaged, arm braking',
  stopped: 'STOPPED: arm at rest' };

/** Focus in a field where Space types text (Space then does not stop the arm). */
function typingIn(el) {
  if (!el) return false;
  if (el.isContentEditable || el.tagName === 'TEXTAREA') return true;
  return el.tagName === 'INPUT' && ['text', 'search', 'number', 'email', 'password', 'url', 'tel'].includes(el.type);
}

function markPending(button) {
  button.dataset.pending = 'true';
  clearTimeout(button._pendingTimer);
  button._pendingTimer = setTimeout(() => { button.dataset.pending = 'false'; }, PENDING_TIMEOUT_MS);
}

function clearPending(button) {
  clearTimeout(button._pendingTimer);
  button.dataset.pending = 'false';
}

/** publish() (true when sent) for `button`: pending when sent, "not sent" (data-sent="false") otherwise. */
function sendFrom(button, publish) {
  const sent = publish();
  button.dataset.sent = String(sent);
  if (sent) markPending(button);
  else clearPending(button);
  state.commandsNotSent += sent ? 0 : 1;
  return sent;
}

/** Short two-tone cue; the AudioContext is created/resumed on the first user gesture (browsers
 * keep it suspended before one, e.g. headless Chromium), so a cue before that is counted, not heard. */
class Cue {
  constructor() {
    this.ctx = null;
    const unlock = guard('audio unlock', () => this.unlock());
    document.addEventListener('pointerdown', unlock, { capture: true });
    document.addEventListener('keydown', unlock, { capture: true });
  }

  unlock() {
    const Ctx = window.AudioContext || window.webkitAudioContext;
    if (!Ctx) return;
    if (!this.ctx) this.ctx = new Ctx();
    if (this.ctx.state === 'suspended') this.ctx.resume().catch(() => {});
  }

  play() {
    state.cuePlayed += 1;
    const ctx = this.ctx;
    if (!ctx || ctx.state !== 'running') return false;
    const t0 = ctx.currentTime;
    [[880, 0], [1320, 0.12]].forEach(([freq, dt]) => {
      const osc = ctx.createOscillator();
      const gain = ctx.createGain();
      osc.frequency.value = freq;
      gain.gain.setValueAtTime(0.0001, t0 + dt);
      gain.gain.exponentialRampToValueAtTime(0.25, t0 + dt + 0.01);
      gain.gain.exponentialRampToValueAtTime(0.0001, t0 + dt + 0.1);
      osc.connect(gain).connect(ctx.destination);
      osc.start(t0 + dt);
      osc.stop(t0 + dt + 0.11);
    });
    return true;
  }
}

export class Panels {
  /** onGripper(msg): also told of each /SModelRobotInput (the 3-D view's fingers), so the page
   * holds a single subscription to it. */
  constructor(bridge, freshness, timeouts, onGripper = null) {
    this.freshness = freshness;
    this.onGripperHook = onGripper ? guard('gripper state', onGripper) : null;
    this.bridge = bridge;
    this.cue = new Cue();
    this.lastContacts = null;
    this.modeButtons = Array.from(document.querySelectorAll('button.mode'));
    this.stopButton = document.getElementById('btn-stop');
    this.gripButtons = Array.from(document.querySelectorAll('button.grip'));
    this.alert = document.getElementById('grasp-alert');
    this.releaseButton = document.getElementById('btn-release');
    this.controlNote = document.getElementById('control-note');

    for (const b of this.modeButtons) {
      b.addEventListener('click', guard('mode button', () => {
        this.note(b, sendFrom(b, () => this.bridge.publish('/system_mode', 'std_msgs/String', { data: b.dataset.mode })));
      }));
    }
    for (const b of this.gripButtons) {
      b.addEventListener('click', guard('gripper button', () => {
        this.note(b, sendFrom(b, () => this.bridge.publish('/teleop/gripper_command', 'std_msgs/String',
          { data: b.dataset.command })));
      }));
    }
    this.stopButton.addEventListener('click', guard('stop button', () => this.engageStop('button')));
    window.addEventListener('keydown', guard('stop keys', (e) => {
      const space = e.key === ' ' && !typingIn(document.activeElement);
      if (e.key !== 'Escape' && !space) return;
      e.preventDefault();                 // Space neither scrolls nor presses the focused button
      e.stopPropagation();
      if (!e.repeat) this.engageStop(e.key === ' ' ? 'Space' : 'Esc');
    }), { capture: true });
    window.addEventListener('keyup', guard('stop keys', (e) => {
      if (e.key === ' ' && !typingIn(document.activeElement)) e.preventDefault();
    }), { capture: true });
    this._bindRelease();

    bridge.subscribe('/system_mode', 'std_msgs/String', {}, (m) => this.onMode(m));
    bridge.subscribe('/teleop/status', 'hand_teleop_msgs/TeleopStatus', { queue_length: 1 }, (m) => {
      freshness.seen('status');
      this.onStatus(m);
    });
    bridge.subscribe('/SModelRobotInput', 'hand_teleop_msgs/SModel_robot_input', { throttle_rate: 100, queue_length: 1 },
      (m) => {
        freshness.seen('gripper');
        this.onGripper(m);
      });
    freshness.add('status', timeouts.status, (age, stale) => this.showStatusAge(age, stale));
    freshness.add('gripper', timeouts.gripper, (age, stale) => this.showGripperAge(age, stale));
  }

  /** STOP: publishes true (every time; the arm nodes latch it). `how`: button | Esc | Space. */
  engageStop(how) {
    const b = this.stopButton;
    this._endHold();                      // a release being held is abandoned: STOP wins
    b.dataset.requested = 'true';
    const sent = sendFrom(b, () => this.bridge.publish('/teleop/software_stop', 'std_msgs/Bool', { data: true }));
    state.stopRequests.push({ how, sent, at: performance.now() });
    if (state.stopRequests.length > 50) state.stopRequests.shift();
    this.stopNote = sent ? null : `STOP NOT SENT (${how}): no bridge connection`;
    this.showStop();
  }

  /** Releasing publishes false only after RELEASE_HOLD_MS of holding the release button (pointer, or
   * Enter while it has focus); letting go earlier, or a click, does nothing but say so. */
  _bindRelease() {
    const r = this.releaseButton;
    const start = guard('release hold', () => {
      if (r.disabled || this.holdTimer) return;
      r.classList.add('holding');
      this.holdTimer = setTimeout(guard('release', () => {
        this.holdTimer = null;
        r.classList.remove('holding');
        this.stopButton.dataset.requested = 'false';
        const sent = sendFrom(r, () => this.bridge.publish('/teleop/software_stop', 'std_msgs/Bool', { data: false }));
        this.stopNote = sent ? 'release sent, waiting for the arm nodes' : 'RELEASE NOT SENT: no bridge connection';
        this.showStop();
      }), RELEASE_HOLD_MS);
    });
    const cancel = guard('release hold', () => {
      if (!this._endHold()) return;
      this.stopNote = `not released: hold the button for ${RELEASE_HOLD_MS / 1000} s`;
      this.showStop();
    });
    r.addEventListener('pointerdown', (e) => { if (e.button === 0) start(); });
    for (const ev of ['pointerup', 'pointerleave', 'pointercancel', 'blur']) r.addEventListener(ev, cancel);
    r.addEventListener('keydown', (e) => { if (e.key === 'Enter') { e.preventDefault(); if (!e.repeat) start(); } });
    r.addEventListener('keyup', (e) => { if (e.key === 'Enter') cancel(); });
  }

  /** Ends a release hold before its time; true when one was in progress. */
  _endHold() {
    if (!this.holdTimer) return false;
    clearTimeout(this.holdTimer);
    this.holdTimer = null;
    this.releaseButton.classList.remove('holding');
    return true;
  }

  /** Shows `sent` of a mode/gripper command in the control panel's note line. */
  note(button, sent) {
    this.controlNote.textContent = sent ? '' : `not sent: ${button.textContent} (no bridge connection)`;
    this.controlNote.className = sent ? 'small' : 'small err';
  }

  onMode(msg) {
    state.mode = msg.data;
    for (const b of this.modeButtons) {
      const on = b.dataset.mode === msg.data;
      b.classList.toggle('active', on);
      b.dataset.confirmed = String(on);
      if (on) clearPending(b);
    }
  }

  onStatus(s) {
    state.status = s;
    const on = (flag) => (flag ? 'on' : '');
    setText('status-mode', s.mode || '(none yet)');
    setText('status-clutch', s.clutch_engaged ? 'ENGAGED' : 'released', on(s.clutch_engaged));
    setText('status-hand', s.hand_present ? 'present' : 'absent', on(s.hand_present));
    setText('status-input-age', s.input_age < 0 ? 'never' : `${(s.input_age * 1000).toFixed(0)} ms`,
      s.input_age > 0.2 && s.hand_present ? 'alarm' : '');
    const recent = s.recent_events || [];
    setText('status-events', `limit ${s.limit_events} \u00b7 singularity ${s.singularity_events} \u00b7 stale ${s.stale_events}`
      + (recent.length ? ` \u2014 now: ${recent.join(', ')}` : ''), recent.some((e) => ALARM_EVENTS.has(e)) ? 'alarm' : '');
    const pos = bytes(s.gripper_position);
    setText('status-gripper', `${s.gripper_activated ? 'activated' : 'not activated'} \u00b7 gPO A/B/C ${pos.join(' / ') || '?'}`,
      on(s.gripper_activated));
    setText('status-object', `${s.object_detected ? 'CONTACT' : 'no contact'} \u00b7 ${s.grasp_contacts} grasp${s.grasp_contacts === 1 ? '' : 's'}`,
      on(s.object_detected));
    setText('status-latency', s.latency_p50_ms < 0 ? 'no commands yet'
      : `p50 ${s.latency_p50_ms.toFixed(1)} ms \u00b7 p99 ${s.latency_p99_ms.toFixed(1)} ms`);

    if (this.stopButton.dataset.requested === String(!!s.software_stop)) clearPending(this.stopButton);
    if (!s.software_stop) {
      clearPending(this.releaseButton);
      if (this.stopNote && this.stopNote.startsWith('release sent')) this.stopNote = null;
    }

    this.showStop();

    // Grasp feedback: shown while in contact; a cue on each new rising edge counted by the status node.
    this.alert.hidden = !s.object_detected;
    this.alert.dataset.active = String(!!s.object_detected);
    const n = s.grasp_contacts;
    if (this.lastContacts !== null && n > this.lastContacts) {
      this.cue.play();
      this.alert.classList.remove('flash');
      void this.alert.offsetWidth;   // restart the flash animation
      this.alert.classList.add('flash');
    }
    this.lastContacts = n;            // also re-bases when the status node restarted (n dropped)
  }

  /** The stop as the robot side reports it: released | stopping (engaged, arm still moving) |
   * stopped (engaged, at rest), or unknown while /teleop/status is missing or stale. */
  showStop() {
    const s = state.status;
    const fresh = s && !this.freshness.isStale('status');
    const st = !fresh ? 'unknown' : (!s.software_stop ? 'released' : (s.arm_at_rest ? 'stopped' : 'stopping'));
    this.stopButton.dataset.state = st;
    this.releaseButton.disabled = st === 'released';
    setText('stop-text', st === 'unknown' ? `stop state unknown: ${s ? 'status stale' : 'no status yet'}` : STOP_TEXT[st],
      st === 'released' ? 'dim' : '');
    const note = this.stopNote || '';
    setText('stop-note', note, note.includes('NOT SENT') ? 'err' : 'dim');
  }

  showStatusAge(age, stale) {
    setText('status-age', age === null ? 'no status yet' : (stale ? `STALE (${ageText(age)} old)` : ageText(age)),
      stale ? 'err' : 'dim');
    const panel = document.getElementById('status-panel');
    if (panel.dataset.stale !== String(stale)) {
      panel.dataset.stale = String(stale);
      this.showStop();
    }
  }

  showGripperAge(age, stale) {
    setText('gripper-age', age === null ? 'no /SModelRobotInput yet' : (stale ? `STALE (${ageText(age)} old)` : ageText(age)),
      stale ? 'err' : 'dim');
    // The status panel's gripper values are the gripper's, relayed by teleop_status_node: stale with it.
    for (const id of ['gripper-group', 'status-gripper', 'status-object', 'grasp-alert']) {
      document.getElementById(id).dataset.stale = String(stale);
    }
  }

  onGripper(g) {
    state.gripper = g;
    const activated = g.gACT === 1 && g.gIMC === 3;
    const fault = g.gFLT >= 0x0d;
    const moving = g.gGTO === 1 && [g.gDTA, g.gDTB, g.gDTC].some((d) => d === 0);
    const wantsClosed = g.gPRA >= 128;
    const states = {
      activate: fault ? 'fault' : (g.gACT !== 1 ? 'inactive' : (activated ? 'active' : 'activating')),
      open: activated && !wantsClosed ? (moving ? 'opening' : 'open') : 'off',
      close: activated && wantsClosed ? (moving ? 'closing' : 'closed') : 'off',
      reset: g.gACT === 0 ? 'done' : 'off',
    };
    const confirmed = { activate: 'active', open: 'open', close: 'closed', reset: 'done' };
    for (const b of this.gripButtons) {
      const cmd = b.dataset.command;
      b.dataset.state = states[cmd];
      if (states[cmd] === confirmed[cmd]) clearPending(b);
    }
    const hex = (v) => `0x${Number(v).toString(16).padStart(2, '0')}`;
    setText('gripper-regs', `gACT ${g.gACT} gIMC ${g.gIMC} gSTA ${g.gSTA} gDT ${g.gDTA}${g.gDTB}${g.gDTC} `
      + `gPO ${g.gPOA}/${g.gPOB}/${g.gPOC} gFLT ${hex(g.gFLT)}`, 'dim mono');
    if (this.onGripperHook) this.onGripperHook(g);
  }
}
