"""scripts/demo.py ends with roslaunch's error and a non-zero status when roslaunch dies during
start-up (it polls roslaunch and checks the master before rospy.init_node), instead of waiting for
a master that never comes. Each case starts roslaunch on a free port (its own master).
(A required node dying just after the master is up can still hang demo.py: open, not covered here.)"""

import os
import subprocess
import sys
import time

import pytest

WS = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
STARTUP_TIMEOUT = 120.0  # s, demo.py --startup-timeout: the cases must end well before it

CASES = {
    # roslaunch exits at once: its master never starts.
    'invalid_xml': ('<launch>\n  <node pkg="rosbag" type="play" name="x"\n</launch>\n', 'Invalid roslaunch XML'),
}


@pytest.mark.parametrize('case', sorted(CASES))
def test_demo_ends_when_roslaunch_dies(case, tmp_path):
    launch_xml, error = CASES[case]
    launch = tmp_path / 'broken.launch'
    launch.write_text(launch_xml)
    t0 = time.monotonic()
    out = subprocess.run(
        [
            sys.executable,
            os.path.join(WS, 'scripts', 'demo.py'),
            '--launch',
            str(launch),
            '--report',
            str(tmp_path / 'report'),
            '--startup-timeout',
            str(STARTUP_TIMEOUT),
        ],
        capture_output=True,
        text=True,
        timeout=STARTUP_TIMEOUT + 60,
    )
    elapsed = time.monotonic() - t0
    assert out.returncode != 0, out.stdout + out.stderr
    assert 'roslaunch exited with status' in out.stderr, out.stderr
    assert error in out.stderr, out.stderr  # the tail of roslaunch's log is shown
    assert elapsed < STARTUP_TIMEOUT, 'ended by the start-up timeout, not by roslaunch dying'
