"""Compare two ROS 1 bags by their decoded content, for tests that check a regenerated bag
against a shipped one (a sha256 of the files would fail wherever another CPU, libm or numpy SIMD
kernel rounds one float operation differently).

Exact: topics, types, md5 sums, message definitions, callerids, latching, chunk compression,
message counts, bag times, and every integer, bool and string field (header stamps, seq, ids).
Floats: within `FLOAT_ATOL` plus, for float32 fields, one float32 ulp of the value (see below).
"""

import dataclasses
from typing import List

import numpy as np
from rosbags.rosbag1 import Reader

from hand_teleop_sessions import session_bag as sb  # the typestore of the installed messages

# A float64 field may differ by FLOAT_ATOL (absolute, in the field's unit: m, m/s, rad, s).
# Observed between two machines: 174 of 4917 messages differed, in palm_center, palm_normal and
# palm_direction (float64), by at most 3.9e-16 (2 ulps); no float32 field differed. The generator chains
# segments (each starts where the previous ended) and multiplies noise rotations, so a few-ulp
# difference of one libm call can propagate through ~100 segments and ~5000 samples; 1e-9 m
# allows ~1e6 ulps of such growth and is still 1e5 times below the Leap noise the generator adds
# (0.15 mm, 1 mrad), far below any physical meaning. A float32 field is the float64 value rounded to float32, so a
# float64 difference smaller than FLOAT_ATOL can still flip that rounding by one float32 ulp:
# float32 fields may differ by FLOAT_ATOL + 1 ulp(float32) of their magnitude.
FLOAT_ATOL = 1e-9


def _float_tol(dtype, a, b) -> np.ndarray:
    mag = np.maximum(np.abs(a), np.abs(b))
    if np.dtype(dtype) == np.float32:
        return FLOAT_ATOL + np.spacing(mag.astype(np.float32)).astype(float)
    return np.full(np.shape(mag), FLOAT_ATOL)


def _float32_fields(ts, msgtype: str) -> set:
    """Names of the float32 scalar fields of a type (rosbags decodes them to Python floats)."""
    return {name for name, (_, desc) in ts.fielddefs[msgtype][1] if desc == ('float32', 0)}


def _compare(ts, a, b, path: str, out: List[str], float32: bool = False):
    if type(a) is not type(b):
        out.append(f'{path}: type {type(a).__name__} vs {type(b).__name__}')
    elif dataclasses.is_dataclass(a):
        f32 = _float32_fields(ts, a.__msgtype__)
        for f in dataclasses.fields(a):
            _compare(ts, getattr(a, f.name), getattr(b, f.name), f'{path}.{f.name}', out, f.name in f32)
    elif isinstance(a, np.ndarray):
        if a.dtype != b.dtype or a.shape != b.shape:
            out.append(f'{path}: {a.dtype}{a.shape} vs {b.dtype}{b.shape}')
        elif np.issubdtype(a.dtype, np.floating):
            _compare_floats(a.astype(float), b.astype(float), a.dtype, path, out)
        elif not np.array_equal(a, b):
            out.append(f'{path}: {a.tolist()} vs {b.tolist()}')
    elif isinstance(a, (list, tuple)):
        if len(a) != len(b):
            out.append(f'{path}: length {len(a)} vs {len(b)}')
        else:
            for i, (x, y) in enumerate(zip(a, b)):
                _compare(ts, x, y, f'{path}[{i}]', out)
    elif isinstance(a, float):
        _compare_floats(np.array(a), np.array(b), np.float32 if float32 else np.float64, path, out)
    elif a != b:
        out.append(f'{path}: {a!r} vs {b!r}')


def _compare_floats(a: np.ndarray, b: np.ndarray, dtype, path: str, out: List[str]):
    same_nan = np.isnan(a) & np.isnan(b)
    err = np.where(same_nan, 0.0, np.abs(a - b))
    tol = _float_tol(dtype, a, b)
    bad = ~(err <= tol)  # a NaN on one side only is bad
    if bad.any():
        i = int(np.argmax(np.where(bad, err, -1.0)))
        where = f'{path}[{i}]' if a.ndim and a.size > 1 else path
        out.append(
            f'{where}: {float(a.flat[i])!r} vs {float(b.flat[i])!r} (|diff| {err.flat[i]:.3g} > '
            f'tolerance {tol.flat[i]:.3g})'
        )


def _header(path):
    with Reader(str(path)) as r:
        conns = {c.topic: (c.msgtype, c.digest, c.msgdef.data, c.ext.callerid, c.ext.latching) for c in r.connections}
        counts = {}
        for c in r.connections:
            counts[c.topic] = counts.get(c.topic, 0) + c.msgcount
        compression = sorted({ch.decompressor.__module__ for ch in r.chunks.values()})
    return conns, counts, compression


def bag_differences(path_a, path_b, max_report: int = 10) -> List[str]:
    """Human-readable differences between two bags (empty list = equal in content)."""
    out: List[str] = []
    ha, hb = _header(path_a), _header(path_b)
    for name, x, y in zip(('connections', 'message counts', 'chunk compression'), ha, hb):
        if x != y:
            out.append(f'{name} differ: {x!r:.300} vs {y!r:.300}')
    if out:
        return out
    ts = sb.make_typestore()
    with Reader(str(path_a)) as ra, Reader(str(path_b)) as rb:
        for n, ((ca, tna, raw_a), (cb, tnb, raw_b)) in enumerate(zip(ra.messages(), rb.messages())):
            where = f'message {n} ({ca.topic})'
            if (ca.topic, tna) != (cb.topic, tnb):
                out.append(f'{where}: topic/bag time {ca.topic} {tna} vs {cb.topic} {tnb}')
            else:
                _compare(ts, ts.deserialize_ros1(raw_a, ca.msgtype), ts.deserialize_ros1(raw_b, cb.msgtype), where, out)
            if len(out) >= max_report:
                out.append('... (more differences not listed)')
                break
    return out
