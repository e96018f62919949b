#!/usr/bin/env python3
"""Operator console node: serves the browser console (web/ + the npm vendor files + /config.json)
over HTTP on ~address:~port. The page itself talks to ROS only through the rosbridge endpoint
(~bridge_url); this node neither publishes nor subscribes anything.

Parameters: config/console.yaml (hand_teleop_console.console_params). Writes the bound port to
~actual_port (useful with ~port 0).
"""

import os
import sys

import rospy

from hand_teleop_common import node_runner
from hand_teleop_common.ros_params import load_private_params
from hand_teleop_console import console_params
from hand_teleop_console.http_server import ConsoleServer, missing_vendor_files

# nodes/ in the source package, <prefix>/lib/hand_teleop_console when installed.
NODE_DIR = os.path.dirname(os.path.realpath(__file__))


def _log(level, text):
    {'debug': rospy.logdebug, 'info': rospy.loginfo, 'warn': rospy.logwarn}.get(level, rospy.logerr)(text)


def package_dir(node_dir=NODE_DIR):
    """Directory holding web/ and node_modules/: the package source dir (nodes/ is beside them; the
    devel-space relay runs the source file), or when installed (the node in
    <prefix>/lib/hand_teleop_console/) <prefix>/share/hand_teleop_console."""
    source = os.path.dirname(node_dir)
    if os.path.isdir(os.path.join(source, 'web')):
        return source
    prefix = os.path.dirname(os.path.dirname(node_dir))
    return os.path.join(prefix, 'share', 'hand_teleop_console')


def main():
    rospy.init_node('hand_teleop_console')
    if rospy.has_param('~actual_port'):  # left by a previous run; not a setting
        rospy.delete_param('~actual_port')
    p = load_private_params(console_params.SPECS)
    pkg = package_dir()
    web = os.path.join(pkg, 'web')
    if not os.path.isfile(os.path.join(web, 'index.html')):
        rospy.logfatal(
            '%s: no web/index.html under %s (package not built or installed completely)', rospy.get_name(), pkg
        )
        sys.exit(1)
    node_modules = os.path.join(pkg, 'node_modules')
    missing = missing_vendor_files(node_modules)
    if missing:
        rospy.logerr(
            '%s: npm files missing under %s (run `npm ci` there or scripts/bootstrap.sh): %s; the page will not work',
            rospy.get_name(),
            node_modules,
            ', '.join(missing),
        )
    server = ConsoleServer(web, node_modules, console_params.page_config(p), address=p.address, port=p.port, log=_log)
    port = node_runner.listen_with_retry(server.start, p.address, p.port, p.retry_startup_delay)
    if port is None:
        return
    rospy.set_param('~actual_port', port)
    rospy.on_shutdown(server.stop)
    host = '127.0.0.1' if p.address in ('0.0.0.0', '') else p.address
    rospy.loginfo('operator console on http://%s:%d/ (bridge %s)', host, port, p.bridge_url)
    rospy.spin()


if __name__ == '__main__':
    main()
