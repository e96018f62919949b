"""Session replay for the operator console (ROS adapter): plays a hand-session bag into the live
system with play / pause / seek / rate / stop (the timeline, the command parser and the state are in
hand_teleop_sessions.session_replay).

Bags are the *.bag files of ~session_dirs, named by file name; nothing else can be loaded. A bag
goes through the same gate as play_session.py (session_bag.check_playable: the md5 sums of
/leap_motion_input and /system_mode must match the installed definitions; a refused bag names
the topic in state.error). The session topics are published as recorded, header stamps untouched
(what `rosbag play` behind play_session.py does).

Sub: /teleop/replay/command (std_msgs/String JSON): {"op":"load","bag":name} | {"op":"play"} |
     {"op":"pause"} | {"op":"seek","t":s from the bag start} | {"op":"rate","rate":0.1..4} |
     {"op":"stop"} (stop: playback ends and the position returns to 0; the bag stays loaded).
     Any command may carry "id" (an integer or a string of up to 64 characters).
Pub: /leap_motion_input (hand_teleop_msgs/Human_Orion), /system_mode (std_msgs/String) while
     playing; /teleop/replay/state (std_msgs/String JSON {"bags", "bag", "duration", "position",
     "playing", "rate", "error", "last_id"}) at ~state_rate and at once after each command;
     last_id is the id of the last command handled (refused ones too), so a client can tell
     which state answers its command.
"""

import json
import os
import queue
import time

import rospkg
import rospy
from std_msgs.msg import String

from hand_teleop_common import node_runner
from hand_teleop_common.ros_params import load_private_params
from hand_teleop_msgs.msg import Human_Orion
from hand_teleop_sessions import session_bag
from hand_teleop_sessions.session_replay import (
    ReplayTimeline,
    apply_command,
    command_id,
    list_bags,
    param_specs,
    parse_command,
    replay_state,
)

CLASSES = {session_bag.LEAP_TOPIC: Human_Orion, session_bag.MODE_TOPIC: String}


class SessionReplayNode:
    def __init__(self):
        self.ns = load_private_params(param_specs())
        pkg = rospkg.RosPack().get_path('hand_teleop_sessions')
        self.dirs = [d if os.path.isabs(d) else os.path.join(pkg, d) for d in self.ns.session_dirs]
        self.commands = queue.Queue(maxsize=100)
        self.timeline = None
        self.bag = None
        self._last_pub = None  # monotonic s of the last message published (from any bag)
        self.rate = self.ns.rate
        self.error = None
        self.last_id = None  # "id" of the last command handled (echoed in the state)
        self.pubs = {
            session_bag.LEAP_TOPIC: rospy.Publisher(
                session_bag.LEAP_TOPIC, Human_Orion, queue_size=100, tcp_nodelay=True
            ),
            session_bag.MODE_TOPIC: rospy.Publisher(session_bag.MODE_TOPIC, String, queue_size=10),
        }
        self.state_pub = rospy.Publisher('/teleop/replay/state', String, queue_size=5)
        rospy.Subscriber('/teleop/replay/command', String, self._on_command, queue_size=20)
        rospy.loginfo('session_replay_node: bags from %s: %s', self.dirs, sorted(list_bags(self.dirs)))

    def _on_command(self, msg):
        try:
            self.commands.put_nowait(msg.data)
        except queue.Full:
            rospy.logwarn_throttle(1.0, 'session_replay_node: command queue full, command dropped')

    # -- commands ---------------------------------------------------------------------------------
    def _load(self, name):
        bags = list_bags(self.dirs)
        if name not in bags:
            raise ValueError(f'no bag {name!r} in the session folders (state.bags lists them)')
        path = bags[name]
        if self.timeline is not None:
            self._last_pub = self.timeline.last_published
        self.timeline, self.bag = None, None
        try:
            session_bag.check_playable(path)
            raw = session_bag.read_raw(path, session_bag.playback_topics())
        except session_bag.SessionBagError as e:
            raise ValueError(f'refusing {name}: {e}') from None
        except Exception as e:  # unreadable / not a bag
            raise ValueError(f'cannot read {name}: {e}') from None
        t0 = raw[0][1] if raw else 0
        msgs = [((t - t0) * 1e-9, topic, CLASSES[topic]().deserialize(data)) for topic, t, _, data in raw]
        self.timeline = ReplayTimeline(
            msgs, session_bag.MODE_TOPIC, self.ns.seek_gap, self.rate, last_published=self._last_pub
        )
        self.bag = name
        rospy.loginfo('session_replay_node: loaded %s (%d messages, %.1f s)', name, len(msgs), self.timeline.duration)

    def _handle(self, text, now):
        cmd = parse_command(text)
        if cmd['op'] == 'load':
            self._load(cmd['bag'])
        else:
            self.rate = apply_command(self.timeline, cmd, self.rate, now)

    # -- loop -------------------------------------------------------------------------------------
    def _state(self, now):
        return replay_state(list_bags(self.dirs), self.bag, self.timeline, now, self.rate, self.error, self.last_id)

    def _publish_due(self, now):
        if self.timeline is not None:
            for _t, topic, msg in self.timeline.due(now):
                self.pubs[topic].publish(msg)

    def spin(self, stop):
        period = 1.0 / self.ns.state_rate
        next_state = time.monotonic()
        while node_runner.running(stop):
            now = time.monotonic()
            wake = next_state
            if self.timeline is not None:
                nd = self.timeline.next_due(now)
                if nd is not None:
                    wake = min(wake, nd)
            try:
                text = self.commands.get(timeout=max(0.0, min(wake - now, 0.1)))
            except queue.Empty:
                text = None
            now = time.monotonic()
            # What was due before the command goes out first: after a late wake-up (a loaded
            # machine) a pause or seek must not leave frames of before it unpublished.
            self._publish_due(now)
            if text is not None:
                self.last_id = command_id(text)
                try:
                    self._handle(text, now)
                    self.error = None
                except ValueError as e:  # bad command: reported, nothing played
                    self.error = str(e)
                    rospy.logwarn('session_replay_node: %s', e)
                except Exception as e:
                    self.error = 'internal error: %r' % (e,)
                    rospy.logerr('session_replay_node: %s', self.error)
                next_state = now
                self._publish_due(now)
            if now >= next_state:
                next_state = now + period
                self.state_pub.publish(String(data=json.dumps(self._state(now))))


def main():
    stop = node_runner.init_node('session_replay_node')
    try:
        SessionReplayNode().spin(stop)
    finally:
        node_runner.shutdown()
