"""Closed-loop replay of a planned hand session through the project's ArmControllers (filters,
clutch, limits) on an ideal velocity-controlled arm."""
import os
from dataclasses import dataclass
from typing import Dict, Optional

import numpy as np
import yaml

from hand_teleop_common.params import validate
from hand_teleop_common.paths import package_dir
from hand_teleop_control import control_params as cp
from hand_teleop_control.control_laws import MANIPULATING, REACHING, ArmController
from hand_teleop_control.filters import OneEuroPosition, OneEuroRotation
from hand_teleop_control.hand_mapping import HandSample as MapSample
from hand_teleop_control.hand_mapping import InvalidHand, MappedHand, map_hand
from hand_teleop_kinematics import ur5_kinematics as kin
from hand_teleop_sessions.session import Session


def load_control_configs(config_dir=None) -> dict:
    """{law: (ArmConfig, HandMapping, (pos, rot) OneEuroParams, hand side)} from the control nodes'
    YAMLs (default: hand_teleop_control/config; built-in defaults for a missing file)."""
    if config_dir is None:
        config_dir = str(package_dir('hand_teleop_control') / 'config')
    out = {}
    for law, name in ((REACHING, 'reaching.yaml'), (MANIPULATING, 'manipulating.yaml')):
        path = os.path.join(config_dir, name)
        raw = {}
        if os.path.isfile(path):
            with open(path) as f:
                raw = yaml.safe_load(f) or {}
        ns = validate(cp.arm_param_specs(law), raw)
        out[law] = (cp.arm_config_from(ns, law), cp.mapping_from(ns, ns.motion_scale),
                    cp.filter_params_from(ns), ns.hand)
    return out


@dataclass
class ClosedLoopResult:
    times: np.ndarray              # (N,) s, control ticks
    q: np.ndarray                  # (N, 6) rad
    poses: np.ndarray              # (N, 4, 4) tool0 in base_link
    events: Dict[str, int]


def replay_control_laws(session: Session, configs: Optional[dict] = None,
                        dt: float = 0.008) -> ClosedLoopResult:
    """Drive the project's ArmControllers (reaching + manipulating, with their One-Euro filters,
    limits and clutch) with the session's frames at their times, on an ideal velocity-controlled
    arm (q integrates the last command; the regulator's repeat is the held command). Shows that
    the real control law, not just the ideal Algorithms, does the planned motion. The session's
    mapping and arm hand replace those of the configs (the nodes are set up for the session)."""
    configs = configs or load_control_configs()
    ctrls = {}
    # the nodes are assumed configured for this session: its mapping and its arm hand
    for law, (cfg, _mapping, (fpp, frp), _side) in configs.items():
        ctrls[law] = (ArmController(cfg), session.mapping, OneEuroPosition(fpp), OneEuroRotation(frp),
                      session.params.arm_hand)
    q = np.array(session.scene.q0, dtype=float)
    qd = np.zeros(6)
    events = sorted(session.mode_events)
    ei, mode = 0, ''
    frames = session.frames
    fi = 0
    t = 0.0
    ts, qs = [], []
    counts: Dict[str, int] = {}
    # event loop like arm_node: compute at once when a hand frame arrives, else every dt
    next_tick = 0.0
    next_log = 0.0
    while t < session.duration:
        t_frame = frames[fi].t if fi < len(frames) else float('inf')
        t_new = min(t_frame, next_tick)
        while next_log <= t_new:          # record the arm every dt (q integrates qd exactly)
            ts.append(next_log)
            qs.append(q + qd * (next_log - t))
            next_log += dt
        q = q + qd * (t_new - t)
        t = t_new
        if t_frame <= next_tick:
            f = frames[fi]
            fi += 1
            for law, (ctrl, mapping, fp, fr, side) in ctrls.items():
                h = f.hand(side)
                if not h.is_present:
                    fp.reset()
                    fr.reset()
                    ctrl.hand_frame(None, t, 'hand not present')
                    continue
                try:
                    mh = map_hand(MapSample(side, True, h.grab_strength, h.pinch_strength, h.palm_center,
                                            h.palm_normal, h.palm_direction, stamp=f.t), mapping)
                except InvalidHand as e:
                    ctrl.hand_frame(None, t, str(e))
                    continue
                R = fr(mh.rotation, f.t)
                H = R.copy()
                if side == 'right':
                    H[:, 2] = -H[:, 2]
                ctrl.hand_frame(MappedHand(side, fp(mh.position, f.t), H, R, mh.grab_strength,
                                           mh.pinch_strength, f.t), t)
        while ei < len(events) and events[ei][0] <= t:
            mode = events[ei][1]
            ei += 1
        cmd_qd = None
        for law, (ctrl, *_rest) in ctrls.items():
            cmd = ctrl.step(t, mode, q, t, qd)
            if cmd is not None:
                cmd_qd = cmd.velocities
                for e in cmd.events:
                    counts[e] = counts.get(e, 0) + 1
        if cmd_qd is not None:
            qd = np.asarray(cmd_qd, dtype=float)
        next_tick = t + dt
    qs = np.array(qs)
    return ClosedLoopResult(np.array(ts), qs, np.array([kin.forward(x) for x in qs]), counts)
