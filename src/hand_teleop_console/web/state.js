/**
 * Page state shared by the modules, published as window.consoleState for tests and debugging, and
 * the one place errors go: window.consoleState.errors plus the banner under the top bar. Nothing in
 * the page lets an exception escape (every ROS callback and UI handler is wrapped with guard()).
 */
export const state = {
  connected: false,
  frames: {},            // camera topic -> frames shown
  jointUpdates: 0,       // /joint_states messages applied to the 3-D model
  renderedJoints: {},    // joint name -> rad as applied to the model (arm and finger joints)
  gripperUpdates: 0,     // /SModelRobotInput messages given to the 3-D view (finger joints)
  viewRenders: 0,        // frames the 3-D view rendered
  mode: '',              // last /system_mode echo
  status: null,          // last hand_teleop_msgs/TeleopStatus as received
  gripper: null,         // last SModelRobotInput
  cuePlayed: 0,          // grasp cues triggered (rising edges of status.grasp_contacts)
  vhandPublished: 0,     // virtual-hand frames published
  replay: null,          // last /teleop/replay/state (parsed JSON)
  robotLoaded: false,    // robot_description parsed into the 3-D model
  sources: {},           // data source -> {stale, ageMs, lastAt, staleAt, freshAt, timeoutMs, maxGapMs} (freshness.js)
  robotLive: false,      // bridge connected and /joint_states and /teleop/status fresh (the green pill)
  stopRequests: [],      // {how: button|Esc|Space, sent, at} per STOP request
  commandsNotSent: 0,    // commands refused because the bridge was down
  longTasks: { count: 0, maxMs: 0, totalMs: 0, maxAt: null },   // main-thread tasks > 50 ms (ms, page clock)
  timing: {},            // ms spent in one-off steps (robot view: urdfMs, firstRenderMs; *At: page clock)
  errors: [],
  warnings: [],
};
window.consoleState = state;

const MAX_KEPT = 100;

function text(err) {
  if (err instanceof Error) return err.message || String(err);
  if (typeof err === 'string') return err;
  try { return JSON.stringify(err); } catch { return String(err); }
}

export function reportError(where, err) {
  const line = `${where}: ${text(err)}`;
  state.errors.push(line);
  if (state.errors.length > MAX_KEPT) state.errors.shift();
  console.warn('[console error]', line);
  const banner = document.getElementById('error-banner');
  if (banner) {
    const n = state.errors.length;
    document.getElementById('error-text').textContent = n > 1 ? `${line}  (${n} errors)` : line;
    banner.hidden = false;
  }
}

/** Conditions worth knowing that are not faults (bridge dropped, optional topic refused, ...). */
export function reportWarning(where, err) {
  const line = `${where}: ${text(err)}`;
  state.warnings.push(line);
  if (state.warnings.length > MAX_KEPT) state.warnings.shift();
  console.info('[console warning]', line);
}

/** fn wrapped so that an exception is reported instead of thrown. */
export function guard(where, fn) {
  return (...args) => {
    try {
      return fn(...args);
    } catch (e) {
      reportError(where, e);
      return undefined;
    }
  };
}

export function setText(id, value, cls) {
  const el = document.getElementById(id);
  if (!el) return;
  el.textContent = value;
  if (cls !== undefined) el.className = cls;
}

/** uint8[] fields arrive base64-encoded in rosbridge JSON (an array with CBOR). */
export function bytes(field) {
  if (Array.isArray(field)) return field;
  if (field instanceof Uint8Array) return Array.from(field);
  if (typeof field !== 'string') return [];
  const raw = atob(field);
  return Array.from(raw, (c) => c.charCodeAt(0));
}

// Long main-thread tasks delay everything the page does (messages, timers, input): counted for tests.
try {
  new PerformanceObserver((list) => {
    for (const e of list.getEntries()) {
      state.longTasks.count += 1;
      state.longTasks.totalMs += e.duration;
      if (e.duration > state.longTasks.maxMs) {
        state.longTasks.maxMs = e.duration;
        state.longTasks.maxAt = e.startTime;
      }
    }
  }).observe({ type: 'longtask', buffered: true });
} catch { /* no longtask timing in this browser */ }

window.addEventListener('error', (ev) => reportError('page', ev.error || ev.message));
window.addEventListener('unhandledrejection', (ev) => reportError('promise', ev.reason));
document.getElementById('error-dismiss')?.addEventListener('click', () => {
  document.getElementById('error-banner').hidden = true;
});
