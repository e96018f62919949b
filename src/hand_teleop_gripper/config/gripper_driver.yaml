# gripper_driver (nodes/gripper_driver_node.py) parameters, loaded into the node's private namespace.
gripper_ip: 127.0.0.1        # Robotiq 3F or ur5_sim host (units ship as 192.168.1.11)
gripper_port: 502            # Modbus TCP port
unit_id: 2                   # Modbus unit id (RQman14 §4.8.1: 0x0002; the real gripper does not filter on it)
status_rate: 50.0            # Hz, FC04 status read + /SModelRobotInput publish rate (register interface: 100 Hz)
min_command_interval: 0.01   # s, minimum time between two FC16 command writes (gripper updates registers every 10 ms)
timeout: 0.1                 # s, reply timeout of one Modbus request
connect_timeout: 1.0         # s, TCP connect timeout
reconnect_min: 0.1           # s, first reconnect delay (doubles each failure)
reconnect_max: 2.0           # s, longest reconnect delay
