"""Closed-loop replay of a planned hand session through the arm nodes' own code on an ideal arm.

Each frame reaches both arm controllers as the reaching and manipulating nodes receive it from the
session's bag (the Human_Orion bytes session_bag writes, read by the genpy class) and goes through
what arm_node runs per frame: hand_pipeline.feed_frame (HandPipeline: mapping, filter clock, One-Euro
filters; ArmController.hand_frame; the filters restart while the clutch is open). The controllers
step on the node's schedule (at once on a hand frame or a mode change, else every dt) and observe
each published command as /joint_speed before their next cycle. The arm is velocity-controlled and
ideal: q integrates the last command (the regulator's repeat is the held command), joint_states are
exact and current. Not modelled: transport delays, the speedj ramp (commands are observed with the
law's acceleration max(a_max), what the nodes send when speedj_acceleration <= max(a_max), as
shipped), and the node's hard stop for hand input older than hand_stop_timeout (a session's frames
come every 8-10.5 ms).
"""

import math
from dataclasses import dataclass
from typing import Dict, List, Optional

import numpy as np

from hand_teleop_common.params import validate
from hand_teleop_common.paths import package_dir
from hand_teleop_common.vocabulary import MANIPULATING, REACHING
from hand_teleop_control import control_params as cp
from hand_teleop_control.control_laws import ArmController
from hand_teleop_control.hand_pipeline import HandPipeline, feed_frame
from hand_teleop_kinematics import ur5_kinematics as kin
from hand_teleop_msgs.msg import Human_Orion
from hand_teleop_sessions import session_bag
from hand_teleop_sessions.session import Session

START_NS = 1_565_000_000_000_000_000  # header stamp [ns] of session time 0 (generate_session's default)


def load_control_configs(config_dir=None) -> dict:
    """{law: (ArmConfig, HandMapping, (pos, rot) OneEuroParams, hand side)} from the control nodes'
    YAMLs, config/arm.yaml then reaching.yaml / manipulating.yaml (default: hand_teleop_control/config;
    the declared defaults, which equal the shipped files, for files absent)."""
    if config_dir is None:
        config_dir = str(package_dir('hand_teleop_control') / 'config')
    out = {}
    for law in (REACHING, MANIPULATING):
        ns = validate(cp.arm_param_specs(law), cp.arm_yaml(law, config_dir))
        out[law] = (
            cp.arm_config_from(ns, law),
            cp.mapping_from(ns, ns.motion_scale),
            cp.filter_params_from(ns),
            ns.hand,
        )
    return out


@dataclass
class ClosedLoopResult:
    times: np.ndarray  # (N,) s, control ticks
    q: np.ndarray  # (N, 6) rad
    poses: np.ndarray  # (N, 4, 4) tool0 in base_link
    events: Dict[str, int]


def node_messages(session: Session, start_ns: int = START_NS) -> List[Human_Orion]:
    """The session's /leap_motion_input messages as the nodes get them from its bag: the bytes
    session_bag.write_session writes (float32 fields rounded, header stamps start_ns + t)."""
    ts = session_bag.make_typestore()
    msgs = []
    for seq, f in enumerate(session.frames):
        t_ns = start_ns + int(round(f.t * 1e9))
        m = session_bag.make_human(
            ts, f.right.to_hand_fields(), seq, t_ns, f.frame_id, f.fps, left=f.left.to_hand_fields()
        )
        msgs.append(Human_Orion().deserialize(bytes(ts.serialize_ros1(m, session_bag.HUMAN_TYPE))))
    return msgs


def replay_control_laws(session: Session, configs: Optional[dict] = None, dt: float = 0.008) -> ClosedLoopResult:
    """Drive the reaching and manipulating ArmControllers, each behind its own HandPipeline, with
    the session's frames at their times on an ideal arm (see the module docstring). Shows that the
    nodes' control law, not just the ideal Algorithms, does the planned motion. The session's
    mapping and arm hand replace those of the configs (the nodes are set up for the session)."""
    configs = configs or load_control_configs()
    side = session.params.arm_hand
    nodes = [
        (ArmController(cfg), HandPipeline(side, session.mapping, fpp, frp))
        for cfg, _mapping, (fpp, frp), _side in configs.values()
    ]
    msgs = node_messages(session)
    frame_times = [f.t for f in session.frames]
    events = sorted(session.mode_events)
    q = np.array(session.scene.q0, dtype=float)
    qd = np.zeros(6)
    fi = ei = 0
    mode = ''
    t = 0.0
    next_tick = next_log = 0.0
    stream: list = []  # (velocities, command time, acceleration) published in the last cycle
    ts, qs = [], []
    counts: Dict[str, int] = {}
    while t < session.duration:
        t_frame = frame_times[fi] if fi < len(frame_times) else math.inf
        t_mode = events[ei][0] if ei < len(events) else math.inf
        t_new = min(t_frame, t_mode, next_tick)
        while next_log <= t_new:  # record the arm every dt (q integrates qd exactly)
            ts.append(next_log)
            qs.append(q + qd * (next_log - t))
            next_log += dt
        q = q + qd * (t_new - t)
        t = t_new
        hand = None
        if t_frame <= t:
            hand = msgs[fi]
            fi += 1
        cycle_mode = mode
        while ei < len(events) and events[ei][0] <= t:
            mode = events[ei][1]
            ei += 1
        if hand is None and mode == cycle_mode and t < next_tick:
            continue  # arm_node: a wake-up without news computes nothing
        published = []
        for ctrl, pipeline in nodes:
            for v, t_cmd, acc in stream:
                ctrl.observe_command(v, t_cmd, acc)
            if hand is not None:
                feed_frame(pipeline, ctrl, hand, t)
            cmd = ctrl.step(t, mode, q, t, qd)
            if cmd is not None:
                published.append((cmd.velocities, t, cmd.acceleration))
                for e in cmd.events:
                    counts[e] = counts.get(e, 0) + 1
        if published:
            qd = np.asarray(published[-1][0], dtype=float)
        stream = published
        next_tick = t + dt
    qs = np.array(qs)
    return ClosedLoopResult(np.array(ts), qs, np.array([kin.forward(x) for x in qs]), counts)
