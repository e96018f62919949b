# Robotiq 3-finger gripper status registers (robotiq_s_model_control/SModel_robot_input,
# md5 4d0701156e580a420c48833f57bc83f3). All values are raw register fields.
uint8 gACT   # activation echo
uint8 gMOD   # mode echo
uint8 gGTO   # 1 = go-to
uint8 gIMC   # 0 reset/auto-release, 1 activation in progress, 2 mode change, 3 done
uint8 gSTA   # 0 moving, 1 one/two fingers stopped, 2 all stopped early, 3 all at request
uint8 gDTA   # finger A: 0 moving, 1 contact opening, 2 contact closing, 3 at request
uint8 gDTB
uint8 gDTC
uint8 gDTS   # scissor
uint8 gFLT   # fault code
uint8 gPRA   # echo of requested position A
uint8 gPOA   # actual position A, 0 open .. 255 closed
uint8 gCUA   # motor current A (uncalibrated count)
uint8 gPRB
uint8 gPOB
uint8 gCUB
uint8 gPRC
uint8 gPOC
uint8 gCUC
uint8 gPRS
uint8 gPOS
uint8 gCUS
