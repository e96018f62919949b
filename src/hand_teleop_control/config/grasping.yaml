# grasping_node parameters (private namespace, loaded by launch/control.launch).
# Grasping control (Algorithm 3): grab strength/speed -> Robotiq 3F registers.
# Validated at start: a bad or unknown key makes the node refuse to start, naming the key.
# Frames: base_link = UR5 REP-103 base (x forward, y left, z up); Unity = Human_Orion input frame.
hand: left   # [unitless] which Human_Orion hand drives the gripper
c2: 0.1   # [unitless] grab strength below which the gripper opens (Algorithm 3 c2)
position_max: 255   # [register] rPRx at a full fist (255 = fully closed)
speed_floor: 40   # [register] rSPx at zero grab speed (so the gripper always moves)
speed_full: 2.0   # [1/s] grab speed (grab strength per second) giving rSPx = 255
force: 100   # [register] rFRx, 0 (~15 N) .. 255 (~60 N)
gripper_mode: 0   # [unitless] rMOD: 0 basic, 1 pinch, 2 wide, 3 scissor
min_frame_interval: 0.004   # [s] lower bound of the interval used for the grab speed
max_frame_interval: 0.1   # [s] a longer gap gives grab speed 0
hand_timeout: 0.5   # [s] console open/close are refused while a present hand drives the gripper (manipulating mode, frames newer than this)
command_speed: 128   # [register] rSPx of the console open/close commands
