#!/usr/bin/env python3
"""Browser test of the operator console (issue 7) against the running simulated system.

Run by system/console_browser.test (bringup on the simulator with the bridge, the cameras, the
console and the session replay node). A real browser -- Debian's Chromium, headless, driven by
playwright-core through hand_teleop_console's test/browser_driver.mjs (one JSON command per line) -- uses the console
like an operator, and every effect is judged on the ROS side with rospy, on the simulator's ground
truth where the robot is concerned (/sim/joint_states, /sim/tcp_pose). The checks, in order:

  1 the page loads and connects with no console errors
  2 all three camera images update
  3 a mode button changes /system_mode as seen on ROS (and the button shows the confirmed mode)
  4 the 3-D robot's joints change when the arm moves (reference session replayed from the
    console's replay panel) and match /joint_states
  5 grasp feedback appears when the simulated gripper closes on the canister (/SModelRobotInput
    reports contact; #grasp-alert shown, cue played), and the 3-D view's fingers close: their
    joints are where the simulator's map (ur5_sim.world) puts them for the reported positions
  6 the software stop brings the moving arm to rest and keeps it there while hand input goes on; it
    is a latch (quick clicks publish only true); releasing takes holding "release" for 1 s
  7 the virtual hand moves the arm in reaching mode
  8 Esc and Space engage the stop (also during a release hold, which it abandons); the stop stays
    visible at 1024x768, scrolled to the bottom
  9 pausing the simulator (SIGSTOP) marks its cameras, /joint_states and gripper state stale within
    their timeouts and takes the connection pill off green; all live again after SIGCONT
  9a no console errors over the whole run
  9b with the bridge killed (last: it stays down), STOP, Esc and a mode click show "not sent" at
    once and every source turns stale

Screenshots go to $ROS_TEST_RESULTS_DIR/hand_teleop_console/screenshots (default
build/test_results/...). With CONSOLE_README_SCREENSHOT=<png> set, a full-page screenshot taken
while the replayed session carries the grasped canister is also written there (the README's
docs/images/console.png).
"""

import json
import os
import queue
import shutil
import signal
import subprocess
import sys
import threading
import time
import unittest
import xmlrpc.client

import numpy as np
import rosgraph
import rosnode
import rospkg
import rospy
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, String

from hand_teleop_common.vocabulary import IDLE, MANIPULATING, REACHING
from hand_teleop_msgs.msg import Human_Orion, SModel_robot_input

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import judge  # noqa: E402
import systest_ros as sr  # noqa: E402

from ur5_sim import world  # noqa: E402

# The console's Playwright driver lives beside the console's node_modules (playwright-core).
CONSOLE_TEST = os.path.join(rospkg.RosPack().get_path('hand_teleop_console'), 'test')
CAMERAS = ('/camera1/image/compressed', '/camera2/image/compressed', '/camera3/image/compressed')
MODE_BUTTONS = (('#btn-mode-manipulating', MANIPULATING), ('#btn-mode-reaching', REACHING), ('#btn-mode-idle', IDLE))
ARM_JOINTS = sr.ARM_JOINTS
FINGERS = {'A': 'finger_middle_', 'B': 'finger_1_', 'C': 'finger_2_'}  # register finger -> URDF prefix
FINGER_JOINTS = [FINGERS[f] + 'joint_%d' % k for f in 'ABC' for k in (1, 2, 3)]
# Rendered joint_1 of every finger must close at least this far from the open pose while holding
# the canister (open: 6-7 counts; held, 4 runs: B/C 90..105 counts, thumb A 46..70 -- it meets the
# can at ~77 and is pushed back as B/C close -- i.e. >= 0.33 rad further; the view follows gPO to
# 1-2 counts, 0.02 rad).
FINGER_CLOSE_MIN = 0.2  # rad (24 counts)
REST_SPEED = 0.01  # rad/s, every arm joint below this = at rest (as the system stop tests)
MOVING_SPEED = 0.05  # rad/s, some arm joint above this for 3 ground-truth samples = moving
STOP_TRIGGER = 0.1  # rad/s, the speed the arm must have reached when the software stop is pressed
# Software stop bound, simulated time from the stop command's arrival on ROS to the arm at rest:
# braking from the fastest joint limit (qd_max 2 rad/s) at the speedj acceleration (3 rad/s^2)
# takes 0.67 s; the control path adds at most one hand_timeout / stale_timeout (0.1 s); 0.2 s is
# left for scheduling on this 2-core VM. A stop that does not work leaves the arm moving for
# seconds (the replayed session keeps driving it), so the bound still separates pass from fail.
STOP_BOUND = 1.0  # s
STOP_HOLD = 2.0  # s the arm must then stay at rest while the session keeps sending input
REPLAY_RATE = 0.5  # replay speed factor of the reference session (see start_replay)
VHAND_MIN_TRAVEL = 0.03  # m of TCP travel the virtual-hand drag must cause
VHAND_IDLE_TRAVEL = 0.01  # m the TCP may drift while the virtual hand is clutched but not dragged
RELEASE_HOLD = 1.0  # s the release button must be held (panels.js RELEASE_HOLD_MS)


def results_dir():
    base = os.environ.get('ROS_TEST_RESULTS_DIR') or os.path.join(sr.workspace_root(), 'build', 'test_results')
    d = os.path.join(base, 'hand_teleop_console', 'screenshots')
    os.makedirs(d, exist_ok=True)
    return d


