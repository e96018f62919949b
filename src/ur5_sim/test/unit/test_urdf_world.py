"""Cell URDF against the UR5/3F facts, and the pybullet world: forward kinematics of the loaded
model equals the DH model, the canister rests on the table, a grasp lifts it, time stepping."""

import math
import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from hand_teleop_description import urdf_gen
from hand_teleop_kinematics import ur5_model
from ur5_sim.cell import CellConfig, SimCell
from ur5_sim.world import World, finger_angles, finger_position, scissor_angle, scissor_position

URDF_DIR = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'hand_teleop_description', 'urdf')


@pytest.fixture(scope='module')
def tree():
    return ET.fromstring(urdf_gen.cell_urdf())


def test_committed_urdf_files_match_generator():
    with open(os.path.join(URDF_DIR, 'ur5_robotiq_cell.urdf')) as f:
        assert f.read() == urdf_gen.cell_urdf()
    with open(os.path.join(URDF_DIR, 'canister.urdf')) as f:
        assert f.read() == urdf_gen.canister_urdf()


def test_ur5_joint_origins_limits_and_masses(tree):
    joints = {j.get('name'): j for j in tree.findall('joint')}
    expect_xyz = {
        'shoulder_pan_joint': (0, 0, 0.089159),
        'shoulder_lift_joint': (0, 0.13585, 0),
        'elbow_joint': (0, -0.1197, 0.425),
        'wrist_1_joint': (0, 0, 0.39225),
        'wrist_2_joint': (0, 0.093, 0),
        'wrist_3_joint': (0, 0, 0.09465),
    }
    for name, xyz in expect_xyz.items():
        j = joints[name]
        assert j.get('type') == 'revolute'
        assert tuple(map(float, j.find('origin').get('xyz').split())) == pytest.approx(xyz)
        lim = j.find('limit')
        assert float(lim.get('velocity')) == pytest.approx(math.pi, abs=1e-5)
        assert float(lim.get('effort')) == (
            150.0 if name in ('shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint') else 28.0
        )
        hi = math.pi if name == 'elbow_joint' else 2 * math.pi
        assert float(lim.get('upper')) == pytest.approx(hi, abs=1e-5)
    links = {l.get('name'): l for l in tree.findall('link')}
    for name, m in ur5_model.LINK_MASSES.items():
        assert float(links[name].find('inertial/mass').get('value')) == pytest.approx(m)
    # cylinder inertia of the upper arm (URD-k r=0.06, L=0.56)
    ia = links['upper_arm_link'].find('inertial/inertia')
    assert float(ia.get('ixx')) == pytest.approx(0.226891, abs=1e-6)
    assert float(ia.get('izz')) == pytest.approx(0.015107, abs=1e-6)
    base = joints['base_link-base_fixed_joint']
    assert tuple(map(float, base.find('origin').get('rpy').split())) == pytest.approx((0, 0, -math.pi), abs=1e-5)


def test_gripper_structure_and_limits(tree):
    joints = {j.get('name'): j for j in tree.findall('joint')}
    for pre in ('finger_1_', 'finger_2_', 'finger_middle_'):
        for k, (lo, hi) in zip((1, 2, 3), ((0.0495, 1.2218), (0.0, 1.5708), (-1.2217, -0.0523))):
            lim = joints[pre + 'joint_%d' % k].find('limit')
            assert (float(lim.get('lower')), float(lim.get('upper'))) == pytest.approx((lo, hi))
    assert joints['palm_finger_middle_joint'].get('type') == 'fixed'
    lim = joints['palm_finger_1_joint'].find('limit')
    assert (float(lim.get('lower')), float(lim.get('upper'))) == pytest.approx((-0.1784, 0.192))
    assert joints['tool0_palm_joint'].find('parent').get('link') == 'tool0'


def test_canister_dimensions():
    c = ET.fromstring(urdf_gen.canister_urdf())
    cyl = c.find('link/collision/geometry/cylinder')
    assert float(cyl.get('radius')) * 2 == pytest.approx(0.066)
    assert float(cyl.get('length')) == pytest.approx(0.115)
    assert 0.015 <= float(c.find('link/inertial/mass').get('value')) <= 0.03


def test_finger_maps_are_inverse():
    for p in (6, 30, 100, 139, 160, 200, 240):
        j1, j2, _ = finger_angles(p)
        assert finger_position(j1, j2) == pytest.approx(p, abs=0.6)
    for s in (20, 137, 230):
        assert scissor_position(scissor_angle(s)) == pytest.approx(s)


