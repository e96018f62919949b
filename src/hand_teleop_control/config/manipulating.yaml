# manipulating_node parameters over config/arm.yaml (private namespace, both loaded by launch/control.launch).
# Manipulating control (Algorithm 2): tool0 position and orientation follow the hand.
# Validated at start: a bad or unknown key makes the node refuse to start, naming the key.
max_hand_rotation_step: 0.6   # [rad] larger hand rotation between two frames = tracking glitch, ignored (re-anchor)
