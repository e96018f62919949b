"""Declared, validated node parameters (no ROS import).

Each node declares its parameters once as a list of `Param` (name, type, default, unit, meaning,
allowed range). `validate()` turns a raw dict (from YAML or the ROS parameter server) into a
read-only namespace, or raises `ParamError` naming the first bad parameter, so a node can refuse
to start with a message that says what to fix. Unknown keys are errors too (typos must not be
silently ignored).
"""

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, Callable, Optional, Sequence

import yaml


class ParamError(ValueError):
    """A parameter is missing, of the wrong type or out of range; the message names it."""


@dataclass(frozen=True)
class Param:
    name: str
    type: type  # float, int, bool, str, list
    default: Any
    unit: str = ''  # e.g. 'm', 's', 'rad/s', '' for unitless
    doc: str = ''
    min: Optional[float] = None  # inclusive bounds for numbers
    max: Optional[float] = None
    choices: Optional[Sequence] = None  # allowed values (str or numbers)
    length: Optional[int] = None  # required length for lists
    check: Optional[Callable[[Any], Optional[str]]] = None  # returns an error text or None


def _coerce(p: Param, value):
    if p.type is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParamError(f'parameter {p.name!r} must be a number ({p.unit or "unitless"}), got {value!r}')
        value = float(value)
        if not math.isfinite(value):
            raise ParamError(f'parameter {p.name!r} must be finite, got {value!r}')
    elif p.type is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParamError(f'parameter {p.name!r} must be an integer, got {value!r}')
    elif p.type is bool:
        if not isinstance(value, bool):
            raise ParamError(f'parameter {p.name!r} must be true or false, got {value!r}')
    elif p.type is str:
        if not isinstance(value, str):
            raise ParamError(f'parameter {p.name!r} must be a string, got {value!r}')
    elif p.type is list:
        if not isinstance(value, (list, tuple)):
            raise ParamError(f'parameter {p.name!r} must be a list, got {value!r}')
        value = list(value)
        if p.length is not None and len(value) != p.length:
            raise ParamError(f'parameter {p.name!r} must have {p.length} elements, got {len(value)}')
        for v in value:
            if isinstance(v, (int, float)) and not isinstance(v, bool) and not math.isfinite(v):
                raise ParamError(f'parameter {p.name!r} must contain finite numbers, got {value!r}')
    return value


def _check_range(p: Param, value):
    nums = value if isinstance(value, list) else [value]
    for v in nums:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        if p.min is not None and v < p.min:
            raise ParamError(f'parameter {p.name!r} must be >= {p.min} {p.unit}, got {value!r}')
        if p.max is not None and v > p.max:
            raise ParamError(f'parameter {p.name!r} must be <= {p.max} {p.unit}, got {value!r}')
    if p.choices is not None and value not in p.choices:
        raise ParamError(f'parameter {p.name!r} must be one of {list(p.choices)}, got {value!r}')
    if p.check is not None:
        err = p.check(value)
        if err:
            raise ParamError(f'parameter {p.name!r}: {err} (got {value!r})')


def validate(specs: Sequence[Param], raw: Optional[dict] = None, allow_unknown: bool = False) -> SimpleNamespace:
    """Validate `raw` against `specs`; missing keys take their defaults. Returns a namespace."""
    raw = dict(raw or {})
    known = {p.name for p in specs}
    unknown = sorted(k for k in raw if k not in known)
    if unknown and not allow_unknown:
        raise ParamError(f'unknown parameter(s) {unknown}; known: {sorted(known)}')
    out = {}
    for p in specs:
        value = raw.get(p.name, p.default)
        value = _coerce(p, value)
        _check_range(p, value)
        out[p.name] = tuple(value) if isinstance(value, list) else value
    return SimpleNamespace(**out)


def load_yaml(path: str) -> dict:
    """Read a flat YAML mapping of parameters."""
    with open(path) as f:
        data = yaml.safe_load(f) or {}
    if not isinstance(data, dict):
        raise ParamError(f'{path}: expected a mapping of parameters, got {type(data).__name__}')
    return data


def describe(specs: Sequence[Param]) -> str:
    """Markdown table of the parameters (for README/docs generation)."""
    rows = ['| name | type | default | unit | meaning |', '|---|---|---|---|---|']
    for p in specs:
        rows.append(f'| `{p.name}` | {p.type.__name__} | `{p.default!r}` | {p.unit} | {p.doc} |')
    return '\n'.join(rows)


__all__ = ['Param', 'ParamError', 'validate', 'load_yaml', 'describe']
