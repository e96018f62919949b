"""The operator console works from a catkin install space.

`catkin_make install` of hand_teleop_console and its dependencies into a temporary build, devel
and install prefix, in an environment without this workspace's devel space; then, with only the
install space sourced, `roslaunch hand_teleop_console console.launch port:=0` (which starts its own
master on a free port) must run the installed console_node.py, find web/ and the npm vendor files
under <prefix>/share/hand_teleop_console and serve them with the right content types.
Takes ~30 s (the build ~18 s) on the 2-core VM.
"""

import glob
import os
import re
import signal
import socket
import subprocess
import time
import urllib.error
import urllib.request
import xmlrpc.client

import pytest

from hand_teleop_console.http_server import VENDOR_FILES

PKG = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
WS = os.path.dirname(os.path.dirname(PKG))
VENV_BIN = os.path.join(WS, '.venv', 'bin')
JS = 'application/javascript; charset=utf-8'


def free_port():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def clean_env(home):
    """An environment that knows nothing of this workspace's devel space (nor any ROS workspace)."""
    return {
        'HOME': home,
        'LANG': 'C.UTF-8',
        'ROS_PYTHON_VERSION': '3',
        'ROS_HOME': os.path.join(home, 'ros'),
        'PATH': os.pathsep.join([VENV_BIN, '/usr/local/bin', '/usr/bin', '/bin']),
    }


def tail(path, n=40):
    with open(path, errors='replace') as f:
        return ''.join(f.readlines()[-n:])


@pytest.fixture(scope='module')
def install(tmp_path_factory):
    """<tmp>/install, built from this workspace's sources."""
    tmp = str(tmp_path_factory.mktemp('console_install'))
    log = os.path.join(tmp, 'catkin_make.log')
    cmd = [
        'catkin_make',
        '-C',
        WS,
        '--source',
        os.path.join(WS, 'src'),
        '--build',
        os.path.join(tmp, 'build'),
        '-DCATKIN_DEVEL_PREFIX=' + os.path.join(tmp, 'devel'),
        '-DCMAKE_INSTALL_PREFIX=' + os.path.join(tmp, 'install'),
        '-DPYTHON_EXECUTABLE=' + os.path.join(VENV_BIN, 'python3'),
        '-DCATKIN_ENABLE_TESTING=OFF',
        '--only-pkg-with-deps',
        'hand_teleop_console',
        '-j2',
        'install',
    ]
    with open(log, 'w') as out:
        rc = subprocess.call(cmd, cwd=tmp, env=clean_env(tmp), stdout=out, stderr=subprocess.STDOUT, timeout=300)
    assert rc == 0, 'catkin_make install failed (%s):\n%s' % (log, tail(log))
    return tmp, os.path.join(tmp, 'install')


def in_install(install_dir, home, command):
    """argv running `command` (a shell string) with only the install space sourced."""
    return ['bash', '-c', 'source %s/setup.bash && %s' % (install_dir, command)], clean_env(home)


def test_files_installed(install):
    tmp, prefix = install
    node = os.path.join(prefix, 'lib', 'hand_teleop_console', 'console_node.py')
    assert os.path.isfile(node) and os.access(node, os.X_OK), node
    share = os.path.join(prefix, 'share', 'hand_teleop_console')
    for rel in ('launch/console.launch', 'config/console.yaml', 'web/index.html', 'package.xml'):
        assert os.path.isfile(os.path.join(share, rel)), rel
    web = sorted(os.path.relpath(p, os.path.join(PKG, 'web')) for p in glob.glob(os.path.join(PKG, 'web', '*')))
    installed = sorted(os.listdir(os.path.join(share, 'web')))
    assert installed == web
    missing = [v for v in VENDOR_FILES.values() if not os.path.isfile(os.path.join(share, 'node_modules', v))]
    assert not missing, 'npm files the console serves, not installed (CMakeLists.txt install rules): %s' % missing
    argv, env = in_install(
        prefix,
        tmp,
        'rospack find hand_teleop_console && python3 -c '
        '"import hand_teleop_console, hand_teleop_common; '
        'print(hand_teleop_console.__file__); print(hand_teleop_common.__file__)"',
    )
    out = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.split()
    assert lines[0] == share
    assert all(p.startswith(prefix + os.sep) for p in lines[1:]), lines


