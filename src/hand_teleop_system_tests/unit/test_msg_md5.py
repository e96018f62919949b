"""The four paper messages must be md5-identical to the originals (reference/messages.md), both as
generated Python classes and as `rosmsg md5` reports them."""

import subprocess

import pytest

from hand_teleop_msgs.msg import Hand_Orion, Human_Orion, SModel_robot_input, SModel_robot_output

EXPECTED = {
    'Human_Orion': (Human_Orion, '68d6ddc9f4bdf28d17d047e58c8d08d8'),
    'Hand_Orion': (Hand_Orion, '70f41cb3af7827caf205ea4ae0ba2ae6'),
    'SModel_robot_output': (SModel_robot_output, '31ba91390a569c669af204c3d006a806'),
    'SModel_robot_input': (SModel_robot_input, '4d0701156e580a420c48833f57bc83f3'),
}


@pytest.mark.parametrize('name', sorted(EXPECTED))
def test_generated_class_md5(name):
    cls, md5 = EXPECTED[name]
    assert cls._md5sum == md5


@pytest.mark.parametrize('name', sorted(EXPECTED))
def test_rosmsg_md5(name):
    out = subprocess.run(['rosmsg', 'md5', 'hand_teleop_msgs/' + name], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == EXPECTED[name][1]


def test_field_order_of_command_registers():
    assert SModel_robot_output.__slots__ == [
        'rACT',
        'rMOD',
        'rGTO',
        'rATR',
        'rGLV',
        'rICF',
        'rICS',
        'rPRA',
        'rSPA',
        'rFRA',
        'rPRB',
        'rSPB',
        'rFRB',
        'rPRC',
        'rSPC',
        'rFRC',
        'rPRS',
        'rSPS',
        'rFRS',
    ]
