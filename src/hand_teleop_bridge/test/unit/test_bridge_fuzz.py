"""Hypothesis fuzz over frames: nothing a client sends may raise out of the session, and every
frame that is not a valid request gets at most status errors, never a crash or a publish of junk."""

import json

from bridge_fakes import FakeBackend, FakeConn
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hand_teleop_bridge.allow_list import ALLOW_ALL
from hand_teleop_bridge.session import OPS, ClientSession, SessionConfig
from hand_teleop_bridge.type_registry import TypeRegistry

REG = TypeRegistry()
json_leaf = st.one_of(
    st.none(), st.booleans(), st.integers(-(2**70), 2**70), st.floats(allow_nan=True), st.text(max_size=20)
)
json_value = st.recursive(
    json_leaf,
    lambda c: st.one_of(st.lists(c, max_size=4), st.dictionaries(st.text(max_size=8), c, max_size=4)),
    max_leaves=12,
)
fields = st.fixed_dictionaries(
    {},
    optional={
        'op': st.one_of(st.sampled_from(OPS), json_value),
        'id': json_value,
        'topic': st.one_of(
            st.sampled_from(['/leap_motion_input', '/system_mode', '/joint_states', 'x', '']), json_value
        ),
        'type': st.one_of(
            st.sampled_from(
                [
                    'std_msgs/String',
                    'rain_unity/Human_orion',
                    'hand_teleop_msgs/Human_Orion',
                    'std_srvs/SetBool',
                    'a/b/c',
                ]
            ),
            json_value,
        ),
        'service': st.one_of(st.sampled_from(['/rosapi/get_param', '/rosapi/topics', '/s']), json_value),
        'msg': json_value,
        'args': json_value,
        'values': json_value,
        'result': json_value,
        'queue_length': json_value,
        'throttle_rate': json_value,
        'fragment_size': json_value,
        'compression': json_value,
        'data': json_value,
        'num': json_value,
        'total': json_value,
        'level': json_value,
        'latch': json_value,
    },
)


def session():
    backend = FakeBackend(REG)
    backend.graph_topics.update({'/joint_states': 'sensor_msgs/JointState', '/system_mode': 'std_msgs/String'})
    return ClientSession(FakeConn(), backend, REG, SessionConfig(allow=ALLOW_ALL, service_timeout=0.05))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(fields, min_size=1, max_size=6), st.booleans())
def test_structured_fuzz(frames, binary):
    s = session()
    for f in frames:
        text = json.dumps(f)
        s.handle_frame(text.encode() if binary else text)
    for c in s.conn.control:
        assert c['op'] in ('status', 'service_response', 'call_service')
    for topic, m in s.backend.published:  # whatever got published is a well-formed ROS message
        import io

        m.serialize(io.BytesIO())
    s.close()


@settings(max_examples=300, deadline=None)
@given(st.one_of(st.binary(max_size=200), st.text(max_size=200)))
def test_raw_fuzz(data):
    s = session()
    s.handle_frame(data)
    assert all(c['op'] == 'status' for c in s.conn.control)
