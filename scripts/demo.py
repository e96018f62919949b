#!/usr/bin/env python3
"""The main job: simulated pick-and-place driven by the recorded reference hand session.

1. roslaunch hand_teleop_bringup demo.launch (its own roscore on a free port): ur5_sim, UR + gripper drivers,
   publishing regulator, control nodes, rosbridge endpoint, and a rosbag recorder;
2. waits until the cell is up (/joint_states from the UR driver, gripper status from its driver);
3. puts the control graph and the player under SCHED_FIFO (as a robot PC runs its control stack;
   the system tests do the same; skipped without CAP_SYS_NICE) and plays the session bag into the
   live graph (play_session.py: md5 check, then `rosbag play`, whose progress line is shown);
4. stops the recorder, runs the analyzer on the recorded run and prints its outcome table; the
   report (plots, camera montage, the run bag) is written to report/<UTC timestamp>/.
Exit status 0 only if the analyzer judges the pick-and-place successful and within the limits
(every command within qd_max / a_max from command to command, measured acceleration within its
tolerance); otherwise the analyzer's exit status, with a line saying which.
Usage: scripts/run_demo.sh [--session BAG] [--report DIR] [--rate R] [--no-cameras]
"""

import argparse
import datetime
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import traceback
import xmlrpc.client

WS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOOLS = os.path.join(WS, 'src', 'hand_teleop_sessions', 'scripts')
FIFO_PRIORITY = 10  # SCHED_FIFO priority of the control graph and the player during the run
DEFAULT_SESSION = os.path.join(WS, 'src', 'hand_teleop_sessions', 'sessions', 'reference_session.bag')


def free_port():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


class LaunchDied(Exception):
    """roslaunch exited while the demo still needed it."""


def log_tail(path, n=25):
    with open(path, errors='replace') as f:
        return ''.join(f.readlines()[-n:])


def check_alive(launch, log_path):
    if launch.poll() is not None:
        raise LaunchDied(
            f'roslaunch exited with status {launch.returncode}; the end of its log ({log_path}):\n{log_tail(log_path)}'
        )


class _TimeoutTransport(xmlrpc.client.Transport):
    def make_connection(self, host):
        conn = super().make_connection(host)
        conn.timeout = 2.0  # s; a master that accepts but does not answer cannot block us
        return conn


def wait_for_master(launch, log_path, uri, deadline):
    """Polls the master (and roslaunch) so that rospy.init_node never waits on a master that is
    not up. False when the deadline passes first."""
    master = xmlrpc.client.ServerProxy(uri, transport=_TimeoutTransport())
    while time.monotonic() < deadline:
        check_alive(launch, log_path)
        try:
            master.getPid('/demo_supervisor')
            return True
        except (OSError, xmlrpc.client.Error):
            time.sleep(0.2)
    return False


def wait_for_cell(launch, log_path, timeout):
    """True once the master is up and /joint_states and /SModelRobotInput are both flowing."""
    deadline = time.monotonic() + timeout
    uri = os.environ['ROS_MASTER_URI']
    if not wait_for_master(launch, log_path, uri, deadline):
        print(f'[demo] the ROS master {uri} did not come up within {timeout:.0f} s', file=sys.stderr)
        return False
    import rospy
    from sensor_msgs.msg import JointState

    from hand_teleop_msgs.msg import SModel_robot_input

    # init_node retries registering for ever if the master goes away (roslaunch shutting down):
    # run it in a thread and keep polling roslaunch.
    init = threading.Thread(
        target=rospy.init_node,
        args=('demo_supervisor',),
        kwargs=dict(anonymous=True, disable_signals=True),
        daemon=True,
    )
    init.start()
    while init.is_alive():
        check_alive(launch, log_path)
        if time.monotonic() > deadline:
            print(f'[demo] could not register with the master within {timeout:.0f} s', file=sys.stderr)
            return False
        init.join(0.2)
    for topic, cls in (('/joint_states', JointState), ('/SModelRobotInput', SModel_robot_input)):
        while True:
            check_alive(launch, log_path)
            left = deadline - time.monotonic()
            if left <= 0:
                print(f'[demo] no {topic} after {timeout:.0f} s: the cell did not come up', file=sys.stderr)
                return False
            try:
                rospy.wait_for_message(topic, cls, timeout=min(left, 1.0))
                print(f'[demo] {topic} is live')
                break
            except rospy.ROSException:
                continue
    return True


def stop_recorder(run_bag, timeout=60.0):
    """Shut the recorder down first and wait for it to close the bag: on a loaded machine writing
    the index takes longer than roslaunch waits before its SIGKILL (the bag was left .active)."""
    try:
        subprocess.run(
            ['rosnode', 'kill', '/run_recorder'], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=30
        )
    except (OSError, subprocess.TimeoutExpired):
        return
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and os.path.exists(run_bag + '.active'):
        time.sleep(0.2)


