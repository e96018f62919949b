# reaching_node parameters over config/arm.yaml (private namespace, both loaded by launch/control.launch).
# Reaching control (Algorithm 1): tool0 position follows the palm while the fist is closed.
# Validated at start: a bad or unknown key makes the node refuse to start, naming the key.
c1: 0.9   # [unitless] grab strength that engages the clutch (Algorithm 1 c1)
c1_release: 0.85   # [unitless] grab strength below which the clutch releases (hysteresis)
