"""Unit tests of teleop_status: aggregation of the nodes' status messages, gripper contact edges, rest
detection and event totals (episodes, not cycles)."""

from hand_teleop_common.params import validate
from hand_teleop_control.teleop_status import (
    StatusConfig,
    TeleopStatusAggregator,
    gripper_activated,
    next_publication,
    object_detected,
    param_specs,
)
from hand_teleop_msgs.msg import ArmStatus, EventCount, GraspStatus

ACTIVE = dict(gACT=1, gIMC=3, gSTA=0, gDTA=0, gDTB=0, gDTC=0, gPOA=10, gPOB=11, gPOC=12)


def counts(events):
    return [EventCount(name=k, count=n) for k, n in events.items()]


def arm(law='reaching', events=None, latency_ms=None, **kw):
    d = dict(
        law=law,
        mode=law,
        active=True,
        hand_present=True,
        clutch_engaged=True,
        input_age=0.02,
        software_stop=False,
        latency_p50_ms=-1.0,
        latency_p99_ms=-1.0,
        latency_max_ms=-1.0,
    )
    if latency_ms:
        d.update(
            latency_n=latency_ms['n'],
            latency_p50_ms=latency_ms['p50'],
            latency_p99_ms=latency_ms['p99'],
            latency_max_ms=latency_ms['max'],
        )
    d.update(kw)
    return ArmStatus(events=counts(events or {}), **d)


def test_defaults_before_any_input():
    s = TeleopStatusAggregator().snapshot(0.0)
    assert s['mode'] == '' and s['input_age'] == -1.0 and s['latency_p50_ms'] == -1.0
    assert not s['software_stop'] and not s['arm_at_rest'] and not s['hand_present']
    assert s['gripper_position'] == [0, 0, 0] and s['recent_events'] == []


def test_params_validate_and_reject_slow_rate():
    validate(param_specs(), {})
    import pytest

    with pytest.raises(ValueError, match='status_rate'):
        validate(param_specs(), {'status_rate': 5.0})


def test_mode_change_is_reported_once():
    a = TeleopStatusAggregator()
    assert a.on_mode('reaching', 0.0)
    assert not a.on_mode('reaching', 0.1)
    assert a.on_mode('idle', 0.2)
    assert a.snapshot(0.2)['mode'] == 'idle'


def test_arm_status_fields_and_clutch_of_the_mode_node():
    a = TeleopStatusAggregator()
    a.on_mode('reaching', 0.0)
    a.on_arm_status('/reaching_node', arm('reaching', clutch_engaged=False), 1.0)
    a.on_arm_status('/manipulating_node', arm('manipulating/grasping', clutch_engaged=True, active=False), 1.0)
    s = a.snapshot(1.1)
    assert s['hand_present'] and not s['clutch_engaged']  # the reaching node's clutch counts
    assert abs(s['input_age'] - 0.12) < 1e-9  # aged by the time since the status
    a.on_mode('manipulating/grasping', 1.2)
    assert a.snapshot(1.2)['clutch_engaged']
    a.on_mode('idle', 1.3)
    assert not a.snapshot(1.3)['clutch_engaged']


def test_stale_node_status_is_ignored():
    a = TeleopStatusAggregator(StatusConfig(node_timeout=1.0))
    a.on_arm_status('/reaching_node', arm(software_stop=True), 0.0)
    assert a.snapshot(0.5)['software_stop'] and a.snapshot(0.5)['hand_present']
    s = a.snapshot(1.5)
    assert not s['software_stop'] and not s['hand_present'] and s['input_age'] == -1.0


def test_software_stop_change_is_reported_and_releases_the_clutch():
    a = TeleopStatusAggregator()
    a.on_mode('reaching', 0.0)
    assert not a.on_arm_status('/reaching_node', arm(), 0.0)
    assert a.on_arm_status('/reaching_node', arm(software_stop=True), 0.1)
    assert not a.on_arm_status('/reaching_node', arm(software_stop=True), 0.2)
    s = a.snapshot(0.2)
    assert s['software_stop'] and not s['clutch_engaged']
    assert a.on_arm_status('/reaching_node', arm(software_stop=False), 0.3)


def test_event_totals_count_episodes_and_recent_window():
    a = TeleopStatusAggregator(StatusConfig(recent_window=0.5))
    for i in range(5):  # one 0.5 s velocity-limit episode reported in 5 periods
        a.on_arm_status('/reaching_node', arm(events={'velocity_limit': 12, 'singularity': 3}), 0.1 * i)
    a.on_arm_status('/reaching_node', arm(events={}), 0.5)
    a.on_arm_status('/reaching_node', arm(events={'velocity_limit': 1, 'stale_hand': 100}), 0.6)
    a.on_grasp_status(GraspStatus(events=counts({'gripper_command_ignored': 1})), 0.6)
    s = a.snapshot(0.7)
    assert (s['limit_events'], s['singularity_events'], s['stale_events']) == (2, 1, 1)
    assert s['recent_events'] == ['gripper_command_ignored', 'singularity', 'stale_hand', 'velocity_limit']
    assert a.snapshot(1.2)['recent_events'] == []