def wait_while_alive(proc, launch, log_path):
    """proc's exit status; raises LaunchDied (after stopping proc) if roslaunch exits first."""
    while proc.poll() is None:
        try:
            check_alive(launch, log_path)
        except LaunchDied:
            proc.terminate()
            proc.wait()
            raise
        time.sleep(0.2)
    return proc.returncode


def stop_group(launch):
    """SIGINT to roslaunch's process group (rosbag record closes its bag on SIGINT); SIGKILL to
    whatever is left of the group after roslaunch exited or 30 s."""
    for sig, wait in ((signal.SIGINT, 30), (signal.SIGKILL, 5)):
        try:
            os.killpg(launch.pid, sig)
        except ProcessLookupError:
            return  # the whole group is gone
        try:
            launch.wait(timeout=wait)
        except subprocess.TimeoutExpired:
            pass


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--session', default=DEFAULT_SESSION, help='hand session bag to play')
    ap.add_argument('--report', default=None, help='report folder (default report/<timestamp>)')
    ap.add_argument('--rate', type=float, default=1.0, help='playback rate (1.0 = real time)')
    ap.add_argument('--no-cameras', action='store_true', help='do not render the three cameras')
    ap.add_argument(
        '--startup-timeout',
        type=float,
        default=60.0,
        help='s to wait for the master and the cell (roslaunch dying ends the wait at once)',
    )
    ap.add_argument(
        '--launch',
        default=os.path.join(WS, 'src', 'hand_teleop_bringup', 'launch', 'demo.launch'),
        help=argparse.SUPPRESS,
    )
    args = ap.parse_args()

    stamp = datetime.datetime.now(datetime.timezone.utc).strftime('%Y%m%dT%H%M%SZ')
    report = os.path.abspath(args.report or os.path.join(WS, 'report', stamp))
    os.makedirs(report, exist_ok=True)
    run_bag = os.path.join(report, 'run.bag')
    if not os.path.isfile(args.session):
        print(f'[demo] session bag not found: {args.session}', file=sys.stderr)
        return 1

    port = free_port()
    os.environ['ROS_MASTER_URI'] = f'http://127.0.0.1:{port}'
    log = open(os.path.join(report, 'roslaunch.log'), 'w')
    print(f'[demo] bringing up the simulated cell (log: {log.name})')
    launch = subprocess.Popen(
        [
            'roslaunch',
            '--screen',
            '-p',
            str(port),
            args.launch,
            f'record_bag:={run_bag}',
            f'cameras:={"false" if args.no_cameras else "true"}',
        ],
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    ok = False
    try:
        if not wait_for_cell(launch, log.name, args.startup_timeout):
            print(f'[demo] the end of the roslaunch log:\n{log_tail(log.name)}', file=sys.stderr)
            return 2
        import rospy

        from hand_teleop_common import realtime

        time.sleep(1.0)  # recorder subscriptions settle
        fifo = realtime.prioritise_graph(rospy.get_name(), FIFO_PRIORITY)
        print(
            f'[demo] SCHED_FIFO {FIFO_PRIORITY} for the control graph: '
            f'{sum(1 for n in fifo.values() if n)} of {len(fifo)} nodes (needs CAP_SYS_NICE)'
        )
        print(f'[demo] playing {os.path.relpath(args.session, WS)} at rate {args.rate}')
        # rosbag play's progress line is redrawn in place: fine on a terminal, a flood in a log.
        quiet = [] if sys.stdout.isatty() else ['--', '--quiet']
        play = subprocess.Popen(
            [sys.executable, os.path.join(TOOLS, 'play_session.py'), args.session, '--rate', str(args.rate)] + quiet
        )
        time.sleep(0.3)  # play_session execs rosbag play, which starts its threads
        realtime.set_fifo(play.pid, FIFO_PRIORITY)
        if wait_while_alive(play, launch, log.name) != 0:
            print('[demo] session playback failed', file=sys.stderr)
            return 3
        time.sleep(3.0)  # let the arm settle and the recorder catch the end
        check_alive(launch, log.name)
        ok = True
    except LaunchDied as e:
        print(f'[demo] {e}', file=sys.stderr)
    finally:
        stop_recorder(run_bag)
        stop_group(launch)
        log.close()
    if not ok:
        return 1
    print(f'[demo] analysing the run -> {os.path.relpath(report, WS)}/')
    analysis = subprocess.run([sys.executable, os.path.join(TOOLS, 'analyze_session.py'), run_bag, '--out', report])
    if analysis.returncode == 3:
        print('[demo] FAIL: the run broke the limits (see the "limits" row above)', file=sys.stderr)
    elif analysis.returncode != 0:
        print(f'[demo] FAIL: the analyzer judged the run a failure (exit {analysis.returncode})', file=sys.stderr)
    return analysis.returncode


if __name__ == '__main__':
    try:
        status = main()
    except BaseException:  # noqa: B902 -- report it, then the same hard exit
        traceback.print_exc()
        status = 1
    sys.stdout.flush()
    sys.stderr.flush()
    # Not sys.exit: rospy's exit handler deadlocks when init_node is still retrying a master that
    # roslaunch took down with it (seen when a required node died during start-up).
    os._exit(status)
