# publishing_regulator parameters (loaded into the node's private namespace).
period: 0.008            # s, repeat period when no new /joint_speed_temp arrives (UR needs 125 Hz)
stale_timeout: 0.02      # s, once the newest input is this old, zero velocities are published instead:
                         #    2.5 periods of the arm nodes' 125 Hz commands, so a dead control node is
                         #    noticed 20 ms after its last command (stop bound 50 ms, docs/STOP_CHAIN.md)
stop_acceleration: 40.0  # rad/s^2, acceleration sent with the zero-velocity command (speedj a): controller-side
                         #    braking of an emergency stop, not a commanded ramp (URCL's speedj uses 40);
                         #    0.5 rad/s stops in 12.5 ms (stop bound 50 ms, docs/STOP_CHAIN.md)
sched_fifo_priority: 0   # 0 = normal scheduling; 1..99 = SCHED_FIFO priority of the timing thread
overrun_report_period: 10.0  # s, interval of the missed-deadline summary in the log
