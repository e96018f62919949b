/**
 * Session replay panel: drives the session_replay node with JSON commands on
 * /teleop/replay/command ({"op": "load"|"play"|"pause"|"seek"|"rate"|"stop", ...}) and shows its
 * /teleop/replay/state ({"bags", "bag", "duration", "position", "playing", "rate", "error"}).
 */
import { state, guard, setText, reportWarning } from './state.js';

export class ReplayPanel {
  constructor(bridge, onPlaying) {
    this.bridge = bridge;
    this.onPlaying = onPlaying || (() => {});
    this.el = (id) => document.getElementById(id);
    this.select = this.el('replay-bag');
    this.seek = this.el('replay-seek');
    this.seeking = false;
    this.bagsKey = '';
    const on = (id, fn) => this.el(id).addEventListener('click', guard(`replay ${id}`, fn));
    on('btn-replay-load', () => { if (this.select.value) this.send({ op: 'load', bag: this.select.value }); });
    on('btn-replay-play', () => this.send({ op: 'play' }));
    on('btn-replay-pause', () => this.send({ op: 'pause' }));
    on('btn-replay-stop', () => this.send({ op: 'stop' }));
    this.el('replay-rate').addEventListener('change', guard('replay rate', (e) => {
      this.send({ op: 'rate', rate: Number(e.target.value) });
    }));
    // While the slider is held the state updates do not move it; the seek goes out on release.
    this.seek.addEventListener('input', () => { this.seeking = true; });
    this.seek.addEventListener('change', guard('replay seek', () => {
      this.seeking = false;
      this.send({ op: 'seek', t: Number(this.seek.value) });
    }));
    bridge.subscribe('/teleop/replay/state', 'std_msgs/String', { queue_length: 1 }, (m) => this.onState(m));
  }

  send(cmd) {
    const sent = this.bridge.publish('/teleop/replay/command', 'std_msgs/String', { data: JSON.stringify(cmd) });
    if (!sent) setText('replay-error', `not sent: ${cmd.op} (no bridge connection)`);
  }

  onState(msg) {
    let s;
    try {
      s = JSON.parse(msg.data);
    } catch {
      reportWarning('replay state', `not JSON: ${String(msg.data).slice(0, 80)}`);
      return;
    }
    state.replay = s;
    if (s.playing) this.onPlaying();
    const bags = Array.isArray(s.bags) ? s.bags : [];
    const key = bags.join('\n');
    if (key !== this.bagsKey) {          // rebuild the list only when it changed (keeps the selection)
      const keep = this.select.value;
      this.bagsKey = key;
      this.select.replaceChildren(...(bags.length ? bags : ['']).map((b) => {
        const o = document.createElement('option');
        o.value = b;
        o.textContent = b || 'no bags found';
        return o;
      }));
      if (bags.includes(keep)) this.select.value = keep;
      else if (s.bag && bags.includes(s.bag)) this.select.value = s.bag;
    }
    const dur = Number(s.duration) || 0;
    const pos = Math.min(dur, Math.max(0, Number(s.position) || 0));
    const prog = this.el('replay-progress');
    prog.dataset.position = pos.toFixed(2);
    prog.dataset.duration = dur.toFixed(2);
    prog.dataset.playing = String(!!s.playing);
    this.el('replay-progress-bar').style.width = dur > 0 ? `${(100 * pos) / dur}%` : '0';
    setText('replay-progress-text', s.bag
      ? `${s.bag}: ${pos.toFixed(1)} / ${dur.toFixed(1)} s \u00b7 ${s.playing ? 'playing' : 'paused'} \u00b7 x${s.rate}`
      : 'no bag loaded');
    this.seek.max = String(dur);
    if (!this.seeking) this.seek.value = String(pos);
    setText('replay-error', s.error ? `replay: ${s.error}` : '');
  }
}