def test_latency_keeps_the_last_measurement():
    a = TeleopStatusAggregator()
    a.on_arm_status('/reaching_node', arm(latency_ms={'n': 10, 'p50': 1.5, 'p99': 4.0, 'max': 5.0}), 0.0)
    a.on_arm_status('/reaching_node', arm(latency_ms=None), 0.1)
    s = a.snapshot(0.2)
    assert (s['latency_p50_ms'], s['latency_p99_ms']) == (1.5, 4.0)


def test_bad_status_is_counted_and_ignored():
    a = TeleopStatusAggregator()
    for bad in ('not a status', [1, 2], None, arm(input_age=float('nan'))):
        a.on_arm_status('/reaching_node', bad, 0.0)
    a.on_grasp_status('{', 0.0)
    assert a.bad_inputs == 4  # the last one is a status: its bad fields are ignored
    s = a.snapshot(0.0)
    assert s['input_age'] == -1.0 and s['recent_events'] == []


def test_gripper_contact_rising_edges():
    a = TeleopStatusAggregator()
    assert not a.on_gripper_input(ACTIVE, 0.0)
    s = a.snapshot(0.0)
    assert s['gripper_activated'] and s['gripper_position'] == [10, 11, 12] and not s['object_detected']
    holding = dict(ACTIVE, gSTA=2, gDTA=2, gDTB=2, gDTC=2, gPOA=120)
    assert a.on_gripper_input(holding, 0.1)
    assert not a.on_gripper_input(holding, 0.2)  # still holding: no new edge
    assert a.snapshot(0.2)['grasp_contacts'] == 1
    assert a.on_gripper_input(dict(ACTIVE, gSTA=3, gDTA=3, gDTB=3, gDTC=3), 0.3)  # released
    assert a.on_gripper_input(dict(ACTIVE, gDTB=1), 0.4)  # contact while opening counts too
    s = a.snapshot(0.4)
    assert s['object_detected'] and s['grasp_contacts'] == 2


def test_contact_needs_an_activated_gripper():
    assert not object_detected(dict(ACTIVE, gIMC=1, gSTA=2, gDTA=2))
    assert object_detected(dict(ACTIVE, gSTA=1))
    assert not gripper_activated(dict(ACTIVE, gIMC=2))
    assert not gripper_activated(dict(ACTIVE, gACT=0))


def test_rest_detection_needs_rest_time_below_threshold():
    a = TeleopStatusAggregator(StatusConfig(rest_speed=0.01, rest_time=0.1, joint_state_timeout=0.5))
    t = 0.0
    for _ in range(10):
        a.on_joint_state([0.0] * 6, [0.5, 0, 0, 0, 0, 0], t)
        t += 0.008
    assert not a.arm_at_rest(t)
    t_stop = t
    while t < t_stop + 0.09:
        a.on_joint_state([0.0] * 6, [0.005, 0, 0, 0, 0, -0.009], t)
        t += 0.008
    assert not a.arm_at_rest(t)  # below threshold, not long enough
    while t < t_stop + 0.2:
        a.on_joint_state([0.0] * 6, [0.0] * 6, t)
        t += 0.008
    assert a.arm_at_rest(t)
    a.on_joint_state([0.0] * 6, [0, 0, 0, 0, 0, -0.02], t)  # one joint moves again
    assert not a.arm_at_rest(t)
    # joint_states stop: not at rest (unknown)
    a.on_joint_state([0.0] * 6, [0.0] * 6, t + 0.01)
    assert not a.arm_at_rest(t + 0.7)


def test_rest_from_position_differences_without_velocities():
    a = TeleopStatusAggregator(StatusConfig(rest_time=0.05))
    q = 0.0
    for i in range(20):
        q += 0.004  # 0.5 rad/s
        a.on_joint_state([q] * 6, [], 0.008 * i)
    assert not a.arm_at_rest(0.16)
    for i in range(20, 40):
        a.on_joint_state([q] * 6, [], 0.008 * i)
    assert a.arm_at_rest(0.32)
    a.on_joint_state([float('nan')] * 6, [], 0.33)
    assert a.bad_inputs == 1


def test_at_once_publications_keep_the_periodic_schedule():
    assert next_publication(1.0, 0.1, 0.95) == 1.0  # at once, before the period is due
    assert abs(next_publication(1.0, 0.1, 1.02) - 1.1) < 1e-12
    assert abs(next_publication(1.0, 0.1, 1.5) - 1.6) < 1e-12  # fell behind: from now
