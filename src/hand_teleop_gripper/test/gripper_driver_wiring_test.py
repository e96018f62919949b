#!/usr/bin/env python3
"""rostest: gripper_driver_node against a fake Modbus TCP gripper run in this test. Checks: no
write before the first command (an activated gripper is not reset at start), status decoding and
rate, exact FC16 registers for a command, exception replies publish no status, reconnect
re-writes the last command."""

import socket
import threading
import time
import unittest

import rospy
import rostest

from hand_teleop_gripper import modbus_tcp as mb
from hand_teleop_gripper import robotiq_registers as rq
from hand_teleop_msgs.msg import SModel_robot_input, SModel_robot_output

PORT = 25502


class FakeGripper:
    def __init__(self):
        self.sock = socket.socket()
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind(('127.0.0.1', PORT))
        self.sock.listen(2)
        self.sock.settimeout(0.1)
        self.lock = threading.Lock()
        self.log = []  # (monotonic, function, registers or None)
        self.status = rq.status_to_registers(
            {'gACT': 1, 'gIMC': 3, 'gGTO': 1, 'gSTA': 3, 'gPOA': 7, 'gPOB': 6, 'gPOC': 6, 'gPOS': 137}
        )
        self.fail_reads = threading.Event()
        self.kick = threading.Event()
        self.connections = 0
        threading.Thread(target=self.run, daemon=True).start()

    def run(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                continue
            self.connections += 1
            self.kick.clear()
            self.serve(conn)

    def serve(self, conn):
        conn.settimeout(0.05)
        buf = b''
        try:
            while not self.kick.is_set():
                try:
                    data = conn.recv(4096)
                except socket.timeout:
                    continue
                if not data:
                    break
                buf += data
                while True:
                    frame, buf = mb.parse_frame(buf)
                    if frame is None:
                        break
                    self.answer(conn, frame)
        except OSError:
            pass
        conn.close()

    def answer(self, conn, f):
        now = time.monotonic()
        if f.function == mb.FC_READ_INPUT_REGISTERS:
            with self.lock:
                self.log.append((now, 4, None))
            if self.fail_reads.is_set():
                conn.sendall(mb.build_exception_response(f.transaction_id, f.unit_id, 4, mb.SERVER_DEVICE_FAILURE))
                return
            addr, count = mb.parse_read_input_registers_request(f.pdu)
            conn.sendall(mb.build_read_input_registers_response(f.transaction_id, f.unit_id, self.status[:count]))
        elif f.function == mb.FC_WRITE_MULTIPLE_REGISTERS:
            addr, regs = mb.parse_write_multiple_registers_request(f.pdu)
            with self.lock:
                self.log.append((now, 16, regs))
            conn.sendall(mb.build_write_multiple_registers_response(f.transaction_id, f.unit_id, addr, len(regs)))
        else:
            conn.sendall(mb.build_exception_response(f.transaction_id, f.unit_id, f.function, mb.ILLEGAL_FUNCTION))

    def since(self, t0, fc=None):
        with self.lock:
            return [e for e in self.log if e[0] >= t0 and (fc is None or e[1] == fc)]


class GripperDriverWiring(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.t_start = time.monotonic()
        cls.grip = FakeGripper()

    def setUp(self):
        self.status = []
        self.lock = threading.Lock()
        self.sub = rospy.Subscriber('/SModelRobotInput', SModel_robot_input, self.on_status)
        self.pub = rospy.Publisher('/SModelRobotOutput', SModel_robot_output, queue_size=10)
        end = time.monotonic() + 15.0
        while (self.pub.get_num_connections() == 0 or not self.status) and time.monotonic() < end:
            time.sleep(0.05)
        self.assertTrue(self.status, 'no /SModelRobotInput from the driver')

    def on_status(self, msg):
        with self.lock:
            self.status.append((time.monotonic(), msg))

    def status_since(self, t0):
        with self.lock:
            return [m for t, m in self.status if t >= t0]

    def wait_writes(self, t0, timeout=2.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            w = self.grip.since(t0, 16)
            if w:
                return w
            time.sleep(0.005)
        return []

    def test_1_no_write_at_start_and_status(self):
        time.sleep(1.0)
        self.assertEqual(self.grip.since(self.t_start, 16), [], 'driver wrote before any command')
        t0 = time.monotonic()
        time.sleep(1.0)
        msgs = self.status_since(t0)
        self.assertGreater(len(msgs), 25, 'status rate far below 50 Hz: %d in 1 s' % len(msgs))
        m = msgs[-1]
        self.assertEqual((m.gACT, m.gIMC, m.gGTO, m.gSTA, m.gPOA, m.gPOB, m.gPOS), (1, 3, 1, 3, 7, 6, 137))

    def test_2_command_registers(self):
        t0 = time.monotonic()
        self.pub.publish(SModel_robot_output(rACT=1, rGTO=1, rPRA=255, rSPA=255, rFRA=255))
        w = self.wait_writes(t0)
        self.assertTrue(w, 'command never written')
        self.assertEqual(w[0][2], [0x0900, 0x00FF, 0xFFFF, 0, 0, 0, 0, 0])
        self.assertLess(w[0][0] - t0, 0.1)

    def test_3_exception_reply_publishes_nothing(self):
        self.grip.fail_reads.set()
        time.sleep(0.1)
        t0 = time.monotonic()
        time.sleep(0.3)
        self.grip.fail_reads.clear()
        self.assertEqual(self.status_since(t0), [])
        time.sleep(0.3)
        self.assertTrue(self.status_since(t0 + 0.35))

    def test_4_reconnect_rewrites_last_command(self):
        t0 = time.monotonic()
        self.pub.publish(SModel_robot_output(rACT=1, rGTO=1, rPRA=100, rSPA=50, rFRA=10))
        self.assertTrue(self.wait_writes(t0))
        n = self.grip.connections
        t1 = time.monotonic()
        self.grip.kick.set()
        end = time.monotonic() + 5.0
        while self.grip.connections == n and time.monotonic() < end:
            time.sleep(0.01)
        self.assertGreater(self.grip.connections, n, 'driver did not reconnect')
        w = self.wait_writes(t1, timeout=3.0)
        self.assertTrue(w, 'last command not re-written after reconnect')
        self.assertEqual(w[0][2], rq.command_to_registers({'rACT': 1, 'rGTO': 1, 'rPRA': 100, 'rSPA': 50, 'rFRA': 10}))


if __name__ == '__main__':
    rospy.init_node('gripper_driver_wiring_test')
    rostest.rosrun('hand_teleop_gripper', 'gripper_driver_wiring', GripperDriverWiring)
