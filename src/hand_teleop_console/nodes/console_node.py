#!/usr/bin/env python3
"""Operator console node: serves the browser console (web/ + the npm vendor files + /config.json)
over HTTP on ~address:~port. The page itself talks to ROS only through the rosbridge endpoint
(~bridge_url); this node neither publishes nor subscribes anything.

Parameters: config/console.yaml (hand_teleop_console.console_params). Writes the bound port to
~actual_port (useful with ~port 0).
"""
import os

import rospy

from hand_teleop_console import console_params
from hand_teleop_console.http_server import ConsoleServer, missing_vendor_files
from hand_teleop_control import node_runner
from hand_teleop_control.ros_params import load_private_params

PKG_DIR = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))


def _log(level, text):
    {'debug': rospy.logdebug, 'info': rospy.loginfo, 'warn': rospy.logwarn}.get(level, rospy.logerr)(text)


def _package_dir():
    """Directory holding web/ and node_modules/: the package source dir (nodes/ is beside them), or
    when installed (the node in <prefix>/lib/hand_teleop_console/) <prefix>/share/hand_teleop_console."""
    if os.path.isdir(os.path.join(PKG_DIR, 'web')):
        return PKG_DIR
    return os.path.join(os.path.dirname(os.path.dirname(PKG_DIR)), 'share', 'hand_teleop_console')


def main():
    rospy.init_node('hand_teleop_console')
    if rospy.has_param('~actual_port'):  # left by a previous run; not a setting
        rospy.delete_param('~actual_port')
    p = load_private_params(console_params.SPECS)
    pkg = _package_dir()
    node_modules = os.path.join(pkg, 'node_modules')
    missing = missing_vendor_files(node_modules)
    if missing:
        rospy.logerr('%s: npm files missing under %s (run `npm ci` there or scripts/bootstrap.sh): %s; '
                     'the page will not work', rospy.get_name(), node_modules, ', '.join(missing))
    server = ConsoleServer(os.path.join(pkg, 'web'), node_modules, console_params.page_config(p),
                           address=p.address, port=p.port, log=_log)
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