class BrowserDriver:
    """The Node/Playwright driver as a subprocess: call(op, **args) -> value, or AssertionError."""

    def __init__(self, log_path):
        node_modules = os.path.join(os.path.dirname(CONSOLE_TEST), 'node_modules', 'playwright-core')
        if not os.path.isdir(node_modules):
            raise AssertionError(
                '%s missing: run `npm ci` in src/hand_teleop_console (scripts/bootstrap.sh does)' % node_modules
            )
        self.log = open(log_path, 'w')
        self.proc = subprocess.Popen(
            ['node', os.path.join(CONSOLE_TEST, 'browser_driver.mjs')],
            cwd=CONSOLE_TEST,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self.log,
            text=True,
            bufsize=1,
        )
        self.answers = queue.Queue()
        self.next_id = 0
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stdout:
            try:
                self.answers.put(json.loads(line))
            except ValueError:
                self.log.write('driver stdout: ' + line)

    def call(self, op, timeout=30.0, **args):
        self.next_id += 1
        cmd = dict(args, op=op, id=self.next_id)
        self.log.write('-> %s\n' % json.dumps(cmd))
        self.log.flush()
        try:
            self.proc.stdin.write(json.dumps(cmd) + '\n')
            self.proc.stdin.flush()
        except (BrokenPipeError, ValueError):
            raise AssertionError('browser driver exited (code %s); see %s' % (self.proc.poll(), self.log.name))
        deadline = time.monotonic() + timeout
        while True:
            try:
                ans = self.answers.get(timeout=0.5)
            except queue.Empty:
                if self.proc.poll() is not None and self.answers.empty():
                    raise AssertionError(
                        'browser driver exited (code %s) during %s; see %s' % (self.proc.returncode, op, self.log.name)
                    )
                if time.monotonic() > deadline:
                    raise AssertionError('browser driver gave no answer to %s within %.0f s' % (op, timeout))
                continue
            if ans.get('id') == cmd['id']:
                break
        self.log.write('<- %s\n' % json.dumps(ans)[:2000])
        self.log.flush()
        if not ans.get('ok'):
            raise AssertionError('browser %s %s failed: %s' % (op, json.dumps(args)[:300], ans.get('error')))
        return ans.get('value')

    def eval(self, expr):
        return self.call('eval', expr=expr)

    def wait(self, expr, timeout, what):
        """Polls a page expression until truthy (timeout s); AssertionError naming `what` otherwise."""
        try:
            return self.call('wait', timeout=timeout + 10.0, expr=expr, timeout_ms=int(timeout * 1000))
        except AssertionError as e:
            raise AssertionError('%s: %s' % (what, e))

    def close(self):
        try:
            if self.proc.poll() is None:
                self.call('close', timeout=20.0)
        except AssertionError:
            pass
        try:
            self.proc.wait(10.0)
        except subprocess.TimeoutExpired:
            self.proc.terminate()  # Playwright's SIGTERM handler closes Chromium, then exits
            try:
                self.proc.wait(10.0)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5.0)
        self.log.close()


class RosSide:
    """What the test observes on ROS: modes, stop commands, gripper status, driver joint states."""

    def __init__(self):
        self.lock = threading.Lock()
        self.modes = []  # (ROS time [s], mode)
        self.stops = []  # (ROS time [s], bool)
        self.gripper = []  # (ROS time [s], contact bool, msg)
        self.joint_states = None
        self.hand_frames = []  # (ROS time [s], frame_id, left present, left grab, left palm (x, y, z))
        rospy.Subscriber('/system_mode', String, self._on_mode, queue_size=20)
        rospy.Subscriber('/teleop/software_stop', Bool, self._on_stop, queue_size=20, tcp_nodelay=True)
        rospy.Subscriber('/SModelRobotInput', SModel_robot_input, self._on_gripper, queue_size=50)
        rospy.Subscriber('/joint_states', JointState, self._on_js, queue_size=5)
        rospy.Subscriber('/leap_motion_input', Human_Orion, self._on_hand, queue_size=50)

    @staticmethod
    def now():
        return rospy.get_rostime().to_sec()

    def _on_mode(self, m):
        with self.lock:
            self.modes.append((self.now(), m.data))

    def _on_stop(self, m):
        with self.lock:
            self.stops.append((self.now(), bool(m.data)))

    def _on_gripper(self, m):
        contact = any(d in (1, 2) for d in (m.gDTA, m.gDTB, m.gDTC)) or m.gSTA in (1, 2)
        with self.lock:
            self.gripper.append((self.now(), contact, m))
            del self.gripper[:-500]

    def _on_js(self, m):
        self.joint_states = dict(zip(m.name, m.position))

    def _on_hand(self, m):
        with self.lock:
            p = m.left_hand.palm_center
            self.hand_frames.append(
                (self.now(), m.header.frame_id, m.left_hand.is_present, m.left_hand.grab_strength, (p.x, p.y, p.z))
            )
            del self.hand_frames[:-2000]

    def modes_since(self, t):
        with self.lock:
            return [m for tm, m in self.modes if tm >= t]

    def stops_since(self, t):
        with self.lock:
            return [(tm, v) for tm, v in self.stops if tm >= t]

    def contact_since(self, t):
        with self.lock:
            return [(tm, m) for tm, c, m in self.gripper if c and tm >= t]

    def hand_frames_since(self, t):
        with self.lock:
            return [f for f in self.hand_frames if f[0] >= t]


def report(msg):
    """A measurement: into the test's output (the JUnit XML keeps it) and the ROS log."""
    print(msg)
    sys.stdout.flush()
    rospy.loginfo(msg)


def js_str(obj):
    return json.dumps(obj)


