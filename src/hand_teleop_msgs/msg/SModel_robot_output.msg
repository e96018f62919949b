# Robotiq 3-finger gripper command registers (robotiq_s_model_control/SModel_robot_output,
# md5 31ba91390a569c669af204c3d006a806). All values are raw register bytes.
uint8 rACT   # 1 = activate, 0 = reset
uint8 rMOD   # grasp mode: 0 basic, 1 pinch, 2 wide, 3 scissor
uint8 rGTO   # 1 = go to requested position
uint8 rATR   # 1 = automatic release
uint8 rGLV   # glove mode
uint8 rICF   # 1 = individual control of fingers A, B, C
uint8 rICS   # 1 = individual control of scissor
uint8 rPRA   # finger A (or all) position request, 0 open .. 255 closed
uint8 rSPA   # finger A speed, 0 (22 mm/s) .. 255 (110 mm/s)
uint8 rFRA   # finger A force, 0 (15 N) .. 255 (60 N)
uint8 rPRB
uint8 rSPB
uint8 rFRB
uint8 rPRC
uint8 rSPC
uint8 rFRC
uint8 rPRS   # scissor position request
uint8 rSPS
uint8 rFRS
