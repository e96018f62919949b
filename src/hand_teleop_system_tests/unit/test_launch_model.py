"""roslaunch file checks (loaded with roslaunch's own XML loader, nothing started): every bringup,
sim or real, sets robot_description once from the description launch and runs one
robot_state_publisher on the drivers' /joint_states; sim:=false starts no simulator node; the
simulator sets no robot_description of its own; the system tests' launch trees stay so too."""

import collections
import glob
import os
import xml.etree.ElementTree as ET

import pytest
from roslaunch.config import ROSLaunchConfig
from roslaunch.xmlloader import XmlLoader

from hand_teleop_description import urdf_gen
from hand_teleop_kinematics.ur5_model import JOINT_NAMES as ARM_JOINTS

WS = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
BRINGUP = os.path.join(WS, 'src', 'hand_teleop_bringup', 'launch', 'bringup.launch')


class _CountingConfig(ROSLaunchConfig):
    """Counts how often each parameter is set (roslaunch itself lets a later one override)."""

    def __init__(self):
        super().__init__()
        self.sets = collections.Counter()

    def add_param(self, p, filename=None, verbose=True):
        self.sets[p.key] += 1
        return super().add_param(p, filename, verbose)


def load(path, *args):
    cfg = _CountingConfig()
    XmlLoader().load(path, cfg, argv=['roslaunch'] + list(args), verbose=False)
    return cfg


def rsp_nodes(cfg):
    return [n for n in cfg.nodes if n.package == 'robot_state_publisher']


BRINGUPS = [('sim:=true',), ('sim:=false',), ('sim:=false', 'console:=true'), ('sim:=true', 'console:=true')]


@pytest.mark.parametrize('args', BRINGUPS, ids=[' '.join(a) for a in BRINGUPS])
def test_one_description_one_state_publisher(args):
    cfg = load(BRINGUP, *args)
    assert cfg.sets['/robot_description'] == 1
    rsp = rsp_nodes(cfg)
    assert [n.name for n in rsp] == ['robot_state_publisher']
    assert dict(rsp[0].remap_args).get('joint_states') == '/joint_states'
    assert cfg.params['/robot_state_publisher/publish_frequency'].value == 50.0
    if 'sim:=true' in args:
        assert cfg.params['/ur5_sim/set_robot_description'].value is False


def test_real_bringup_starts_no_simulator_node():
    cfg = load(BRINGUP, 'sim:=false', 'robot_ip:=192.0.2.1', 'gripper_ip:=192.0.2.2')
    assert not [n for n in cfg.nodes if n.package == 'ur5_sim']
    assert cfg.params['/ur_driver/robot_ip'].value == '192.0.2.1'


def test_description_is_the_cell_without_simulator_parts():
    xml = load(BRINGUP, 'sim:=false').params['/robot_description'].value
    root = ET.fromstring(xml)
    joints = {j.get('name') for j in root.iter('joint')}
    assert set(ARM_JOINTS) <= joints
    assert {'table', 'base_link', 'tool0', 'palm'} <= {link.get('name') for link in root.iter('link')}
    assert not list(root.iter('contact'))
    assert xml == urdf_gen.cell_urdf(table_height=0.75, simulator_parts=False)


def test_simulator_parts_option_gives_the_pybullet_model():
    xml = load(BRINGUP, 'sim:=false', 'simulator_parts:=true').params['/robot_description'].value
    assert xml == urdf_gen.cell_urdf(table_height=0.75)  # = what ur5_sim.world loads
    with open(os.path.join(WS, 'src', 'hand_teleop_description', 'urdf', 'ur5_robotiq_cell.urdf')) as f:
        assert xml == f.read()


def test_same_frames_with_or_without_simulator_parts():
    def frames(xml):
        root = ET.fromstring(xml)
        return sorted(ET.tostring(j) for j in root.iter('joint'))

    assert frames(urdf_gen.cell_urdf(simulator_parts=False)) == frames(urdf_gen.cell_urdf())


TEST_LAUNCHES = sorted(
    glob.glob(os.path.join(WS, 'src', 'hand_teleop_system_tests', 'system', '*.test'))
    + [os.path.join(WS, 'src', 'hand_teleop_bringup', 'launch', 'demo.launch')]
)


@pytest.mark.parametrize('path', TEST_LAUNCHES, ids=[os.path.basename(p) for p in TEST_LAUNCHES])
def test_system_test_graphs_have_one_model(path):
    cfg = load(path)
    assert cfg.sets['/robot_description'] == 1
    assert len(rsp_nodes(cfg)) == 1