class ConsoleBrowser(unittest.TestCase):
    """One browser session, one simulated cell; the test methods run in order (names sort)."""

    @classmethod
    def setUpClass(cls):
        cls.url = rospy.get_param('~console_url', 'http://127.0.0.1:8080/')
        cls.out = results_dir()
        cls.shots = []
        cls.ros = RosSide()
        cls.truth = sr.TruthLog()
        sr.wait_for_cell(cls.truth, timeout=120.0)
        cls.browser = BrowserDriver(os.path.join(cls.out, 'browser_driver.log'))
        cls.replay_started = False

    @classmethod
    def tearDownClass(cls):
        try:
            report(
                'page timing %s; long tasks %s'
                % (cls.browser.eval('JSON.stringify([window.consoleState.timing, window.consoleState.longTasks])'), '')
            )
        except AssertionError as e:
            report('page timing not read: %s' % e)
        cls.browser.close()
        d = cls.truth.arrays()
        cls.truth.close()
        np.savez(os.path.join(cls.out, 'truth.npz'), **d)
        print('screenshots: %s' % ', '.join(cls.shots))

    # ---- helpers -------------------------------------------------------------------------------
    def shot(self, name):
        path = self.browser.call('screenshot', file=os.path.join(self.out, name), fullPage=True)
        self.shots.append(path)
        return path

    def state(self, key=None):
        expr = 'window.consoleState' + ('' if key is None else '[%s]' % js_str(key))
        return self.browser.eval('JSON.parse(JSON.stringify(%s === undefined ? null : %s))' % (expr, expr))

    def wait_arm_moving(self, timeout, what, speed=MOVING_SPEED):
        """Until 3 consecutive /sim/joint_states samples have some arm joint above speed [rad/s]."""
        run, last = 0, None
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            stamp, v = self.truth.latest_speed()
            if stamp is not None and stamp != last:
                last = stamp
                run = run + 1 if v > speed else 0
                if run >= 3:
                    return stamp, v
            time.sleep(0.004)
        self.fail('arm not moving (> %.2f rad/s on /sim/joint_states) within %.0f s: %s' % (speed, timeout, what))

    def tcp_now(self):
        d = self.truth.arrays()
        self.assertTrue(len(d['tcp_t']), 'no /sim/tcp_pose')
        return d['tcp_p'][-1].copy()

    def start_replay(self):
        """Load and play the reference session from the console's replay panel (once)."""
        if self.replay_started:
            return
        b = self.browser
        # The grasp feedback baseline (test 5), read before the session can have grasped: the session
        # reaches the canister ~42 s after play, and the tests before test 5 take a load-dependent
        # part of that (test 4 alone 12 s at load 25, far more under stress).
        type(self).before_grasp = {
            'cue': self.state('cuePlayed') or 0,
            'alert': b.eval('document.querySelector("#grasp-alert").dataset.active === "true"'),
            'contacts': len(self.ros.contact_since(0)),
        }
        type(self).replay_started = True
        b.wait('document.querySelectorAll("#replay-bag option").length > 0', 20, 'replay bag list')
        options = b.eval('[...document.querySelectorAll("#replay-bag option")].map(o => o.value)')
        names = [o for o in options if 'reference_session' in o]
        self.assertTrue(names, 'reference_session not offered by #replay-bag: %s' % options)
        b.call('select', selector='#replay-bag', value=names[0])
        b.call('click', selector='#btn-replay-load')
        b.wait(
            '(() => { const r = window.consoleState.replay; return r && r.bag && r.bag.includes("reference_session")'
            ' && r.duration > 40 && !r.error; })()',
            20,
            'console replay state shows the loaded session',
        )
        # Half speed: the session's path is rate-independent (position control under the clutch), and
        # at half the palm speed the arm tracks it closely enough to grasp the canister even while
        # Chromium and the camera renderer load both cores (at full speed it sometimes pushes the
        # canister aside instead).
        b.call('select', selector='#replay-rate', value=str(REPLAY_RATE))
        b.wait(
            'window.consoleState.replay && Math.abs(window.consoleState.replay.rate - %s) < 1e-6' % REPLAY_RATE,
            10,
            'replay rate %s' % REPLAY_RATE,
        )
        t_play = self.ros.now()
        type(self).t_play = t_play
        b.call('click', selector='#btn-replay-play')
        b.wait('window.consoleState.replay && window.consoleState.replay.playing', 10, 'replay playing')
        sr.wait_for(
            lambda: len(self.ros.hand_frames_since(t_play)) > 20, 10.0, 'the replayed session on /leap_motion_input'
        )

    # ---- 1 -------------------------------------------------------------------------------------
    def test_1_page_loads_without_errors(self):
        b = self.browser
        res = b.call('open', timeout=90.0, url=self.url)
        self.assertEqual(res['status'], 200, 'GET %s: %s' % (self.url, res))
        b.wait('window.consoleState && window.consoleState.connected', 30, 'consoleState.connected')
        b.wait(
            'document.querySelector("#conn-status") && '
            'document.querySelector("#conn-status").textContent.trim() === "connected"',
            10,
            '#conn-status "connected"',
        )
        # The robot model from robot_description is in the 3-D view: all six arm joints rendered.
        b.wait(
            '(() => { const j = window.consoleState.renderedJoints || {}; return %s.every(n => n in j); })()'
            % js_str(list(ARM_JOINTS)),
            40,
            'the 3-D robot renders the six arm joints',
        )
        # ... and the fingers from the gripper's reported state (/SModelRobotInput).
        b.wait(
            '(() => { const j = window.consoleState.renderedJoints || {}; return %s.every(n => n in j); })()'
            % js_str(FINGER_JOINTS),
            20,
            'the 3-D robot renders the finger joints from /SModelRobotInput',
        )
        b.wait('document.querySelector("#robot-view canvas") !== null', 5, '#robot-view canvas')
        self.gripper_closeup('01b_gripper_open.png')
        time.sleep(1.0)  # let late asynchronous errors of the start-up show
        errors = b.call('errors')
        page_errors = self.state('errors')
        self.shot('01_loaded.png')
        self.assertEqual(errors, [], 'console errors while loading: %s' % errors)
        self.assertEqual(page_errors or [], [], 'consoleState.errors after load: %s' % page_errors)

    # ---- 2 -------------------------------------------------------------------------------------
    def camera_views(self):
        """{topic: {frames, src (a digest of the img src), w (naturalWidth)}} from the page."""
        expr = (
            '(() => { const out = {}; for (const t of %s) { const img = document.querySelector('
            '`#cameras img.camera[data-topic="${t}"]`); let h = 0; const s = img ? img.src : "";'
            ' for (let i = 0; i < s.length; i += 7) h = (h * 31 + s.charCodeAt(i)) | 0;'
            ' out[t] = {frames: (window.consoleState.frames || {})[t] || 0, src: img ? `${s.length}:${h}` : null,'
            ' w: img ? img.naturalWidth : 0}; } return out; })()' % js_str(list(CAMERAS))
        )
        return self.browser.eval(expr)

    def test_2_cameras_update(self):
        first = self.camera_views()
        type(self).camera_first = first
        for t in CAMERAS:
            self.assertIsNotNone(first[t]['src'], 'no <img class="camera" data-topic="%s"> in #cameras' % t)
        # New frames arrive and are shown on every display (the page counts each frame it puts into
        # the <img>). Whether the picture itself changes depends on the scene: test 4 checks that
        # every camera image changes while the arm moves.
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline:
            now = self.camera_views()
            if all(now[t]['frames'] >= first[t]['frames'] + 3 and now[t]['w'] > 0 for t in CAMERAS):
                break
            time.sleep(0.3)
        report(
            'cameras: frames %s -> %s, naturalWidth %s'
            % (
                {t: first[t]['frames'] for t in CAMERAS},
                {t: now[t]['frames'] for t in CAMERAS},
                {t: now[t]['w'] for t in CAMERAS},
            )
        )
        for t in CAMERAS:
            self.assertGreaterEqual(
                now[t]['frames'],
                first[t]['frames'] + 3,
                '%s: frame count did not increase by 3 in 20 s (%s -> %s)' % (t, first[t]['frames'], now[t]['frames']),
            )
            self.assertGreater(now[t]['w'], 0, '%s: the image does not decode (naturalWidth 0)' % t)

    # ---- 3 -------------------------------------------------------------------------------------
    def test_3_mode_buttons_set_system_mode(self):
        b = self.browser
        for selector, mode in MODE_BUTTONS:
            t0 = self.ros.now()
            b.call('click', selector=selector)
            sr.wait_for(
                lambda mode=mode, t0=t0: mode in self.ros.modes_since(t0),
                10.0,
                '/system_mode "%s" on ROS after clicking %s' % (mode, selector),
            )
            b.wait(
                '(() => { const e = document.querySelector(%s); return e.classList.contains("active") && '
                'e.dataset.confirmed === "true"; })()' % js_str(selector),
                10,
                '%s active and confirmed' % selector,
            )
            others = [s for s, _m in MODE_BUTTONS if s != selector]
            stale = b.eval(
                '%s.filter(s => { const e = document.querySelector(s); return e.classList.contains('
                '"active") || e.dataset.confirmed === "true"; })' % js_str(others)
            )
            self.assertEqual(
                stale, [], 'other mode buttons still shown active/confirmed after %s: %s' % (selector, stale)
            )
            self.assertEqual(self.ros.modes_since(t0)[-1], mode, 'last /system_mode on ROS')

    # ---- 4 -------------------------------------------------------------------------------------
    def test_4_robot_view_follows_the_arm(self):
        before = self.state('renderedJoints')
        self.start_replay()
        self.wait_arm_moving(30.0, 'replayed reference session in reaching mode')
        # The rendered joints change and agree with the driver's /joint_states (the page renders them
        # at its frame rate; 0.05 rad covers the ~100 ms the browser may lag behind).
        deadline = time.monotonic() + 15.0
        best = None
        while time.monotonic() < deadline:
            now = self.state('renderedJoints')
            js = self.ros.joint_states
            moved = max(abs(now[n] - before[n]) for n in ARM_JOINTS)
            err = max(abs(now[n] - js[n]) for n in ARM_JOINTS)
            best = (moved, err)
            if moved > 0.02 and err < 0.05:
                break
            time.sleep(0.2)
        # Every camera image changes while the arm moves (frames keep arriving, pictures differ).
        cams0 = getattr(self, 'camera_first', None) or self.camera_views()
        deadline = time.monotonic() + 15.0
        while time.monotonic() < deadline:
            cams = self.camera_views()
            if all(cams[t]['src'] != cams0[t]['src'] and cams[t]['frames'] > cams0[t]['frames'] for t in CAMERAS):
                break
            time.sleep(0.3)
        self.shot('02_motion.png')
        report('rendered joints moved %.3f rad, off /joint_states by %.3f rad' % best)
        for t in CAMERAS:
            self.assertNotEqual(
                cams[t]['src'],
                cams0[t]['src'],
                '%s: camera image did not change while the arm '
                'moved (frames %s -> %s)' % (t, cams0[t]['frames'], cams[t]['frames']),
            )
        self.assertGreater(
            best[0], 0.02, 'rendered joints did not change while the arm moved: %s -> %s' % (before, now)
        )
        self.assertLess(best[1], 0.05, 'rendered joints %s differ from /joint_states %s' % (now, js))

    # ---- 5 -------------------------------------------------------------------------------------
    def gripper_closeup(self, name):
        """Screenshot of the 3-D view with its camera close to the palm (from the front right, above),
        then the view back to its initial camera."""
        n0 = self.state('viewRenders')
        self.assertTrue(
            self.browser.eval('window.consoleRobotView.focusLink("palm", 0.4, [1, 0.6, 0.3])'),
            'consoleRobotView.focusLink("palm")',
        )
        self.browser.wait('window.consoleState.viewRenders > %d' % n0, 5, '3-D view re-rendered')
        path = self.browser.call('screenshot', file=os.path.join(self.out, name), selector='#robot-view')
        self.shots.append(path)
        self.browser.eval('window.consoleRobotView.resetView()')
        return path

    def rendered_fingers(self):
        """(the page's last gripper gPO {A, B, C} or None, rendered finger joints {name: rad})."""
        v = self.browser.eval(
            '(() => { const s = window.consoleState, g = s.gripper; return {g: g ? {A: g.gPOA, '
            'B: g.gPOB, C: g.gPOC} : null, j: Object.fromEntries(%s.map(n => [n, '
            's.renderedJoints[n]]))}; })()' % js_str(FINGER_JOINTS)
        )
        return v['g'], v['j']

    def test_5_grasp_feedback(self):
        b = self.browser
        # Open pose: the simulator's map of the gripper's first reported position (open at bringup).
        with self.ros.lock:
            self.assertTrue(self.ros.gripper, 'no /SModelRobotInput on ROS')
            g0 = self.ros.gripper[0][2]
        fingers_open = {FINGERS[f] + 'joint_1': world.finger_angles(getattr(g0, 'gPO' + f))[0] for f in 'ABC'}
        self.start_replay()
        t_test = self.ros.now()
        base = getattr(self, 'before_grasp', None)
        self.assertIsNotNone(base, 'the replay was never started (see the test that started it)')
        self.assertEqual(base['contacts'], 0, 'contact on /SModelRobotInput before the replay started')
        self.assertFalse(base['alert'], '#grasp-alert active before the replay started')
        cue0 = base['cue']
        t0 = getattr(self, 't_play', None)
        self.assertIsNotNone(t0, 'the replay never played (see the test that started it)')
        # The session closes the gripper on the canister about 21 s into the bag (42 s at half speed).
        sr.wait_for(
            lambda: self.ros.contact_since(t0),
            30.0 + 21.0 / REPLAY_RATE,
            'contact (gDTx in {1,2} or gSTA in {1,2}) on /SModelRobotInput',
        )
        tm, m = self.ros.contact_since(t0)[0]
        report(
            'gripper contact %.1f s after play (test 5 began %.1f s after play): gSTA %d gDTA/B/C %d %d %d '
            'gPOA/B/C %d %d %d' % (tm - t0, t_test - t0, m.gSTA, m.gDTA, m.gDTB, m.gDTC, m.gPOA, m.gPOB, m.gPOC)
        )
        b.wait(
            '(() => { const e = document.querySelector("#grasp-alert"); return e.dataset.active === "true" && '
            'e.offsetParent !== null && e.getBoundingClientRect().height > 0; })()',
            10,
            '#grasp-alert shown (data-active="true", visible)',
        )
        b.wait('(window.consoleState.cuePlayed || 0) > %d' % cue0, 5, 'grasp cue played (cuePlayed incremented)')
        st = self.state('status') or {}
        self.shot('03_grasp_alert.png')
        self.assertTrue(st.get('object_detected'), 'consoleState.status.object_detected: %s' % st)
        self.assertGreaterEqual(st.get('grasp_contacts', 0), 1, 'status.grasp_contacts: %s' % st)
        self.check_fingers_closed(fingers_open)

    def check_fingers_closed(self, fingers_open):
        """The 3-D view's fingers, holding the canister, are where the simulator's finger map puts
        them for the gPO the gripper reports on ROS, and far from their open pose."""

        def expected(g):
            return {
                FINGERS[f] + 'joint_%d' % (k + 1): a for f in 'ABC' for k, a in enumerate(world.finger_angles(g[f]))
            }

        deadline = time.monotonic() + 10.0
        while True:
            g_page, rendered = self.rendered_fingers()
            with self.ros.lock:
                m = self.ros.gripper[-1][2]
            g_ros = {'A': m.gPOA, 'B': m.gPOB, 'C': m.gPOC}
            want = expected(g_ros)
            # Held fingers creep by a count or two as the solver settles: 2 counts of slack on the
            # ROS side (the page sees /SModelRobotInput throttled to 10 Hz).
            off = (
                max(abs(rendered[n] - want[n]) for n in FINGER_JOINTS)
                if all(isinstance(rendered[n], (int, float)) for n in FINGER_JOINTS)
                else float('inf')
            )
            if (
                g_page and all(abs(g_page[f] - g_ros[f]) <= 2 for f in 'ABC') and off < 0.04
            ) or time.monotonic() > deadline:
                break
            time.sleep(0.2)
        closed = {f: rendered[FINGERS[f] + 'joint_1'] - fingers_open[FINGERS[f] + 'joint_1'] for f in 'ABC'}
        own = expected(g_page) if g_page else {}
        own_off = max(abs(rendered[n] - own[n]) for n in FINGER_JOINTS) if own else float('inf')
        report(
            '3-D view fingers: gPO A/B/C on ROS %s, on the page %s; rendered joint_1 closed by %s rad; '
            'off the simulator map of the ROS gPO by %.4f rad, of the page gPO by %.2e rad'
            % (g_ros, g_page, {f: round(v, 3) for f, v in closed.items()}, off, own_off)
        )
        self.gripper_closeup('03b_gripper_closed.png')
        self.assertIsNotNone(g_page, 'the page never received /SModelRobotInput')
        self.assertLess(
            own_off,
            1e-6,
            'rendered finger joints %s are not the simulator map of the page\'s gPO %s' % (rendered, g_page),
        )
        self.assertLess(
            off,
            0.04,
            'rendered finger joints %s differ from the simulator map of /SModelRobotInput '
            'gPO %s: %s' % (rendered, g_ros, want),
        )
        for f in 'ABC':
            self.assertGreater(
                closed[f],
                FINGER_CLOSE_MIN,
                'finger %s (%sjoint_1) did not close in the 3-D view: '
                'open %s, now %s' % (f, FINGERS[f], fingers_open, rendered),
            )

    # ---- 6 -------------------------------------------------------------------------------------
    def test_6_software_stop_brings_arm_to_rest(self):
        b = self.browser
        self.start_replay()
        # After the grasp the session lifts and carries the canister: back to full speed, so the stop
        # meets a clearly moving arm, and wait for that motion.
        b.call('select', selector='#replay-rate', value='1')
        b.wait('window.consoleState.replay && window.consoleState.replay.rate === 1', 10, 'replay rate 1')
        self.wait_arm_moving(30.0, 'replayed session (lift / transport)', STOP_TRIGGER)
        if os.environ.get('CONSOLE_README_SCREENSHOT'):
            # The README picture: the session carrying the grasped canister, cameras live.
            shutil.copy(self.shot('readme_console.png'), os.environ['CONSOLE_README_SCREENSHOT'])
            self.wait_arm_moving(30.0, 'replayed session (transport)', STOP_TRIGGER)
        t_click = self.ros.now()
        # Three quick clicks (a nervous operator; a toggle sent true, false, true): each engages.
        b.call('click', selector='#btn-stop', count=3)
        sr.wait_for(
            lambda: any(v for _t, v in self.ros.stops_since(t_click)),
            10.0,
            '/teleop/software_stop true on ROS after clicking #btn-stop',
        )
        t_stop = [t for t, v in self.ros.stops_since(t_click) if v][0]
        b.wait('document.querySelector("#btn-stop").dataset.state === "stopped"', 10, '#btn-stop data-state "stopped"')
        hand_n = len(self.ros.hand_frames_since(t_stop))
        time.sleep(STOP_BOUND + STOP_HOLD + 0.5)
        d = self.truth.arrays()
        still_playing = self.state('replay') or {}
        hand_during = len(self.ros.hand_frames_since(t_stop))
        self.shot('04_stopped.png')
        tp, t_ref = judge.physics_time(d['js_t'], t_stop, d['simtime_t'], d['simtime_ref'], sr.truth_period())
        delay, v_ref = judge.time_to_rest(tp, d['js_qd'], t_ref, threshold=REST_SPEED, hold=0.3)
        after = d['js_t'] > t_stop
        after_rest = tp > t_ref + STOP_BOUND
        v_after = float(np.abs(d['js_qd'][after_rest]).max()) if after_rest.any() else float('nan')
        travel = (
            float(np.linalg.norm(d['tcp_p'][-1] - d['tcp_p'][d['tcp_t'] <= t_stop + STOP_BOUND][-1]))
            if len(d['tcp_t'])
            else float('nan')
        )
        msg = (
            'stop arrived at %.3f with the arm at %.3f rad/s; at rest (< %.2f rad/s for 0.3 s) after %s s '
            '(bound %.1f s, simulated time); then max speed %.4f rad/s and TCP travel %.4f m over %.1f s while '
            '%d hand frames arrived (replay playing: %s)'
            % (
                t_stop,
                v_ref,
                REST_SPEED,
                None if delay is None else round(delay, 3),
                STOP_BOUND,
                v_after,
                travel,
                STOP_HOLD,
                hand_during - hand_n,
                still_playing.get('playing'),
            )
        )
        report(msg)
        self.assertTrue(after.any(), 'no ground truth after the stop')
        self.assertGreater(v_ref, STOP_TRIGGER * 0.5, 'arm was not moving when the stop arrived: ' + msg)
        self.assertIsNotNone(delay, 'arm never at rest after the software stop: ' + msg)
        self.assertLessEqual(delay, STOP_BOUND, 'arm not at rest within the bound: ' + msg)
        self.assertLess(v_after, REST_SPEED, 'arm moved again while stopped: ' + msg)
        self.assertGreater(hand_during - hand_n, 50, 'no hand input during the stop (nothing to hold against): ' + msg)
        # The stop is a latch: the triple click published only true (once per click), and a
        # double-click on the stopped arm publishes true again, never false.
        b.call('click', selector='#btn-stop', count=2)
        time.sleep(1.0)
        stops = self.ros.stops_since(t_click)
        report('/teleop/software_stop after 3 + 2 quick clicks: %s' % [v for _t, v in stops])
        self.assertTrue(stops and all(v for _t, v in stops), 'clicks on STOP published false: %s' % stops)
        self.assertEqual(len(stops), 5, 'one true per click expected: %s' % stops)
        self.assertEqual(b.eval('document.querySelector("#btn-stop").dataset.state'), 'stopped', '#btn-stop state')
        # Stop the session, then release: a click on release does nothing, holding it for 1 s does.
        b.call('click', selector='#btn-replay-pause')
        b.wait('window.consoleState.replay && !window.consoleState.replay.playing', 10, 'replay paused')
        self.release_stop(click_first=True)

    def release_stop(self, keyboard=False, click_first=False):
        """A short press on #btn-release publishes nothing; holding it (mouse, or Enter with focus)
        for RELEASE_HOLD publishes false, and the console shows the release once the arm nodes report it."""
        b = self.browser
        b.wait('!document.querySelector("#btn-release").disabled', 10, '#btn-release enabled while stopped')
        if click_first:
            t_rel = self.ros.now()
            b.call('click', selector='#btn-release', count=2)
            time.sleep(RELEASE_HOLD + 0.5)
            self.assertEqual(self.ros.stops_since(t_rel), [], 'a double-click on release published')
            self.assertIn(
                'hold', b.eval('document.querySelector("#stop-note").textContent'), '#stop-note after a click'
            )
        t_down = self.ros.now()
        if keyboard:
            b.eval('document.querySelector("#btn-release").focus()')
            b.call('key', key='Enter', action='down')
        else:
            b.call('mouse', selector='#btn-release', action='down')
        sr.wait_for(
            lambda: self.ros.stops_since(t_down),
            RELEASE_HOLD + 5.0,
            '/teleop/software_stop false while holding #btn-release',
        )
        held = self.ros.stops_since(t_down)[0][0] - t_down
        if keyboard:
            b.call('key', key='Enter', action='up')
        else:
            b.call('mouse', selector='#btn-release', action='up')
        report('release: false on ROS %.2f s after the hold began (%s)' % (held, 'Enter' if keyboard else 'mouse'))
        self.assertEqual([v for _t, v in self.ros.stops_since(t_down)], [False], 'holding release')
        self.assertGreaterEqual(held, RELEASE_HOLD - 0.05, 'released before the hold time')
        b.wait(
            'document.querySelector("#btn-stop").dataset.state === "released"', 10, '#btn-stop data-state "released"'
        )

    # ---- 7 -------------------------------------------------------------------------------------
    def test_7_virtual_hand_moves_arm_in_reaching(self):
        b = self.browser
        if self.replay_started:
            b.call('click', selector='#btn-replay-pause')
            b.wait('window.consoleState.replay && !window.consoleState.replay.playing', 10, 'replay paused')
        self.assertTrue(
            b.eval(
                'document.querySelector("#vhand-panel").textContent.includes("VIRTUAL HAND (simulated Leap input)")'
            ),
            '#vhand-panel label',
        )
        t_en = self.ros.now()
        self.assertTrue(b.call('check', selector='#vhand-enable', checked=True), '#vhand-enable not checked')
        b.call('set_range', selector='#vhand-grab', value=0)
        t0 = self.ros.now()
        b.call('click', selector='#btn-mode-reaching')
        sr.wait_for(lambda: REACHING in self.ros.modes_since(t0), 10.0, '/system_mode reaching on ROS')
        b.wait(
            'document.querySelector("#btn-mode-reaching").dataset.confirmed === "true"', 10, 'reaching button confirmed'
        )
        sr.wait_for(
            lambda: len(self.ros.hand_frames_since(t_en)) > 30, 10.0, 'virtual hand frames on /leap_motion_input'
        )
        frames = self.ros.hand_frames_since(t_en)
        self.assertTrue(
            all(f[1] == 'Unity' for f in frames),
            'frame_id of the virtual hand frames: %s' % sorted(set(f[1] for f in frames)),
        )
        # Hand at the pad centre, fist closed beyond the clutch threshold (reaching c1), no drag yet.
        c1 = float(rospy.get_param('/reaching_node/c1', 0.9))
        b.call('mouse', selector='#vhand-pad', action='down', fx=0.5, fy=0.5)
        b.call('set_range', selector='#vhand-grab', value=1.0)
        sr.wait_for(
            lambda: any(f[3] >= c1 for f in self.ros.hand_frames_since(self.ros.now() - 0.3)),
            10.0,
            'virtual hand grab >= c1 %.2f on /leap_motion_input' % c1,
        )
        time.sleep(1.0)
        palm0 = self.ros.hand_frames_since(self.ros.now() - 0.5)[-1][4]
        p0 = self.tcp_now()
        time.sleep(1.0)
        idle = float(np.linalg.norm(self.tcp_now() - p0))
        self.assertLess(idle, VHAND_IDLE_TRAVEL, 'TCP moved %.3f m with the virtual hand clutched but still' % idle)
        # Drag from the pad centre towards its right edge in a few moves (the page moves the palm
        # towards the pointer at a bounded speed, so no frame jumps further than the reaching node's
        # max_hand_step; each input event can take a second to be acknowledged on this loaded VM).
        for fx in (0.6, 0.7, 0.8):
            b.call('mouse', selector='#vhand-pad', action='move', fx=fx, fy=0.5, steps=2)
        travel = 0.0
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and travel <= VHAND_MIN_TRAVEL:
            travel = float(np.linalg.norm(self.tcp_now() - p0))
            time.sleep(0.1)
        if travel > VHAND_MIN_TRAVEL:
            time.sleep(1.5)  # for the report: the whole stroke (motion_scale x palm travel)
            travel = float(np.linalg.norm(self.tcp_now() - p0))
        published = self.state('vhandPublished')
        palm1 = self.ros.hand_frames_since(self.ros.now() - 0.5)[-1][4]
        palm_travel = float(np.linalg.norm(np.subtract(palm1, palm0)))
        readout = self.browser.eval('document.querySelector("#vhand-readout").textContent')
        self.shot('05_virtual_hand.png')
        b.call('set_range', selector='#vhand-grab', value=0)
        b.call('mouse', selector='#vhand-pad', action='up', fx=0.8, fy=0.5)
        b.call('check', selector='#vhand-enable', checked=False)
        report(
            'virtual hand drag: palm travel on /leap_motion_input %.3f m (page: %s), TCP travel %.3f m '
            '(still, clutched: %.4f m), vhandPublished %s' % (palm_travel, readout, travel, idle, published)
        )
        self.assertGreater(published or 0, 100, 'consoleState.vhandPublished')
        self.assertGreater(palm_travel, 0.05, 'the drag on #vhand-pad did not move the published palm (%s)' % readout)
        self.assertGreater(travel, VHAND_MIN_TRAVEL, 'virtual-hand drag moved the TCP only %.3f m' % travel)

    # ---- 8 -------------------------------------------------------------------------------------
    def stop_visible(self):
        """#btn-stop is inside the viewport and not covered (the element at its centre is it)."""
        return self.browser.eval(
            '(() => { const b = document.querySelector("#btn-stop"), r = b.getBoundingClientRect();'
            ' const x = r.left + r.width / 2, y = r.top + r.height / 2;'
            ' return {visible: r.top >= 0 && r.left >= 0 && r.bottom <= innerHeight &&'
            ' r.right <= innerWidth && r.width > 0 && document.elementFromPoint(x, y) === b,'
            ' scrollY, maxScroll: document.documentElement.scrollHeight - innerHeight,'
            ' rect: [r.left, r.top, r.right, r.bottom]}; })()'
        )

    def stop_by(self, press, what):
        """press() engages the stop: true (only) on ROS and the console shows it stopped."""
        t0 = self.ros.now()
        press()
        sr.wait_for(lambda: self.ros.stops_since(t0), 5.0, '/teleop/software_stop after %s' % what)
        time.sleep(0.3)
        stops = [v for _t, v in self.ros.stops_since(t0)]
        self.assertEqual(stops, [True], '/teleop/software_stop after %s' % what)
        self.browser.wait(
            'document.querySelector("#btn-stop").dataset.state === "stopped"', 10, '#btn-stop "stopped" after %s' % what
        )
        report('%s: /teleop/software_stop %s' % (what, stops))

    def test_8_stop_keys_and_always_visible(self):
        b = self.browser
        # The STOP stays in view at 1024x768, at the top and scrolled to the bottom.
        b.call('viewport', width=1024, height=768)
        try:
            for where in ('top', 'bottom'):
                b.eval('window.scrollTo(0, %s)' % ('0' if where == 'top' else 'document.documentElement.scrollHeight'))
                time.sleep(0.3)
                v = self.stop_visible()
                report('1024x768, scrolled to the %s: #btn-stop %s' % (where, v))
                self.assertTrue(v['visible'], '#btn-stop not visible at 1024x768 scrolled to the %s: %s' % (where, v))
                if where == 'bottom':
                    self.assertGreater(v['scrollY'], 200, 'the page did not scroll (nothing tested): %s' % v)
                    self.shots.append(
                        b.call(
                            'screenshot', file=os.path.join(self.out, '06_stop_visible_1024x768.png'), fullPage=False
                        )
                    )
            # Esc engages the stop (page scrolled down, focus on the body).
            b.eval('document.activeElement && document.activeElement.blur()')
            self.stop_by(lambda: b.call('key', key='Escape'), 'Esc')
            # STOP during a release hold abandons the release (one page action, so that the order
            # of the two events does not depend on the driver's latency).
            t0 = self.ros.now()
            b.eval(
                '(() => { const r = document.querySelector("#btn-release"); r.dispatchEvent(new PointerEvent('
                '"pointerdown", {button: 0, bubbles: true})); window.dispatchEvent(new KeyboardEvent("keydown", '
                '{key: "Escape", bubbles: true})); })()'
            )
            time.sleep(RELEASE_HOLD + 0.5)
            b.eval(
                'document.querySelector("#btn-release").dispatchEvent(new PointerEvent("pointerup", {bubbles: true}))'
            )
            stops = [v for _t, v in self.ros.stops_since(t0)]
            report('Esc while holding release: /teleop/software_stop %s' % stops)
            self.assertEqual(stops, [True], 'Esc during a release hold')
            self.release_stop(keyboard=True)
            # Space engages it too, also with the virtual-hand pad focused (its fist key is F now).
            b.eval('document.activeElement && document.activeElement.blur()')
            self.stop_by(lambda: b.call('key', key=' '), 'Space')
            self.release_stop()
            b.eval('document.querySelector("#vhand-pad").focus()')
            self.stop_by(lambda: b.call('key', key=' '), 'Space on the focused virtual-hand pad')
            self.assertFalse(
                b.eval('document.querySelector("#vhand-dot").dataset.fist === "true"'), 'Space made a fist on the pad'
            )
            self.release_stop()
        finally:
            b.eval('window.scrollTo(0, 0)')
            b.call('viewport', width=1600, height=900)

    # ---- 9 -------------------------------------------------------------------------------------
    def sources(self):
        return self.state('sources') or {}

    def test_9_paused_simulator_marks_sources_stale(self):
        """SIGSTOP the simulator: its cameras, /joint_states (the UR driver gets no data) and
        /SModelRobotInput stop; each is marked stale within its timeout, the pill leaves green while
        /teleop/status (teleop_status_node, still running) stays fresh. SIGCONT: all live again."""
        b = self.browser
        sim = [
            '/camera1/image/compressed',
            '/camera2/image/compressed',
            '/camera3/image/compressed',
            'joint_states',
            'gripper',
        ]
        b.wait(
            '(() => { const s = window.consoleState.sources; return %s.every(k => s[k] && !s[k].stale) && '
            '!s.status.stale && window.consoleState.robotLive; })()' % js_str(sim),
            20,
            'every source fresh and the pill live before the pause',
        )
        self.assertEqual(b.eval('document.querySelector("#conn-status").dataset.live'), 'true', 'pill live')
        pid = node_pid('/ur5_sim')
        seen = {}
        t_pause = time.monotonic()
        os.kill(pid, signal.SIGSTOP)
        try:
            deadline = t_pause + 10.0
            while time.monotonic() < deadline and len(seen) < len(sim) + 1:
                v = b.eval(
                    '(() => { const s = window.consoleState.sources; const out = {}; for (const k in s) '
                    'out[k] = s[k].stale; out.pill = document.querySelector("#conn-status").dataset.live === "true";'
                    ' out.marked = [...document.querySelectorAll("#cameras figure")].every(f => f.dataset.stale '
                    '=== "true") && document.querySelector("#robot-view").dataset.stale === "true"; return out; })()'
                )
                now = time.monotonic() - t_pause
                for k in sim:
                    if v[k] and k not in seen:
                        seen[k] = now
                if not v['pill'] and 'pill' not in seen:
                    seen['pill'] = now
                time.sleep(0.05)
            src = self.sources()
            marked = v['marked']
            pill_text = b.eval('document.querySelector("#conn-status").textContent')
            self.shot('07_simulator_paused.png')
        finally:
            os.kill(pid, signal.SIGCONT)
        # Page side: from the last message to the stale mark, timeout + detection delay.
        late = {k: (src[k]['staleAt'] - src[k]['lastAt'] - src[k]['timeoutMs']) for k in sim if src[k].get('staleAt')}
        gaps = {k: src[k]['checkGapMs'] for k in late}
        report(
            'simulator paused: stale seen by the test after %s s; page: stale marked %s ms after the timeout, '
            'check gaps then %s ms (checks every 100 ms); status stale %s; pill "%s"; page long tasks %s'
            % (
                {k: round(t, 2) for k, t in seen.items()},
                {k: round(d) for k, d in late.items()},
                {k: round(g) for k, g in gaps.items()},
                src['status']['stale'],
                pill_text,
                self.state('longTasks'),
            )
        )
        for k in sim:
            self.assertIn(k, seen, '%s not marked stale within 10 s of pausing the simulator' % k)
            # Marked at the first check after the timeout: not before it, and no later than the gap
            # since the check before (100 ms, more while the page's main thread was busy).
            self.assertGreaterEqual(late[k], 0, '%s marked stale before its timeout' % k)
            self.assertLessEqual(
                late[k],
                gaps[k] + 1,
                '%s marked stale %.0f ms after its timeout, later than the check gap %.0f ms' % (k, late[k], gaps[k]),
            )
        self.assertIn('pill', seen, 'connection pill still green with the simulator paused')
        self.assertTrue(marked, 'camera figures / 3-D view not marked stale (data-stale)')
        self.assertIn('robot silent', pill_text)
        b.wait(
            '(() => { const s = window.consoleState.sources; return %s.every(k => !s[k].stale) && '
            'window.consoleState.robotLive; })()' % js_str(sim),
            20,
            'every source fresh again after SIGCONT',
        )

    # ---- 9a ------------------------------------------------------------------------------------
    def test_9a_no_console_errors_during_run(self):
        errors = self.browser.call('errors')
        page_errors = self.state('errors')
        self.assertEqual(errors, [], 'browser console errors during the run: %s' % errors)
        self.assertEqual(page_errors or [], [], 'consoleState.errors: %s' % page_errors)

    # ---- 9b (last: the bridge stays down) ------------------------------------------------------
    def test_9b_bridge_down_commands_not_sent(self):
        b = self.browser
        t0 = self.ros.now()
        os.kill(node_pid('/hand_teleop_bridge'), signal.SIGTERM)
        b.wait('!window.consoleState.connected', 10, 'consoleState.connected false after killing the bridge')
        b.call('click', selector='#btn-stop')
        note = b.eval('document.querySelector("#stop-note").textContent')
        b.call('click', selector='#btn-mode-idle')
        mode_note = b.eval('document.querySelector("#control-note").textContent')
        b.call('key', key='Escape')
        esc_note = b.eval('document.querySelector("#stop-note").textContent')
        sim = [
            '/camera1/image/compressed',
            '/camera2/image/compressed',
            '/camera3/image/compressed',
            'joint_states',
            'gripper',
            'status',
        ]
        b.wait(
            '(() => { const s = window.consoleState.sources; return %s.every(k => s[k].stale); })()' % js_str(sim),
            5,
            'every source stale with the bridge down',
        )
        pill = b.eval(
            '(() => { const e = document.querySelector("#conn-status"); return [e.textContent, e.dataset.live]; })()'
        )
        self.shot('08_bridge_down.png')
        report(
            'bridge down: stop note "%s", mode note "%s", Esc note "%s", pill %s' % (note, mode_note, esc_note, pill)
        )
        self.assertIn('NOT SENT', note, '#stop-note right after clicking STOP with the bridge down')
        self.assertIn('NOT SENT (Esc)', esc_note, '#stop-note right after Esc with the bridge down')
        self.assertIn('not sent', mode_note, '#control-note right after a mode click with the bridge down')
        self.assertEqual(pill[1], 'false', 'pill live with the bridge down')
        self.assertNotIn('connected', pill[0].replace('disconnected', ''), 'pill text')
        self.assertEqual(self.ros.stops_since(t0), [], 'stop published with the bridge down?')


def node_pid(name):
    """Process id of a ROS node (its XML-RPC getPid)."""
    uri = rosnode.get_api_uri(rosgraph.Master('/console_browser_test'), name, skip_cache=True)
    code, msg, pid = xmlrpc.client.ServerProxy(uri).getPid('/console_browser_test')
    if code != 1:
        raise AssertionError('getPid %s: %s' % (name, msg))
    return pid


def main():
    rospy.init_node('console_browser_test')
    import rostest

    rostest.rosrun('hand_teleop_system_tests', 'console_browser', ConsoleBrowser, sys.argv)


if __name__ == '__main__':
    main()
