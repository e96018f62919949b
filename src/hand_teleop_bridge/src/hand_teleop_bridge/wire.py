"""rosbridge v2 wire format: decode incoming WebSocket payloads, encode outgoing ones (no ROS import).

Incoming JSON may arrive in text frames (str) or binary frames (bytes, as ROS# sends it); both
are parsed directly as UTF-8 JSON (no repr/brace-scan fallback as in rosbridge_suite). In BSON
mode every incoming frame must be one BSON document. Outgoing JSON is ASCII-only (ROS# decodes
frames as ASCII) and compact; non-finite floats are handled by `dumps_json` (see NONFINITE_*).
"""

import json
import math

from hand_teleop_bridge.errors import ProtocolError

# How NaN/+Inf/-Inf floats leave in JSON mode. rosbridge_suite sends null; we keep that default
# (roslibpy/roslibjs read it as None/null). 'drop_message' refuses to send such a message in JSON
# at all, for clients (ROS#) whose serializers cannot read null into a double.
NONFINITE_NULL = 'null'
NONFINITE_DROP = 'drop_message'
NONFINITE_MODES = (NONFINITE_NULL, NONFINITE_DROP)


class NonFiniteInMessage(ValueError):
    """Raised by dumps_json in 'drop_message' mode when a value is NaN or infinite."""


def _nan_token(token):
    # json.loads accepts the non-standard NaN/Infinity tokens; keep them as floats so the message
    # conversion can reject them per field with a clear error (see msg_convert).
    return float(token.replace('Infinity', 'inf'))


_decode = json.JSONDecoder(parse_constant=_nan_token).decode


def decode_json_frame(data):
    """Parse one text or binary frame as a JSON object. Raises ProtocolError on anything else."""
    if isinstance(data, (bytes, bytearray, memoryview)):
        data = bytes(data)
        try:
            text = data.decode('utf-8')
        except UnicodeDecodeError as e:
            raise ProtocolError(f'binary frame is not UTF-8 JSON: {e}') from None
    else:
        text = data
    try:
        obj = _decode(text)
    except (ValueError, RecursionError) as e:
        raise ProtocolError(f'bad JSON: {e}') from None
    if not isinstance(obj, dict):
        raise ProtocolError(f'a rosbridge message must be a JSON object, got {type(obj).__name__}')
    return obj


def decode_bson_frame(data):
    """Parse one binary frame as a BSON document (bson_only_mode)."""
    import bson  # pymongo's bson; imported lazily so JSON-only use needs no pymongo

    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise ProtocolError('bson_only_mode: text frames are not accepted, send BSON in binary frames')
    try:
        obj = bson.decode(bytes(data))
    except Exception as e:  # bson raises several types (InvalidBSON, IndexError, ...)
        raise ProtocolError(f'bad BSON: {e}') from None
    return _bson_plain(obj)


def _bson_plain(v):
    """bson.Binary -> bytes, nested documents -> dict (bson.decode already gives dicts)."""
    if isinstance(v, dict):
        return {k: _bson_plain(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_bson_plain(x) for x in v]
    if isinstance(v, bytes):
        return bytes(v)
    return v


def encode_bson(obj):
    import bson

    return bson.encode(obj)


_dumps_strict = json.JSONEncoder(ensure_ascii=True, separators=(',', ':'), allow_nan=False).encode


def _replace_nonfinite(v):
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, dict):
        return {k: _replace_nonfinite(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_replace_nonfinite(x) for x in v]
    return v


def dumps_json(obj, nonfinite=NONFINITE_NULL):
    """Compact ASCII JSON. The common all-finite case costs one strict encode."""
    try:
        return _dumps_strict(obj)
    except ValueError:
        if nonfinite == NONFINITE_DROP:
            raise NonFiniteInMessage('message contains NaN or infinite floats') from None
        return _dumps_strict(_replace_nonfinite(obj))


def publish_frame(topic, msg_json):
    """The outgoing publish op around an already-encoded msg (encoded once per ROS message)."""
    return '{"op":"publish","topic":%s,"msg":%s}' % (_dumps_strict(topic), msg_json)


def split_fragments(text, fragment_size, msg_id):
    """Cut an encoded message into `fragment` ops of at most fragment_size characters of data.

    Unlike rosbridge_suite (which sends `total` as a float), `total` is an integer.
    """
    if fragment_size <= 0 or len(text) <= fragment_size:
        return [text]
    pieces = [text[i : i + fragment_size] for i in range(0, len(text), fragment_size)]
    total = len(pieces)
    return [
        _dumps_strict({'op': 'fragment', 'id': msg_id, 'data': p, 'num': n, 'total': total})
        for n, p in enumerate(pieces)
    ]
