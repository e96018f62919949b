# Stop-timing parameters of the stale-input and kill -9 system tests (issue 6 item 5 c, d),
# loaded after config/system_test.yaml. Why each value (stop bound in brackets):
publishing_regulator:
  stale_timeout: 0.02      # s, 2.5 periods of the 125 Hz control tick: a dead control node is
                           #    noticed 20 ms after its last command [kill control node: 50 ms]
  stop_acceleration: 40.0  # rad/s^2, speedj a of the zero command: 0.5 rad/s stops in 12.5 ms
                           #    (URCL's speedj maximum; the UR5 brakes harder in a protective stop)
ur_driver:
  speedj_time: 0.02        # s, speedj t: with no newer command the controller ends the program
                           #    20 ms after the last one [kill UR driver: 50 ms]
  command_timeout: 0.02    # s, a /joint_speed older than this is not repeated and stopj is sent
                           #    [kill regulator: 50 ms]
  stop_acceleration: 40.0  # rad/s^2, stopj a used then
# When the UR driver dies, the controller brakes with the `a` of the last speedj once its t has run
# out: ~t + v/a. With the shipped speedj_acceleration (3 rad/s^2 = a_max) that is 80 ms from
# 0.16 rad/s, so the kill tests raise it to 15 rad/s^2 (UR5 controller-side accelerations ~30 rad/s^2
# trip safety stops). The commanded speed profile stays limited to a_max; the arm itself may then
# accelerate at up to speedj_acceleration, which the limits invariant takes as the physical bound.
reaching_node:
  hand_timeout: 0.03       # s, 3 Leap frames (~110 Hz): a stopped session is noticed after 30 ms
                           #    [stale input: 100 ms]
  speedj_acceleration: 15.0  # rad/s^2 [kill UR driver: 50 ms; 10 gave 41-53 ms]
manipulating_node:
  hand_timeout: 0.03       # s, as reaching_node
  speedj_acceleration: 15.0  # rad/s^2, as reaching_node
