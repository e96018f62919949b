"""The four node YAMLs validate against the declared parameters, set every key, and bad values
are refused with the parameter's name."""

import os

import pytest

from hand_teleop_common.params import ParamError, load_yaml, validate
from hand_teleop_control import control_params as cp
from hand_teleop_control.control_laws import MANIPULATING, REACHING

CONFIG = os.path.join(os.path.dirname(__file__), '..', '..', 'config')
FILES = {
    'reaching_node': cp.ARM_CONFIG_FILES[REACHING],
    'manipulating_node': cp.ARM_CONFIG_FILES[MANIPULATING],
    'grasping_node': ('grasping.yaml',),
    'gesture_mode_node': ('gesture_mode.yaml',),
}


def load(node):
    """The node's parameters as its launch loads them (later files over earlier ones)."""
    raw = {}
    for f in FILES[node]:
        raw.update(load_yaml(os.path.join(CONFIG, f)))
    return raw


@pytest.mark.parametrize('node', sorted(FILES))
def test_yaml_complete_and_valid(node):
    specs = cp.NODE_SPECS[node]()
    raw = load(node)
    assert set(raw) == {p.name for p in specs}
    ns = validate(specs, raw)
    if node == 'reaching_node':
        assert cp.arm_config_from(ns, REACHING).c1 == 0.9
    elif node == 'manipulating_node':
        assert cp.arm_config_from(ns, MANIPULATING).dt == pytest.approx(0.008)
    elif node == 'grasping_node':
        assert cp.grasp_config_from(ns).c2 == 0.1
    else:
        assert cp.gesture_config_from(ns).hold_time > 0
    if node != 'grasping_node':
        cp.mapping_from(ns)


def test_yaml_comments_have_units():
    for f in sorted(set(f for files in FILES.values() for f in files)):
        for line in open(os.path.join(CONFIG, f)):
            if line.strip() and not line.startswith('#'):
                assert '# [' in line, line


@pytest.mark.parametrize(
    'node,key,value',
    [
        ('reaching_node', 'c1', 1.5),
        ('reaching_node', 'qd_max', [1.0] * 5),
        ('reaching_node', 'hand', 'both'),
        ('reaching_node', 'unity_to_base', [1, 0, 0, 0, 1, 0, 0, 0, 1]),
        ('manipulating_node', 'rate', 'fast'),
        ('grasping_node', 'force', 300),
        ('gesture_mode_node', 'hold_time', -1.0),
        ('reaching_node', 'c_1', 0.9),
    ],
)
def test_bad_values_name_the_parameter(node, key, value):
    with pytest.raises(ParamError) as e:
        validate(cp.NODE_SPECS[node](), {key: value})
    assert key in str(e.value)


def test_inconsistent_combinations_name_the_parameter():
    ns = validate(cp.arm_param_specs(REACHING), {'c1': 0.8, 'c1_release': 0.9})
    with pytest.raises(ValueError, match='c1_release'):
        cp.arm_config_from(ns, REACHING)
    ns = validate(cp.arm_param_specs(REACHING), {'workspace_min': [0, 0, 1.0], 'workspace_max': [1, 1, 0.5]})
    with pytest.raises(ValueError, match='workspace'):
        cp.arm_config_from(ns, REACHING)
    ns = validate(cp.arm_param_specs(MANIPULATING), {'w_stop': 0.1, 'w_slow': 0.01})
    with pytest.raises(ValueError, match='w_stop'):
        cp.arm_config_from(ns, MANIPULATING)
    ns = validate(cp.gesture_param_specs(), {'open_grab_on': 0.3, 'open_grab_off': 0.2})
    with pytest.raises(ValueError, match='gesture'):
        cp.gesture_config_from(ns)


@pytest.mark.parametrize('node', sorted(FILES))
def test_declared_defaults_are_the_shipped_values(node):
    # one source: a parameter left out of a test's dict takes the value the node ships with
    raw = load(node)
    for p in cp.NODE_SPECS[node]():
        shipped = list(raw[p.name]) if isinstance(raw[p.name], (list, tuple)) else raw[p.name]
        default = list(p.default) if isinstance(p.default, (list, tuple)) else p.default
        assert default == shipped, p.name


@pytest.mark.parametrize('law', [REACHING, MANIPULATING])
def test_shipped_arm_config_is_the_nodes(law):
    node = 'reaching_node' if law == REACHING else 'manipulating_node'
    assert cp.shipped_arm_config(law) == cp.arm_config_from(validate(cp.NODE_SPECS[node](), load(node)), law)
