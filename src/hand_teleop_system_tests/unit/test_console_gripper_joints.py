"""web/gripper_joints.js (the 3-D view's finger joints from the gripper registers) computes the
same joint angles as the simulator's map (ur5_sim.world finger_angles / scissor_angle), so the
console shows the fingers where the simulator puts them. Runs the module in Node."""

import json
import os
import subprocess

import pytest

from hand_teleop_common.paths import package_dir
from hand_teleop_description import urdf_gen
from ur5_sim import world

WEB = str(package_dir('hand_teleop_console') / 'web')
COUNTS = list(range(0, 256)) + [-5, 300, 139.5, 140.5]
PREFIX = {'A': 'finger_middle_', 'B': 'finger_1_', 'C': 'finger_2_'}


def run_js(body):
    """Result of a JS expression over the module's exports (JSON through stdout)."""
    src = 'import * as g from %s; process.stdout.write(JSON.stringify(%s));' % (
        json.dumps('file://' + os.path.join(WEB, 'gripper_joints.js')),
        body,
    )
    out = subprocess.run(['node', '--input-type=module', '-e', src], capture_output=True, text=True, timeout=30)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


@pytest.fixture(scope='module')
def js():
    counts = json.dumps(COUNTS)
    return run_js(
        '{fingers: %s.map(g.fingerAngles), scissor: %s.map(g.scissorAngle), '
        'msg: g.gripperJointValues({gPOA: 30, gPOB: 150, gPOC: 255, gPOS: 137}), '
        'partial: g.gripperJointValues({gPOA: 10})}' % (counts, counts)
    )


def test_finger_angles_match_the_simulator(js):
    for c, got in zip(COUNTS, js['fingers']):
        assert got == pytest.approx(list(world.finger_angles(c)), abs=1e-12), 'counts %s' % c


def test_scissor_angle_matches_the_simulator(js):
    for c, got in zip(COUNTS, js['scissor']):
        assert got == pytest.approx(world.scissor_angle(c), abs=1e-12), 'counts %s' % c


def test_message_to_urdf_joints(js):
    regs = {'A': 30, 'B': 150, 'C': 255}
    want = {PREFIX[f] + 'joint_%d' % (k + 1): a for f, c in regs.items() for k, a in enumerate(world.finger_angles(c))}
    want['palm_finger_1_joint'] = world.scissor_angle(137)
    want['palm_finger_2_joint'] = -world.scissor_angle(137)
    assert js['msg'] == pytest.approx(want, abs=1e-12)
    assert sorted(js['partial']) == ['finger_middle_joint_%d' % k for k in (1, 2, 3)]


def test_joint_names_are_in_the_simulated_urdf():
    names = set(run_js('Object.keys(g.gripperJointValues({gPOA: 0, gPOB: 0, gPOC: 0, gPOS: 0}))'))
    urdf = urdf_gen.cell_urdf()  # the simulator's robot_description
    assert len(names) == 11
    for n in names:
        assert '<joint name="%s" type="revolute">' % n in urdf, n
