"""Writes a small synthetic RUN bag for the analyzer tests: what `rosbag record` of the live graph
would hold if an ideal, slightly lagging arm followed a planned hand session.

The arm follows ideal_replay.replay_ideal() with `lag` s of delay (IK at 125 Hz -> /joint_states,
/joint_speed); commands on /joint_speed_temp carry the hand stamp (stamp-copy contract) and are
recorded `latency` s after the hand frame; the canister rides on the gripper (at the planner's
held_offset) from the grasp until the release (unless `slip`), in the world frame (base_link at
z = 0.75; the real simulator publishes base_link, the analyzer only uses relative heights); gripper registers,
a controller status topic and three tiny camera streams complete it.
"""

import io
import math

import numpy as np

from hand_teleop_control.safety import limit_acceleration
from hand_teleop_kinematics import ur5_kinematics as kin
from hand_teleop_sessions import session_bag as sb
from hand_teleop_sessions.ideal_replay import replay_ideal

BASE_Z = 0.75


def _header(ts, t_ns, frame=''):
    return ts.types['std_msgs/msg/Header'](seq=0, stamp=sb._stamp(ts, t_ns), frame_id=frame)


def write_run_bag(
    path,
    session,
    start_ns=1_700_000_000_000_000_000,
    lag=0.03,
    latency=0.004,
    slip=False,
    cameras=True,
    place_error=(0.0, 0.0),
    step_at=None,
):
    """step_at: session time [s] of one 0.5 rad/s speed step in the /joint_speed commands."""
    ts = sb.make_typestore()
    rr = replay_ideal(session)
    T = ts.types
    P = session.params
    grasp_T = session.targets['grasp']
    c0 = np.array([session.scene.canister_xy[0], session.scene.canister_xy[1], session.scene.canister_height / 2])
    # canister relative to tool0 at the grasp
    rel = np.linalg.inv(grasp_T) @ np.append(c0, 1.0)
    rel[2] = session.params.held_offset  # the closing 3F pulls the canister to its palm
    rel[0] = session.params.held_lateral
    w = _Collector()
    if True:
        # hand frames + modes exactly as the session bag would play them
        for f in session.frames:
            t_ns = start_ns + int(f.t * 1e9)
            w.write_hand_frame(t_ns, t_ns, f.right.to_hand_fields(), f.frame_id, f.fps, left=f.left.to_hand_fields())
        for t, m in session.mode_events:
            w.write_mode(start_ns + int(t * 1e9), m)
        px, py = session.scene.place_xy
        w.write_msg(
            '/sim/place_target',
            'geometry_msgs/msg/PointStamped',
            start_ns,
            T['geometry_msgs/msg/PointStamped'](
                header=_header(ts, start_ns, 'base_link'), point=T['geometry_msgs/msg/Point'](x=px, y=py, z=0.0575)
            ),
        )
        # arm at 125 Hz following the ideal replay with a lag
        q = np.array(session.scene.q0)
        q_prev = q.copy()
        grasped = False
        can = c0.copy()
        cmd = np.zeros(6)
        times = rr.times
        for k in range(int(session.duration / 0.008)):
            t = k * 0.008
            j = int(np.searchsorted(times, t - lag, side='right')) - 1
            pose = rr.poses[max(j, 0)]
            ik = kin.inverse_nearest(pose, q)
            if ik.q is not None:
                q = ik.q
            qd = (q - q_prev) / 0.008
            q_prev = q.copy()
            # the commands, as a controller sends them: within a_max from command to command
            cmd = limit_acceleration(qd, cmd, 3.0, 0.008) if k else np.zeros(6)
            if step_at is not None and abs(t - step_at) < 0.004:
                cmd = cmd + 0.5  # a speed step: a stream over its acceleration limit
            t_ns = start_ns + int(t * 1e9)
            w.write_msg(
                '/joint_states',
                'sensor_msgs/msg/JointState',
                t_ns,
                T['sensor_msgs/msg/JointState'](
                    header=_header(ts, t_ns),
                    name=list(kin.JOINT_NAMES),
                    position=q.copy(),
                    velocity=qd.copy(),
                    effort=np.zeros(6),
                ),
            )
            pt = T['trajectory_msgs/msg/JointTrajectoryPoint'](
                positions=q.copy(),
                velocities=cmd.copy(),
                accelerations=np.full(6, 3.0),
                effort=np.zeros(0),
                time_from_start=T['builtin_interfaces/msg/Duration'](sec=0, nanosec=0),
            )  # command time = stamp
            w.write_msg(
                '/joint_speed',
                'trajectory_msgs/msg/JointTrajectory',
                t_ns + 1_000_000,
                T['trajectory_msgs/msg/JointTrajectory'](
                    header=_header(ts, t_ns), joint_names=list(kin.JOINT_NAMES), points=[pt]
                ),
            )
            # gripper
            g = rr.gripper_cmd[max(j, 0)]
            if not grasped and g > 200 and not slip:
                grasped = True
            if grasped and g < 50:
                grasped = False
                can = can + np.array([place_error[0], place_error[1], 0.0])
                can[2] = c0[2]
            if grasped:
                can = (kin.forward(q) @ rel)[:3]
            if k % 4 == 0:
                quat = T['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0)
                pos = T['geometry_msgs/msg/Point'](x=can[0], y=can[1], z=can[2] + BASE_Z)
                w.write_msg(
                    '/sim/canister_pose',
                    'geometry_msgs/msg/PoseStamped',
                    t_ns,
                    T['geometry_msgs/msg/PoseStamped'](
                        header=_header(ts, t_ns, 'world'),
                        pose=T['geometry_msgs/msg/Pose'](position=pos, orientation=quat),
                    ),
                )
                regs = {
                    f: 0
                    for f in (
                        'rACT rMOD rGTO rATR rGLV rICF rICS rPRA rSPA rFRA rPRB rSPB rFRB rPRC rSPC rFRC rPRS rSPS rFRS'
                    ).split()
                }
                regs.update(rACT=1, rGTO=1, rPRA=int(g), rSPA=128, rFRA=100)
                w.write_msg(
                    '/SModelRobotOutput',
                    'hand_teleop_msgs/msg/SModel_robot_output',
                    t_ns,
                    T['hand_teleop_msgs/msg/SModel_robot_output'](**regs),
                )
                ins = {
                    f: 0
                    for f in (
                        'gACT gMOD gGTO gIMC gSTA gDTA gDTB gDTC gDTS gFLT gPRA gPOA gCUA gPRB '
                        'gPOB gCUB gPRC gPOC gCUC gPRS gPOS gCUS'
                    ).split()
                }
                ins.update(gACT=1, gGTO=1, gIMC=3, gPRA=int(g), gPOA=int(min(g, 120 if grasped else 255)))
                w.write_msg(
                    '/SModelRobotInput',
                    'hand_teleop_msgs/msg/SModel_robot_input',
                    t_ns,
                    T['hand_teleop_msgs/msg/SModel_robot_input'](**ins),
                )
            if k % 125 == 0:
                ev = T['hand_teleop_msgs/msg/EventCount']
                st = T['hand_teleop_msgs/msg/ArmStatus'](
                    header=_header(ts, t_ns),
                    law='reaching',
                    mode='reaching',
                    software_stop=False,
                    active=True,
                    stopping=False,
                    hand_present=True,
                    clutch_engaged=True,
                    input_age=0.01,
                    joint_state_age=0.008,
                    last_reject='',
                    events=[ev(name='velocity_limit', count=1 if k == 250 else 0), ev(name='clutch_open', count=3)],
                    totals=[],
                    latency_n=0,
                    latency_p50_ms=-1.0,
                    latency_p99_ms=-1.0,
                    latency_max_ms=-1.0,
                    latency_parts_p50_ms=np.full(3, -1.0),
                )
                w.write_msg('/reaching_node/status', 'hand_teleop_msgs/msg/ArmStatus', t_ns, st)
        # commands caused by each hand frame, stamped with the hand stamp
        for f in session.frames:
            h = f.hand(P.arm_hand)
            if not h.is_present:
                continue
            t_ns = start_ns + int(f.t * 1e9)
            jitter = int(1e9 * latency * (1.0 + 0.5 * math.sin(f.frame_id)))
            # command time = hand stamp + time_from_start = the record time less the recorder's delay
            pt = T['trajectory_msgs/msg/JointTrajectoryPoint'](
                positions=np.zeros(6),
                velocities=np.zeros(6),
                accelerations=np.full(6, 3.0),
                effort=np.zeros(0),
                time_from_start=T['builtin_interfaces/msg/Duration'](sec=0, nanosec=jitter // 2),
            )
            w.write_msg(
                '/joint_speed_temp',
                'trajectory_msgs/msg/JointTrajectory',
                t_ns + jitter,
                T['trajectory_msgs/msg/JointTrajectory'](
                    header=T['std_msgs/msg/Header'](seq=0, stamp=sb._stamp(ts, t_ns), frame_id=''),
                    joint_names=list(kin.JOINT_NAMES),
                    points=[pt],
                ),
            )
        if cameras:
            from PIL import Image

            for cam in (1, 2, 3):
                for k in range(int(session.duration * 2)):
                    t_ns = start_ns + int(k * 0.5e9)
                    im = Image.new('RGB', (32, 24), (10 * k % 255, 40 * cam, 100))
                    buf = io.BytesIO()
                    im.save(buf, format='JPEG')
                    w.write_msg(
                        f'/camera{cam}/image/compressed',
                        'sensor_msgs/msg/CompressedImage',
                        t_ns,
                        T['sensor_msgs/msg/CompressedImage'](
                            header=_header(ts, t_ns, f'camera{cam}'),
                            format='jpeg',
                            data=np.frombuffer(buf.getvalue(), np.uint8),
                        ),
                    )
    with sb.SessionWriter(path, compression='lz4', callerid='/rosbag_test') as bag:
        for t_ns, _, args in sorted(w.items, key=lambda x: (x[0], x[1])):
            if args[0] == 'hand':
                bag.write_hand_frame(*args[1:])
            elif args[0] == 'mode':
                bag.write_mode(*args[1:])
            else:
                bag.write_msg(*args[1:])
    return path


class _Collector:
    """Collects the messages so they can be written in time order, as rosbag record does."""

    def __init__(self):
        self.items = []

    def write_hand_frame(self, t_ns, stamp_ns, right, frame_id, fps, left=None):
        self.items.append((t_ns, len(self.items), ('hand', t_ns, stamp_ns, right, frame_id, fps, left)))

    def write_mode(self, t_ns, mode):
        self.items.append((t_ns, len(self.items), ('mode', t_ns, mode)))

    def write_msg(self, topic, msgtype, t_ns, msg):
        self.items.append((t_ns, len(self.items), ('msg', topic, msgtype, t_ns, msg)))