@pytest.fixture(scope='module')
def world():
    w = World()
    yield w
    w.close()


def test_tool0_matches_dh_forward_kinematics(world):
    import pybullet as pb

    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(-math.pi, math.pi, 6)
        for j, qi in zip(world.arm, q):
            pb.resetJointState(world.robot, j, qi, physicsClientId=world.cid)
        assert np.allclose(world.tool0_base(), ur5_model.dh_forward(q), atol=1e-6)
    world.reset(ur5_model.Q0, (0.6, 0.25))


def test_zero_pose_tcp_in_base_frame():
    T = ur5_model.dh_forward([0] * 6)
    assert T[:3, 3] == pytest.approx((-0.81725, -0.19145, -0.005491), abs=1e-6)
    assert ur5_model.tool_vector(T)[3:] == pytest.approx((math.pi / 2, 0, 0), abs=1e-9)


def test_canister_rests_and_arm_holds_q0(world):
    world.reset(ur5_model.Q0, (0.6, 0.25))
    for _ in range(500):
        world.step()
    pos, quat = world.canister_pose()
    assert pos == pytest.approx((0.6, 0.25, 0.75 + 0.0575), abs=2e-3)
    q, qd, _ = world.arm_state()
    assert np.allclose(q, ur5_model.Q0, atol=2e-3)


def test_grasp_lifts_canister_and_release_drops_it():
    cell = SimCell(CellConfig())
    try:
        w = cell.world
        T = w.tool0_world()
        c = T[:3, 3] + T[:3, 2] * 0.16  # in front of the palm
        cell.request_reset(canister_xy=(c[0], c[1]))
        cell.step()
        cell.gripper.write({'rACT': 1})
        for _ in range(int(1.7 * 500)):
            cell.step()
        cell.gripper.write({'rACT': 1, 'rGTO': 1, 'rPRA': 255, 'rSPA': 255, 'rFRA': 150})
        for _ in range(int(2.0 * 500)):
            cell.step()
        s = cell.gripper.status()
        assert s['gSTA'] in (1, 2) and 2 in (s['gDTA'], s['gDTB'], s['gDTC'])
        z0 = w.canister_pose()[0][2]
        assert cell.script.submit('speedj([0,-0.3,0,0,0,0], 1.0, 1.0)') is None
        for _ in range(int(2.0 * 500)):
            cell.step()
        assert w.canister_pose()[0][2] > z0 + 0.1  # lifted with the arm
        cell.gripper.write({'rACT': 1, 'rGTO': 1, 'rPRA': 0, 'rSPA': 255, 'rFRA': 150})
        for _ in range(int(2.0 * 500)):
            cell.step()
        assert w.canister_pose()[0][2] < 0.75 + 0.07  # fell back onto the table
    finally:
        cell.close()


def test_cell_clock_and_packet_ticks():
    cell = SimCell(CellConfig())
    try:
        times = []
        for _ in range(40):
            cell.step()
            if cell.rt_packet_due:
                times.append(cell.realtime_values()['time'])
        assert np.diff(times) == pytest.approx([0.008] * 9)
        v = cell.realtime_values()
        assert v['robot_mode'] == 7.0 and v['safety_mode'] == 1.0
        assert np.allclose(v['tool_vector_actual'][:3], ur5_model.dh_forward(v['q_actual'])[:3, 3], atol=1e-7)
    finally:
        cell.close()


def test_physics_rate_must_be_multiple_of_125():
    with pytest.raises(ValueError):
        SimCell(CellConfig(physics_rate=600.0))


def test_tcp_speed_matches_finite_difference_in_base_frame():
    cell = SimCell(CellConfig())
    try:
        cell.script.submit('speedj([0.5,0.2,-0.3,0.2,0.4,0.5], 10, 1.0)')
        for _ in range(300):
            cell.step()
        v = cell.realtime_values()['tcp_speed_actual']
        T0 = cell.world.tool0_base()
        cell.step()
        T1 = cell.world.tool0_base()
        assert np.allclose(v[:3], (T1[:3, 3] - T0[:3, 3]) / cell.dt, atol=2e-3)
        assert np.linalg.norm(v[:3]) > 0.1
    finally:
        cell.close()
