# What every system test sets on top of the shipped configuration (loaded at the root namespace
# after the bringup). Only test-only ports and the ground-truth recording rate: no safety or timing
# value of the system under test (src/hand_teleop_system_tests/unit/test_system_test_overrides.py keeps it so).
# Test-only ports, so a simulator that a developer left running on the default UR ports
# (30001-30003) does not answer the drivers under test.
ur5_sim:
  primary_port: 31001     # UR primary interface port of the simulator under test
  secondary_port: 31002   # UR secondary interface port
  realtime_port: 31003    # UR realtime interface port (125 Hz state, URScript in)
  truth_rate: 125.0       # Hz, /sim ground truth (the tests' instrument, which a real cell does not have;
                          #    no node under test reads it): one sample per 8 ms so stop times resolve to 8 ms
ur_driver:
  primary_port: 31001     # must match ur5_sim/primary_port
  realtime_port: 31003    # must match ur5_sim/realtime_port
