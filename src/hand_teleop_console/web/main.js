/**
 * Entry point of the operator console: reads /config.json, connects to the rosbridge endpoint and
 * wires the views (cameras, 3-D robot) and panels (status/control, virtual hand, replay). The
 * connection pill is green only while the bridge is connected and the robot side talks (fresh
 * /joint_states and /teleop/status); connected but silent is shown amber.
 */
import { state, reportError, reportWarning, guard, setText } from './state.js';
import { Freshness, ageText } from './freshness.js';
import { Bridge } from './ros.js';
import { setupCameras } from './cameras.js';
import { RobotView } from './robot_view.js';
import { Panels } from './panels.js';
import { VirtualHand } from './virtual_hand.js';
import { ReplayPanel } from './replay.js';

const DEFAULTS = {
  bridge_url: 'ws://{host}:9090', virtual_hand: false, vhand_hand: 'left', vhand_rate_hz: 90,
  cameras: ['/camera1/image/compressed', '/camera2/image/compressed', '/camera3/image/compressed'],
  camera_throttle_ms: 50, joint_states_throttle_ms: 33,
  timeouts_ms: { camera: 1000, joint_states: 500, status: 500, gripper: 500 },   // config/console.yaml
};

async function loadConfig() {
  try {
    const res = await fetch('/config.json', { cache: 'no-store' });
    if (!res.ok) throw new Error(`HTTP ${res.status}`);
    return Object.assign({}, DEFAULTS, await res.json());
  } catch (e) {
    reportError('config.json', e);
    return Object.assign({}, DEFAULTS);
  }
}

async function main() {
  const config = await loadConfig();
  state.config = config;
  const url = config.bridge_url.replace('{host}', window.location.hostname || '127.0.0.1');
  const bridge = new Bridge(url);
  const freshness = new Freshness();
  const timeouts = Object.assign({}, DEFAULTS.timeouts_ms, config.timeouts_ms);

  setupCameras(document.getElementById('cameras'), config.cameras, bridge, config.camera_throttle_ms, freshness,
    timeouts.camera);

  let view = null;
  try {
    view = new RobotView(document.getElementById('robot-view'));
  } catch (e) {
    reportError('robot view', e);
  }
  window.consoleRobotView = view;   // debugging and tests (e.g. focusLink for a close look)
  let canisterHeight = 0.115;
  bridge.subscribe('/joint_states', 'sensor_msgs/JointState',
    { throttle_rate: config.joint_states_throttle_ms, queue_length: 1 }, (m) => {
      freshness.seen('joint_states');
      if (view) view.setJoints(m);
    });
  const viewBox = document.getElementById('robot-view');
  freshness.add('joint_states', timeouts.joint_states, (age, stale) => {
    viewBox.dataset.stale = String(stale);
    setText('joints-age', age === null ? 'no /joint_states yet' : (stale ? `STALE (${ageText(age)} old)` : ageText(age)),
      stale ? 'err' : 'dim');
    setText('robot-view-stale', age === null ? 'NO /joint_states YET' : `STALE \u00b7 /joint_states ${ageText(age)} old`);
    showPill();
  });
  bridge.subscribe('/sim/canister_pose', 'geometry_msgs/PoseStamped', { throttle_rate: 100, queue_length: 1, optional: true },
    (m) => view && view.setCanister(m));
  bridge.subscribe('/sim/place_target', 'geometry_msgs/PointStamped', { queue_length: 1, optional: true },
    (m) => view && view.setPlaceTarget(m, canisterHeight));

  // Pill: the bridge's own state text, unless connected; then "connected" only while the robot side talks.
  function showPill() {
    const el = document.getElementById('conn-status');
    const silent = ['joint_states', 'status'].filter((k) => freshness.isStale(k));
    state.robotLive = state.connected && silent.length === 0;
    el.textContent = !state.connected ? bridge.statusText
      : (silent.length ? `connected \u00b7 robot silent (${silent.map((k) => (k === 'status' ? '/teleop/status'
        : '/joint_states')).join(', ')})` : 'connected');
    el.dataset.connected = String(state.connected);
    el.dataset.live = String(state.robotLive);
    setText('conn-url', bridge.url);
  }
  bridge.on('status', showPill);

  new Panels(bridge, freshness, timeouts, (g) => view && view.setGripper(g));

  const vhand = new VirtualHand(url, config);
  new ReplayPanel(bridge, () => vhand.disable('a session replay is playing'));

  // Per connection: the URDF (until it loaded), the canister size and the reaching clutch threshold.
  bridge.on('connection', async () => {
    try {
      const c1 = await bridge.getParam('/reaching_node/c1');
      vhand.setClutchThreshold(c1);
      if (view && !state.robotLoaded) {
        const urdf = await bridge.getParam('/robot_description');
        if (typeof urdf === 'string' && urdf) view.loadUrdf(urdf);
        else {
          reportWarning('robot view', 'no /robot_description parameter');
          view._message('no /robot_description on the parameter server');
        }
      }
      const [r, h] = [await bridge.getParam('/ur5_sim/canister_radius'), await bridge.getParam('/ur5_sim/canister_height')];
      if (view && typeof r === 'number' && typeof h === 'number') {
        canisterHeight = h;
        view.setCanisterSize(r, h);
      }
    } catch (e) {
      reportError('startup queries', e);
    }
  });
  bridge.start();
}

main().catch(guard('main', (e) => reportError('main', e)));
