"""The system tests run the shipped configuration: nothing under src/hand_teleop_system_tests/system
(config YAMLs, launch files, *.test: <rosparam> loads and inline blocks, <param>, arguments passed to included launch
files) sets a parameter of the system under test outside the explicit allow-list below. A test
that needs a safety or timing value (timeout, acceleration, speed limit, simulator lag) must ship
it in the node's YAML instead, with its reason (docs/STOP_CHAIN.md)."""

import os
import re
import xml.etree.ElementTree as ET

import pytest
import yaml

WS = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SYSTEM = os.path.join(WS, 'src', 'hand_teleop_system_tests', 'system')

# Parameters a system test may set, as 'node/parameter'. Nothing here is a timing or safety value
# of the graph under test:
ALLOWED_PARAMS = {
    # test-only ports, so a simulator left running on the default ports never answers the drivers
    'ur5_sim/primary_port',
    'ur5_sim/secondary_port',
    'ur5_sim/realtime_port',
    'ur5_sim/modbus_port',
    'ur_driver/primary_port',
    'ur_driver/realtime_port',
    'gripper_driver/gripper_port',
    'hand_teleop_bridge/port',
    'console_node/port',
    # addresses: the real-robot bringup test puts the simulated robot at its own loopback address
    'ur5_sim/host',
    # the ground-truth instrument: /sim/* exists only in the simulator and no node under test reads
    # it; its rate is the tests' time resolution (8 ms samples at 125 Hz for the 50 ms stop bounds)
    'ur5_sim/truth_rate',
    # the scene the system acts on (the generated-session test moves canister and target)
    'ur5_sim/canister_xy',
    'ur5_sim/canister_yaw',
    'ur5_sim/place_target_xyz',
    # render load of the cameras in the browser console test: no node of the control path reads an
    # image; the console only has to show each camera changing
    'ur5_sim/camera_rate',
}
# Arguments a system test may pass to an included launch file: which components run, addresses and ports, the
# scene file, roslaunch's required flag (kill tests), and extra_config (whose files are checked
# like the others). Never a whole node config (regulator_config, sim_config, ...).
ALLOWED_ARGS = {
    'sim',
    'bridge',
    'bridge_port',
    'cameras',
    'console',
    'console_port',
    'gripper_port',
    'robot_ip',
    'gripper_ip',
    'scene',
    'required',
    'extra_config',
}


def _resolve(path, here):
    """$(dirname) and $(find pkg) of a launch file attribute; None if it holds another substitution."""
    path = path.replace('$(dirname)', here)
    path = re.sub(r'\$\(find hand_teleop_system_tests\)', os.path.join(WS, 'src', 'hand_teleop_system_tests'), path)
    path = re.sub(r'\$\(find (\w+)\)', lambda m: os.path.join(WS, 'src', m.group(1)), path)
    return None if '$(' in path else os.path.normpath(path)


def _join(ns, name):
    if name.startswith('/'):
        return name.strip('/')
    return '/'.join(p for p in (ns.strip('/'), name.strip('/')) if p)


def _flatten(ns, value):
    """'ns/key/...' names of the leaves of a YAML mapping loaded at namespace ns (a mapping below a
    node's parameter counts as that parameter)."""
    if not isinstance(value, dict) or ns.count('/') >= 1:
        return [ns]
    out = []
    for k, v in value.items():
        out += _flatten(_join(ns, str(k)), v)
    return out


def yaml_params(path, ns=''):
    with open(path) as f:
        return _flatten(ns, yaml.safe_load(f) or {})


def launch_settings(path, arg_values=None):
    """(parameter names, [(arg name, value)] passed to includes, files loaded by <rosparam>) of one
    launch/test file. arg_values: {arg: [values]} passed to this file's $(arg ...) from elsewhere."""
    here = os.path.dirname(os.path.abspath(path))
    params, args, files, unresolved = [], [], [], []
    tree = ET.parse(path)

    def walk(el, ns):
        for child in el:
            tag = child.tag
            if tag == 'test':
                continue  # the test node's own parameters
            if tag == 'group':
                walk(child, _join(ns, child.get('ns', '')))
            elif tag == 'node':
                walk(child, _join(ns, child.get('ns', '') + '/' + child.get('name', '')))
            elif tag == 'include':
                for a in child.findall('arg'):  # $(dirname) is the passing file's
                    args.append((a.get('name'), (a.get('value') or '').replace('$(dirname)', here)))
            elif tag == 'param':
                params.append(_join(ns, child.get('name')))
            elif tag == 'rosparam':
                where = _join(ns, child.get('ns', ''))
                if child.get('command', 'load') != 'load':
                    continue
                if child.get('file'):
                    f = child.get('file')
                    m = re.fullmatch(r'\$\(arg (\w+)\)', f)
                    for cand in (arg_values or {}).get(m.group(1), []) if m else [f]:
                        r = _resolve(cand, here)
                        (files.append((r, where)) if r else unresolved.append(cand))
                elif (child.text or '').strip():
                    params.extend(_flatten(where, yaml.safe_load(child.text) or {}))

    walk(tree.getroot(), '')
    return params, args, files, unresolved


