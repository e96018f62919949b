# publishing_regulator parameters (loaded into the node's private namespace).
period: 0.008            # s, repeat period when no new /joint_speed_temp arrives (UR needs 125 Hz)
stale_timeout: 0.1       # s, once the newest input is this old, zero velocities are published instead
stop_acceleration: 10.0  # rad/s^2, acceleration sent with the zero-velocity command (speedj a)
sched_fifo_priority: 0   # 0 = normal scheduling; 1..99 = SCHED_FIFO priority of the timing thread
overrun_report_period: 10.0  # s, interval of the missed-deadline summary in the log
