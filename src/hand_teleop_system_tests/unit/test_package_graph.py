"""ARCHITECTURE.md's package graph is the one the package.xml files declare, and it has no cycle."""

import importlib.util
import os

WS = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
_spec = importlib.util.spec_from_file_location('package_graph', os.path.join(WS, 'scripts', 'package_graph.py'))
package_graph = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(package_graph)


def test_documented_graph_is_the_declared_one():
    assert package_graph.documented() == package_graph.render(), 'run scripts/package_graph.py --write'


def test_every_package_is_in_the_graph():
    block = package_graph.render()
    missing = [p for p in package_graph.manifests() if f' {p}' not in block]
    assert not missing


def test_no_dependency_cycle():
    assert package_graph.cycles(package_graph.edges()) == []


def test_a_cycle_is_found():
    assert package_graph.cycles({('a', 'b'): 'run', ('b', 'c'): 'run', ('c', 'a'): 'test'}) == [['a', 'b', 'c', 'a']]


def test_control_and_simulator_never_depend_on_each_other():
    deps = package_graph.edges()
    assert ('hand_teleop_control', 'ur5_sim') not in deps
    assert ('ur5_sim', 'hand_teleop_control') not in deps
    for ui in ('hand_teleop_bridge', 'hand_teleop_console'):
        assert (ui, 'hand_teleop_control') not in deps