def system_test_files():
    out = []
    for sub, ext in (('config', '.yaml'), ('launch', '.launch'), ('', '.test')):
        d = os.path.join(SYSTEM, sub)
        out += sorted(os.path.join(d, n) for n in os.listdir(d) if n.endswith(ext))
    return out


def overrides(files):
    """Every setting outside the allow-lists in `files` (YAML, launch or test): list of strings."""
    bad = []
    xml_files = [f for f in files if not f.endswith('.yaml')]
    passed = {}
    for f in xml_files:  # values given to $(arg ...) anywhere
        for name, value in launch_settings(f)[1]:
            passed.setdefault(name, []).append(value)
    checked = set()
    for f in files:
        rel = os.path.relpath(f, WS)
        if f.endswith('.yaml'):
            bad += ['%s: %s' % (rel, p) for p in yaml_params(f) if p not in ALLOWED_PARAMS]
            checked.add(os.path.abspath(f))
            continue
        params, args, loaded, unresolved = launch_settings(f, passed)
        bad += ['%s: <param>/<rosparam> %s' % (rel, p) for p in params if p not in ALLOWED_PARAMS]
        bad += ['%s: include arg %s:=%s' % (rel, n, v) for n, v in args if n not in ALLOWED_ARGS]
        bad += ['%s: cannot resolve the loaded file %s' % (rel, u) for u in unresolved]
        for path, ns in loaded:
            if not os.path.isfile(path):
                bad.append('%s: loads a missing file %s' % (rel, path))
            elif ns or os.path.abspath(path) not in checked:
                bad += [
                    '%s: %s (loaded by %s)' % (os.path.relpath(path, WS), p, rel)
                    for p in yaml_params(path, ns)
                    if p not in ALLOWED_PARAMS
                ]
    return sorted(set(bad))


def test_system_tests_run_the_shipped_configuration():
    bad = overrides(system_test_files())
    assert not bad, (
        'system test files override parameters of the system under test (ship the value in '
        'the node YAML with its reason instead):\n  ' + '\n  '.join(bad)
    )


def test_the_system_test_files_are_found():
    names = {os.path.basename(f) for f in system_test_files()}
    assert {
        'system_test.yaml',
        'bringup_under_test.launch',
        'killable_cell.launch',
        'stale_input_stop.test',
        'pick_and_place_generated.test',
    } <= names


SAMPLE_TEST = '''<launch>
  <include file="$(dirname)/launch/bringup_under_test.launch">
    <arg name="extra_config" value="$(dirname)/timing.yaml"/>
    <arg name="regulator_config" value="$(dirname)/my_regulator.yaml"/>
  </include>
  <param name="/reaching_node/hand_timeout" value="0.03"/>
  <group ns="ur_driver"><param name="command_timeout" value="0.02"/></group>
  <rosparam ns="ur5_sim">
    max_lag: 0.01
    truth_rate: 125.0
    realtime_port: 31003
  </rosparam>
  <node pkg="x" type="y" name="publishing_regulator"><param name="stale_timeout" value="0.02"/></node>
  <test test-name="t" pkg="hand_teleop_system_tests" type="stop_test.py"><param name="bound" value="1"/></test>
</launch>
'''
SAMPLE_LAUNCH = '''<launch>
  <arg name="extra_config" default=""/>
  <rosparam if="$(eval arg('extra_config') != '')" command="load" file="$(arg extra_config)"/>
  <rosparam command="load" ns="manipulating_node" file="$(dirname)/node.yaml"/>
</launch>
'''


@pytest.fixture
def sample(tmp_path):
    (tmp_path / 'launch').mkdir()
    (tmp_path / 'sample.test').write_text(SAMPLE_TEST)
    (tmp_path / 'launch' / 'bringup_under_test.launch').write_text(SAMPLE_LAUNCH)
    (tmp_path / 'launch' / 'node.yaml').write_text('speedj_acceleration: 15.0\n')
    (tmp_path / 'timing.yaml').write_text(
        'publishing_regulator: {stop_acceleration: 40.0}\nur_driver: {realtime_port: 31003}\n'
    )
    (tmp_path / 'ports.yaml').write_text(
        'ur5_sim: {primary_port: 31001, truth_rate: 125.0}\nreaching_node: {a_max: [9, 9, 9, 9, 9, 9]}\n'
    )
    return tmp_path


def test_the_check_fails_on_each_kind_of_override(sample):
    files = [
        str(sample / 'ports.yaml'),
        str(sample / 'launch' / 'bringup_under_test.launch'),
        str(sample / 'sample.test'),
    ]
    found = '\n'.join(overrides(files))
    for what in (
        'reaching_node/a_max',
        'regulator_config',
        'reaching_node/hand_timeout',
        'ur_driver/command_timeout',
        'ur5_sim/max_lag',
        'publishing_regulator/stale_timeout',
        'publishing_regulator/stop_acceleration',
        'manipulating_node/speedj_acceleration',
    ):
        assert what in found, what
    for fine in ('primary_port', 'realtime_port', 'truth_rate', 'extra_config', '/bound'):
        assert fine not in found, fine
