cmake_minimum_required(VERSION 3.0.2)
project(hand_teleop_msgs)

find_package(catkin REQUIRED COMPONENTS geometry_msgs message_generation std_msgs)

add_message_files(
  FILES
  ArmStatus.msg
  EventCount.msg
  GestureStatus.msg
  GraspStatus.msg
  Hand_Orion.msg
  Human_Orion.msg
  SModel_robot_input.msg
  SModel_robot_output.msg
  TeleopStatus.msg
)

generate_messages(DEPENDENCIES geometry_msgs std_msgs)

catkin_package(CATKIN_DEPENDS geometry_msgs message_runtime std_msgs)