@pytest.fixture(scope='module')
def console(install):
    """Base URL of the console running from the install space (its roslaunch master included)."""
    tmp, prefix = install
    port = free_port()
    log_path = os.path.join(tmp, 'roslaunch.log')
    argv, env = in_install(prefix, tmp, 'exec roslaunch -p %d hand_teleop_console console.launch port:=0' % port)
    env['ROS_MASTER_URI'] = 'http://127.0.0.1:%d' % port
    env['PYTHONUNBUFFERED'] = '1'  # the log is read while roslaunch runs
    log = open(log_path, 'w')
    proc = subprocess.Popen(argv, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        master = xmlrpc.client.ServerProxy(env['ROS_MASTER_URI'])
        deadline = time.monotonic() + 60.0
        http_port = None
        while http_port is None:
            assert proc.poll() is None, 'roslaunch exited (%s):\n%s' % (proc.returncode, tail(log_path))
            assert time.monotonic() < deadline, 'no ~actual_port within 60 s:\n%s' % tail(log_path)
            try:
                code, _msg, value = master.getParam('/test_install_space', '/hand_teleop_console/actual_port')
                if code == 1:
                    http_port = value
            except OSError:
                pass  # master not up yet
            time.sleep(0.3)
        yield 'http://127.0.0.1:%d' % http_port, log_path
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(20.0)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5.0)
        log.close()


def get(url):
    try:
        with urllib.request.urlopen(url, timeout=10) as r:
            return r.status, r.headers.get('Content-Type'), r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.headers.get('Content-Type'), e.read()


def test_console_serves_from_install_space(console, install):
    base, log_path = console
    share = os.path.join(install[1], 'share', 'hand_teleop_console')
    status, ctype, body = get(base + '/')
    assert (status, ctype) == (200, 'text/html; charset=utf-8')
    with open(os.path.join(PKG, 'web', 'index.html'), 'rb') as f:
        assert body == f.read()
    # Every module the page imports: its own (./x.js) and the import map's vendor URLs.
    page = body.decode()
    vendor_urls = sorted(set(u for u in re.findall(r'"(/vendor/[^"]+)"', page) if not u.endswith('/')))
    assert '/vendor/three/three.module.js' in vendor_urls and '/vendor/roslib/roslib.min.js' in vendor_urls
    for name in ('main.js', 'robot_view.js', 'gripper_joints.js'):
        status, ctype, body = get(base + '/' + name)
        assert (status, ctype) == (200, JS), name
        with open(os.path.join(PKG, 'web', name), 'rb') as f:
            assert body == f.read(), name
    for url in vendor_urls + ['/vendor/' + k for k in VENDOR_FILES]:
        status, ctype, body = get(base + url)
        assert (status, ctype) == (200, JS), url
        with open(os.path.join(share, 'node_modules', VENDOR_FILES[url[len('/vendor/') :]]), 'rb') as f:
            assert body == f.read(), url
    status, ctype, _body = get(base + '/console.css')
    assert (status, ctype) == (200, 'text/css; charset=utf-8')
    assert get(base + '/config.json')[:2] == (200, 'application/json')
    assert get(base + '/vendor/three/package.json')[0] == 404  # nothing else of node_modules
    log = tail(log_path, 200)
    assert 'npm files missing' not in log and 'no web/index.html' not in log, log
    assert re.search(r'process\[hand_teleop_console-\d+\]: started with pid', log), log
    assert 'operator console on http://127.0.0.1:%s/' % base.rsplit(':', 1)[1] in log, log
