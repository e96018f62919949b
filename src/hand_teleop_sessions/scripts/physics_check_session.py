#!/usr/bin/env python3
"""Dry-run a planned hand session in the ur5_sim pybullet world, without ROS (a quick check of a
plan's physics before the closed loop; CPU: ~5-15 s per session).

    physics_check_session.py [--seed N] [--scene FILE] [--canister X Y] [--place X Y]
                             [--set name=value ...] [--verbose]

The arm follows the project's control laws on an ideal arm (closed_loop.replay_control_laws: the
arm nodes' hand pipelines and ArmControllers with their filters, clutch and limits) as joint position
targets of the world's servo; the gripper is the simulator's register model (ur5_sim.gripper_model)
driven by Algorithm 3 (control_laws.GraspController) from the arm hand's grab strength while in
manipulating mode. Prints the canister lift (max height, time above 5 cm) and where it ends vs
the place target; exit 0 if lifted >= 5 cm for >= 2 s and placed within 3 cm, standing.
--set overrides PlanParams fields (e.g. --set grasp_offset=0.12 place_drop=0.02).
"""

import argparse
import dataclasses
import os
import sys
import time

import numpy as np

from hand_teleop_common.paths import package_dir
from hand_teleop_common.vocabulary import MANIPULATING
from hand_teleop_control.control_laws import GraspController
from hand_teleop_kinematics import ur5_kinematics as kin
from hand_teleop_sessions.closed_loop import replay_control_laws
from hand_teleop_sessions.plan import plan_session
from hand_teleop_sessions.plan_params import PlanParams
from hand_teleop_sessions.run_analysis import longest_run
from hand_teleop_sessions.scene import Scene, load_scene

DEFAULT_SCENE = str(package_dir('hand_teleop_description') / 'config' / 'scene.yaml')


def run(session, verbose=False):
    # deferred: ur5_sim.world loads pybullet (seconds), not needed for --help or a bad argument
    from ur5_sim.gripper_model import GripperModel
    from ur5_sim.world import World

    sc = session.scene
    cl = replay_control_laws(session)
    dt = 0.002
    world = World(dt=dt, table_height=0.75, q0=sc.q0, canister_xyz=sc.canister_xy)
    grip = GripperModel()
    grasp = GraspController()
    base = dict(
        rACT=1,
        rMOD=0,
        rGTO=0,
        rATR=0,
        rGLV=0,
        rICF=0,
        rICS=0,
        rPRA=0,
        rSPA=128,
        rFRA=100,
        rPRB=0,
        rSPB=128,
        rFRB=100,
        rPRC=0,
        rSPC=128,
        rFRC=100,
        rPRS=0,
        rSPS=0,
        rFRS=0,
    )
    grip.write(base)
    side = session.params.arm_hand
    events = sorted(session.mode_events)
    frames = session.frames
    fi = ei = 0
    mode = ''
    log = []
    t = 0.0
    k = 0
    while t < session.duration:
        while fi < len(frames) and frames[fi].t <= t:
            f = frames[fi]
            fi += 1
            while ei < len(events) and events[ei][0] <= f.t:
                mode = events[ei][1]
                ei += 1
            h = f.hand(side)
            if mode == MANIPULATING and h.is_present and grip.status()['gIMC'] == 3:
                regs = grasp.registers(h.grab_strength, f.t)
                if regs:
                    grip.write(regs)
        j = min(int(t / 0.008), len(cl.q) - 1)
        world.set_arm_targets(cl.q[j], np.zeros(6))
        grip.step(dt, world.finger_positions(), world.finger_contacts())
        world.set_finger_targets(grip.finger_targets())
        world.step()
        t += dt
        k += 1
        if k % 25 == 0:
            pos, _ = world.canister_pose()
            T = kin.forward(world.arm_state()[0])
            ph = frames[min(fi, len(frames) - 1)].hand(side).phase
            log.append((t, ph, T[:3, 3].copy(), np.array(pos) - [0, 0, 0.75], world.finger_contacts()))
    world.close()
    return log


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--scene', default=DEFAULT_SCENE)
    ap.add_argument('--canister', nargs=2, type=float)
    ap.add_argument('--place', nargs=2, type=float)
    ap.add_argument('--set', nargs='*', default=[], metavar='NAME=VALUE')
    ap.add_argument('--verbose', action='store_true')
    a = ap.parse_args(argv)
    scene = load_scene(a.scene) if os.path.isfile(a.scene) else Scene()
    if a.canister:
        scene.canister_xy = tuple(a.canister)
    if a.place:
        scene.place_xy = tuple(a.place)
    P = PlanParams()
    names = {f.name: f for f in dataclasses.fields(P)}
    for item in a.set:
        name, _, value = item.partition('=')
        if name not in names:
            ap.error(f'unknown PlanParams field {name!r}')
        cur = getattr(P, name)
        setattr(P, name, value in ('1', 'true', 'True') if isinstance(cur, bool) else type(cur)(float(value)))
    session = plan_session(scene, a.seed, params=P)
    t0 = time.time()
    log = run(session, a.verbose)
    z0 = log[0][3][2]
    h = np.array([x[3][2] - z0 for x in log])
    ts = np.array([x[0] for x in log])
    hold = longest_run(ts, h >= 0.05)
    final = log[-1][3]
    dist = float(np.hypot(*(final[:2] - np.asarray(scene.place_xy))))
    standing = abs(final[2] - z0) < 0.015
    if a.verbose:
        last = None
        for t, ph, tool, can, con in log:
            if ph != last:
                print(
                    f'{t:6.2f} {ph:22s} tool0 {np.round(tool, 3)} canister {np.round(can, 3)} contacts '
                    f'{"".join(f for f, v in con.items() if v) or "-"}'
                )
                last = ph
    ok = h.max() >= 0.05 and hold >= 2.0 and dist <= 0.03 and standing
    print(
        f'seed {a.seed}: max lift {h.max() * 100:.1f} cm, held >= 5 cm {hold:.1f} s, final canister '
        f'{np.round(final[:2], 3).tolist()} vs target {list(scene.place_xy)}: {dist * 100:.1f} cm, '
        f'standing {standing} -> {"OK" if ok else "FAIL"} ({time.time() - t0:.1f} s)'
    )
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
