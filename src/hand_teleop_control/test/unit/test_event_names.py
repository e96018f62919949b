"""Every status event name the control package emits is declared in hand_teleop_common.vocabulary
(the categories teleop_status counts and the console colours are built from those names)."""

import ast
import glob
import os

from hand_teleop_common import vocabulary as V

PKG = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..')
SOURCES = sorted(
    glob.glob(os.path.join(PKG, 'src', 'hand_teleop_control', '**', '*.py'), recursive=True)
    + glob.glob(os.path.join(PKG, 'nodes', '*.py'))
)
PREFIXES = (V.IK_EVENT_PREFIX, V.GRIPPER_COMMAND_PREFIX)


def _name(node):
    return node.attr if isinstance(node, ast.Attribute) else getattr(node, 'id', '')


def _strings(node):
    """String constants an event argument can be: 'x', ['x'], 'a' if c else 'b', 'prefix' + x."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return [node.value]
    if isinstance(node, ast.List):
        return [s for e in node.elts for s in _strings(e)]
    if isinstance(node, ast.IfExp):
        return _strings(node.body) + _strings(node.orelse)
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
        return [s + '*' for s in _strings(node.left)]
    return []


def emitted_event_names(tree):
    """Event names in count('x') / _count('x'), *events.append('x'), events['x'], the event lists given
    to _command / _ramp_down, and the strings returned by _reason_* methods."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.args:
            f, recv = node.func.attr, _name(node.func.value)
            if f in ('count', '_count') or (f == 'append' and recv.endswith('events')):
                names.update(_strings(node.args[0]))
            elif f in ('_command', '_ramp_down'):
                names.update(s for a in node.args if isinstance(a, ast.List) for s in _strings(a))
        elif isinstance(node, ast.Subscript) and _name(node.value) == 'events':
            names.update(_strings(node.slice))
        elif isinstance(node, ast.FunctionDef) and node.name.startswith('_reason'):
            names.update(
                s
                for r in ast.walk(node)
                if isinstance(r, ast.Return) and r.value is not None
                for s in _strings(r.value)
                if s
            )
    return names


def test_every_declared_node_event_is_emitted():
    found = set()
    for path in SOURCES:
        with open(path, encoding='utf-8') as f:
            found |= emitted_event_names(ast.parse(f.read()))
    assert found == set(V.ARM_EVENTS) | set(V.GRASP_EVENTS) | {p + '*' for p in PREFIXES}


def test_every_emitted_event_name_is_declared():
    declared = set(V.ARM_EVENTS) | set(V.GRASP_EVENTS) | {p + '*' for p in PREFIXES}
    for path in SOURCES:
        with open(path, encoding='utf-8') as f:
            names = emitted_event_names(ast.parse(f.read()))
        assert names <= declared, (os.path.basename(path), sorted(names - declared))
