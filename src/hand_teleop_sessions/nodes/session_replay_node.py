#!/usr/bin/env python3
"""Session replay node for the console: plays a session bag with play / pause / seek / rate / stop.
See hand_teleop_sessions.replay_node."""

from hand_teleop_sessions.replay_node import main

if __name__ == '__main__':
    main()
