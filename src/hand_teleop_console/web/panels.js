/**
 * Status panel (hand_teleop_msgs/TeleopStatus on /teleop/status, SModelRobotInput), the control
 * panels (mode buttons -> /system_mode, software stop -> /teleop/software_stop, gripper ->
 * /teleop/gripper_command) and grasp feedback (alert + WebAudio cue). Every button shows the state
 * the robot side reports, never the one it asked for: a click only marks it data-pending="true".
 */
import { state, guard, setText, bytes } from './state.js';

const PENDING_TIMEOUT_MS = 5000;
const STATUS_STALE_S = 1.0;
// recent_events names that are limits/faults (teleop_status.py categories); others are informative.
const ALARM_EVENTS = new Set(['velocity_limit', 'joint_limit', 'workspace', 'tracking_limit', 'rejected', 'singularity',
  'stale_hand', 'stale_joint_states', 'bad_joint_states', 'gripper_command_ignored']);

function markPending(button) {
  button.dataset.pending = 'true';
  clearTimeout(button._pendingTimer);
  button._pendingTimer = setTimeout(() => { button.dataset.pending = 'false'; }, PENDING_TIMEOUT_MS);
}

function clearPending(button) {
  clearTimeout(button._pendingTimer);
  button.dataset.pending = 'false';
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
  constructor(bridge, onGripper = null) {
    this.onGripperHook = onGripper ? guard('gripper state', onGripper) : null;
    this.bridge = bridge;
    this.cue = new Cue();
    this.lastContacts = null;
    this.statusAt = null;
    this.modeButtons = Array.from(document.querySelectorAll('button.mode'));
    this.stopButton = document.getElementById('btn-stop');
    this.gripButtons = Array.from(document.querySelectorAll('button.grip'));
    this.alert = document.getElementById('grasp-alert');

    for (const b of this.modeButtons) {
      b.addEventListener('click', guard('mode button', () => {
        if (this.bridge.publish('/system_mode', 'std_msgs/String', { data: b.dataset.mode })) markPending(b);
      }));
    }
    this.stopButton.addEventListener('click', guard('stop button', () => {
      const engage = this.stopButton.dataset.state === 'released';
      if (this.bridge.publish('/teleop/software_stop', 'std_msgs/Bool', { data: engage })) {
        this.stopButton.dataset.requested = String(engage);
        markPending(this.stopButton);
      }
    }));
    for (const b of this.gripButtons) {
      b.addEventListener('click', guard('gripper button', () => {
        if (this.bridge.publish('/teleop/gripper_command', 'std_msgs/String', { data: b.dataset.command })) markPending(b);
      }));
    }

    bridge.subscribe('/system_mode', 'std_msgs/String', {}, (m) => this.onMode(m));
    bridge.subscribe('/teleop/status', 'hand_teleop_msgs/TeleopStatus', { queue_length: 1 }, (m) => this.onStatus(m));
    bridge.subscribe('/SModelRobotInput', 'hand_teleop_msgs/SModel_robot_input', { throttle_rate: 100, queue_length: 1 },
      (m) => this.onGripper(m));
    setInterval(guard('status age', () => this.showStatusAge()), 500);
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
    this.statusAt = performance.now();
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

    // Software stop: released | stopping (engaged, arm still moving) | stopped (engaged, at rest).
    const st = !s.software_stop ? 'released' : (s.arm_at_rest ? 'stopped' : 'stopping');
    const b = this.stopButton;
    b.dataset.state = st;
    b.textContent = st === 'released' ? 'STOP ARM' : 'RELEASE STOP';
    setText('stop-text', { released: 'released: the arm follows the hand',
      stopping: 'stop engaged, arm braking', stopped: 'STOPPED: arm at rest' }[st]);
    if (b.dataset.requested === String(!!s.software_stop)) clearPending(b);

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

  showStatusAge() {
    if (this.statusAt === null) return;
    const age = (performance.now() - this.statusAt) / 1000;
    setText('status-age', age > STATUS_STALE_S ? `STALE (${age.toFixed(1)} s old)` : 'live', age > STATUS_STALE_S ? 'err' : 'dim');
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
