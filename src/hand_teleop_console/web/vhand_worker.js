/**
 * Virtual-hand publisher, in a dedicated worker so that its ~90 Hz clock does not wait for the
 * page's main thread (3-D rendering, camera decoding). It keeps its own rosbridge WebSocket
 * (advertise + publish of /leap_motion_input, plain rosbridge v2 JSON) and builds each
 * hand_teleop_msgs/Human_Orion as the Unity/Leap client does (session_bag.make_human): Unity world
 * frame (left-handed, x right, y up, z forward), metres, header.frame_id "Unity" (the bridge stamps
 * headers on arrival), the configured hand filled, the other absent. The palm moves towards the
 * page's target at most MAX_SPEED, so no frame jumps further than the control nodes' max_hand_step.
 *
 * Page -> worker: {type: 'config', url, rate, side, home} | {type: 'input', enabled, present, target,
 * grab, rpy}. Worker -> page: {type: 'report', published, palm, rateHz, maxGapMs, connected} |
 * {type: 'error', text}.
 */
const MAX_SPEED = 0.3;      // m/s, palm speed towards the target (reach strokes ~0.22 m/s)
const TOPIC = '/leap_motion_input';
const TYPE = 'hand_teleop_msgs/Human_Orion';

let cfg = null;
let input = { enabled: false, present: true, target: null, grab: 0, rpy: [0, 0, 0] };
let palm = null;
let velocity = [0, 0, 0];
let ws = null;
let connected = false;
let frameId = 0;
let published = 0;
let visibleSince = null;
let lastTick = 0;
let nextDue = 0;
let maxGapMs = 0;
let rateT0 = 0;
let rateCount = 0;
let rateHz = 0;
let wasEnabled = false;

function report(extra) {
  postMessage(Object.assign({ type: 'report', published, palm, rateHz, maxGapMs, connected }, extra || {}));
}

function connect() {
  try {
    ws = new WebSocket(cfg.url);
  } catch (e) {
    postMessage({ type: 'error', text: `virtual hand: cannot open ${cfg.url}: ${e.message}` });
    setTimeout(connect, 2000);
    return;
  }
  ws.onopen = () => {
    connected = true;
    ws.send(JSON.stringify({ op: 'advertise', id: 'vhand_advertise', topic: TOPIC, type: TYPE, queue_size: 10 }));
    report();
  };
  ws.onmessage = (ev) => {
    let m;
    try { m = JSON.parse(ev.data); } catch { return; }
    if (m.op === 'status' && m.level === 'error') postMessage({ type: 'error', text: `virtual hand: bridge: ${m.msg}` });
  };
  ws.onerror = () => {};
  ws.onclose = () => {
    connected = false;
    report();
    setTimeout(connect, 2000);
  };
}

function rotation([yaw, pitch, roll]) {
  // R = Ry(yaw) Rx(pitch) Rz(roll), applied to the reference palm vectors (palm down, fingers forward).
  const [cy, sy, cp, sp, cr, sr] = [Math.cos(yaw), Math.sin(yaw), Math.cos(pitch), Math.sin(pitch), Math.cos(roll), Math.sin(roll)];
  const mul = (A, B) => A.map((r) => [0, 1, 2].map((j) => r[0] * B[0][j] + r[1] * B[1][j] + r[2] * B[2][j]));
  return mul(mul([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]], [[1, 0, 0], [0, cp, -sp], [0, sp, cp]]),
    [[cr, -sr, 0], [sr, cr, 0], [0, 0, 1]]);
}
const apply = (R, v) => R.map((r) => r[0] * v[0] + r[1] * v[1] + r[2] * v[2]);
const vec = (v) => ({ x: v[0], y: v[1], z: v[2] });

function absentHand() {
  return {
    header: { frame_id: 'Unity' }, lmc_hand_id: 0, is_present: false, valid_gestures: false, time_visible: 0,
    confidence: 0, roll: 0, pitch: 0, yaw: 0, grab_strength: 0, pinch_strength: 0, palm_velocity: [0, 0, 0],
    palm_center: vec([0, 0, 0]), palm_width: 0, sphere_radius: 0, sphere_center: [0, 0, 0],
    wrist_position: [0, 0, 0], to_string: '', palm_normal: vec([0, 0, 0]), palm_direction: vec([0, 0, 0]),
  };
}

function humanOrion(present, now) {
  if (present && visibleSince === null) visibleSince = now;
  if (!present) visibleSince = null;
  let hand = absentHand();
  if (present) {
    const R = rotation(input.rpy);
    const g = input.grab;
    hand = Object.assign(hand, {
      lmc_hand_id: 1, is_present: true, time_visible: (now - visibleSince) / 1000, confidence: 1,
      grab_strength: g, palm_velocity: velocity.slice(), palm_center: vec(palm),
      palm_width: 0.085 - 0.005 * g, sphere_radius: 0.11 - 0.065 * g,
      palm_normal: vec(apply(R, [0, -1, 0])), palm_direction: vec(apply(R, [0, 0, 1])),
    });
  }
  frameId += 1;
  return {
    header: { frame_id: 'Unity' }, lmc_frame_id: frameId, nr_of_hands: present ? 1 : 0,
    nr_of_fingers: present ? 5 : 0, nr_of_gestures: 0, current_frames_per_second: cfg.rate, to_string: '',
    right_hand: cfg.side === 'right' ? hand : absentHand(),
    left_hand: cfg.side === 'left' ? hand : absentHand(),
  };
}

function send(present, now) {
  if (!connected || ws.readyState !== WebSocket.OPEN) return;
  ws.send(JSON.stringify({ op: 'publish', id: `vhand_${frameId + 1}`, topic: TOPIC, msg: humanOrion(present, now) }));
  published += 1;
}

function tick() {
  const now = performance.now();
  if (!input.enabled) {
    if (wasEnabled && visibleSince !== null) {   // the hand leaves the view: one absent frame
      send(false, now);
      report();
    }
    wasEnabled = false;
    visibleSince = null;
    return;
  }
  const period = 1000 / cfg.rate;
  if (!wasEnabled) { lastTick = now - period; nextDue = now; rateT0 = now; rateCount = 0; }
  wasEnabled = true;
  if (now < nextDue) return;
  // A fixed schedule keeps the mean rate; after a stall it restarts instead of bursting to catch up.
  nextDue += period;
  if (now - nextDue > period) nextDue = now + period;
  const gap = now - lastTick;
  const dt = Math.min(0.1, Math.max(1e-3, gap / 1000));
  lastTick = now;
  maxGapMs = Math.max(maxGapMs, gap);
  const t = input.target || palm;
  const d = t.map((x, i) => x - palm[i]);
  const dist = Math.hypot(...d);
  const k = dist > 0 ? Math.min(1, (MAX_SPEED * dt) / dist) : 0;
  const next = palm.map((p, i) => p + d[i] * k);
  velocity = next.map((p, i) => (p - palm[i]) / dt);
  palm = next;
  send(input.present, now);
  rateCount += 1;
  if (now - rateT0 >= 1000) {
    rateHz = (1000 * rateCount) / (now - rateT0);
    rateT0 = now;
    rateCount = 0;
  }
  if (published % 10 === 0) report();
}

onmessage = (ev) => {
  const m = ev.data;
  if (m.type === 'config' && !cfg) {
    cfg = m;
    palm = m.home.slice();
    connect();
    // Poll at a third of the period and send on a fixed schedule (a timer at the period itself
    // loses frames to timer coarsening).
    setInterval(tick, 1000 / cfg.rate / 3);
  } else if (m.type === 'input') {
    input = m;
  }
};
