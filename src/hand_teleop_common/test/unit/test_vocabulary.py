"""The shared vocabulary is consistent: categories only name declared events, modes are distinct."""

from hand_teleop_common import vocabulary as V


def test_modes_are_distinct_and_arm_modes_are_system_modes():
    assert len(set(V.SYSTEM_MODES)) == len(V.SYSTEM_MODES)
    assert set(V.ARM_MODES) < set(V.SYSTEM_MODES)
    assert V.IDLE not in V.ARM_MODES


def test_event_categories_name_declared_events():
    declared = set(V.ARM_EVENTS) | set(V.GRASP_EVENTS)
    for category in (V.LIMIT_EVENTS, V.SINGULARITY_EVENTS, V.STALE_EVENTS, V.ALARM_EVENTS):
        assert category <= declared
    assert set(V.REPORT_LIMIT_EVENTS) <= declared | {V.ACCELERATION_LIMIT}
    assert not V.LIMIT_EVENTS & V.SINGULARITY_EVENTS and not V.LIMIT_EVENTS & V.STALE_EVENTS


def test_js_module_exports_every_name_once():
    text = V.js_module()
    for name, _ in V.JS_EXPORTS:
        assert text.count('export const %s = ' % name) == 1
    assert all(len(line) <= 120 for line in text.splitlines())
