# Parameters every system test sets on top of the shipped node configs (loaded at the root
# namespace after the bringup, so each key overrides the node's own YAML value).
# Test-only ports, so a simulator that a developer left running on the default UR ports
# (30001-30003) does not answer the drivers under test.
ur5_sim:
  primary_port: 31001     # UR primary interface port of the simulator under test
  secondary_port: 31002   # UR secondary interface port
  realtime_port: 31003    # UR realtime interface port (125 Hz state, URScript in)
  truth_rate: 125.0       # Hz, /sim ground truth: one sample per 8 ms so stop times resolve to 8 ms
  max_lag: 0.01           # s (shipped 0.05): these VMs freeze both CPUs for 10-140 ms every 1-2 s;
                          #    catching up 50 ms of physics in one burst lets speedj's 20 ms t run
                          #    out inside the burst (no command can arrive), so the arm brakes and
                          #    re-accelerates: a stutter the real cell never sees. With 10 ms the
                          #    frozen time is dropped and the cell pauses with the rest of the VM.
ur_driver:
  primary_port: 31001     # must match ur5_sim/primary_port
  realtime_port: 31003    # must match ur5_sim/realtime_port
