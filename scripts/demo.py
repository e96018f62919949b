#!/usr/bin/env python3
"""The main job: simulated pick-and-place driven by the recorded reference hand session.

1. roslaunch launch/demo.launch (its own roscore on a free port): ur5_sim, UR + gripper drivers,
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
import time

WS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOOLS = os.path.join(WS, 'src', 'hand_teleop_control', 'scripts')
FIFO_PRIORITY = 10   # SCHED_FIFO priority of the control graph and the player during the run
DEFAULT_SESSION = os.path.join(WS, 'src', 'hand_teleop_control', 'sessions', 'reference_session.bag')


def free_port():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def wait_for_cell(timeout):
    """True once /joint_states and /SModelRobotInput are both flowing."""
    import rospy
    from sensor_msgs.msg import JointState
    from hand_teleop_msgs.msg import SModel_robot_input
    rospy.init_node('demo_supervisor', anonymous=True, disable_signals=True)
    deadline = time.monotonic() + timeout
    for topic, cls in (('/joint_states', JointState), ('/SModelRobotInput', SModel_robot_input)):
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                print(f'[demo] no {topic} after {timeout:.0f} s: the cell did not come up', file=sys.stderr)
                return False
            try:
                rospy.wait_for_message(topic, cls, timeout=min(left, 2.0))
                print(f'[demo] {topic} is live')
                break
            except rospy.ROSException:
                continue
    return True


def stop_recorder(run_bag, timeout=60.0):
    """Shut the recorder down first and wait for it to close the bag: on a loaded machine writing
    the index takes longer than roslaunch waits before its SIGKILL (the bag was left .active)."""
    try:
        subprocess.run(['rosnode', 'kill', '/run_recorder'], stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and os.path.exists(run_bag + '.active'):
        time.sleep(0.2)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--session', default=DEFAULT_SESSION, help='hand session bag to play')
    ap.add_argument('--report', default=None, help='report folder (default report/<timestamp>)')
    ap.add_argument('--rate', type=float, default=1.0, help='playback rate (1.0 = real time)')
    ap.add_argument('--no-cameras', action='store_true', help='do not render the three cameras')
    ap.add_argument('--startup-timeout', type=float, default=60.0, help='s to wait for the cell')
    args = ap.parse_args()

    stamp = datetime.datetime.now(datetime.timezone.utc).strftime('%Y%m%dT%H%M%SZ')
    report = os.path.abspath(args.report or os.path.join(WS, 'report', stamp))
    os.makedirs(report, exist_ok=True)
    run_bag = os.path.join(report, 'run.bag')
    if not os.path.isfile(args.session):
        sys.exit(f'[demo] session bag not found: {args.session}')

    os.environ['ROS_MASTER_URI'] = f'http://127.0.0.1:{free_port()}'
    log = open(os.path.join(report, 'roslaunch.log'), 'w')
    print(f'[demo] bringing up the simulated cell (log: {log.name})')
    launch = subprocess.Popen(
        ['roslaunch', '--screen', '-p', os.environ['ROS_MASTER_URI'].rsplit(':', 1)[1],
         os.path.join(WS, 'launch', 'demo.launch'), f'record_bag:={run_bag}',
         f'cameras:={"false" if args.no_cameras else "true"}'],
        stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    ok = False
    try:
        if not wait_for_cell(args.startup_timeout):
            return 2
        import rospy
        from hand_teleop_control import realtime
        time.sleep(1.0)  # recorder subscriptions settle
        fifo = realtime.prioritise_graph(rospy.get_name(), FIFO_PRIORITY)
        print(f'[demo] SCHED_FIFO {FIFO_PRIORITY} for the control graph: '
              f'{sum(1 for n in fifo.values() if n)} of {len(fifo)} nodes (needs CAP_SYS_NICE)')
        print(f'[demo] playing {os.path.relpath(args.session, WS)} at rate {args.rate}')
        # rosbag play's progress line is redrawn in place: fine on a terminal, a flood in a log.
        quiet = [] if sys.stdout.isatty() else ['--', '--quiet']
        play = subprocess.Popen([sys.executable, os.path.join(TOOLS, 'play_session.py'), args.session,
                                 '--rate', str(args.rate)] + quiet)
        time.sleep(0.3)   # play_session execs rosbag play, which starts its threads
        realtime.set_fifo(play.pid, FIFO_PRIORITY)
        if play.wait() != 0:
            print('[demo] session playback failed', file=sys.stderr)
            return 3
        time.sleep(3.0)  # let the arm settle and the recorder catch the end
        ok = True
    finally:
        stop_recorder(run_bag)
        os.killpg(launch.pid, signal.SIGINT)  # rosbag record closes its bag on SIGINT
        try:
            launch.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(launch.pid, signal.SIGKILL)
        log.close()
    if not ok:
        return 1
    print(f'[demo] analysing the run -> {os.path.relpath(report, WS)}/')
    analysis = subprocess.run([sys.executable, os.path.join(TOOLS, 'analyze_session.py'), run_bag,
                               '--out', report])
    if analysis.returncode == 3:
        print('[demo] FAIL: the run broke the limits (see the "limits" row above)', file=sys.stderr)
    elif analysis.returncode != 0:
        print(f'[demo] FAIL: the analyzer judged the run a failure (exit {analysis.returncode})', file=sys.stderr)
    return analysis.returncode


if __name__ == '__main__':
    sys.exit(main())
