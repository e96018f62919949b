"""Grasping policy of grasping_node (no ROS import): which hand frames and console commands become
3F gripper register commands (the paper's Algorithm 3 plus the console's gripper commands).

Hand frames: only in mode "manipulating/grasping" without the software stop, a present hand's
grab_strength gives the registers of GraspController; otherwise nothing is sent and the gripper
holds its last command (an object is never dropped by a tracking loss or a stop).

Console commands: "activate" (rACT=1, rGTO=1, keeping the last position request) and "reset"
(rACT=0) are always sent; "open" / "close" (rPRx = 0 / position_max at command_speed) only while
the hand does not drive the gripper, i.e. not (mode "manipulating/grasping", no software stop and a
present hand seen within hand_timeout); otherwise refused ("gripper_command_ignored"). Anything else
is refused as "gripper_command_unknown".

Times are seconds of one caller clock (monotonic in the node).
"""

from dataclasses import dataclass
from typing import Dict, Optional

from hand_teleop_common.vocabulary import MANIPULATING
from hand_teleop_control.control_laws import GraspController
from hand_teleop_gripper.robotiq_registers import COMMAND_FIELDS, fingers_together

GRIPPER_COMMANDS = ('activate', 'open', 'close', 'reset')
Registers = Dict[str, int]


@dataclass(frozen=True)
class CommandOutcome:
    """What became of one console gripper command."""

    command: str
    accepted: bool
    reason: str = ''  # '' when accepted, else 'unknown' or 'hand_driving'


class GraspPolicy:
    """Register commands from hand frames and console commands; counts its events in `events`."""

    def __init__(self, ctrl: GraspController, hand_timeout: float, command_speed: int):
        self.ctrl = ctrl
        self.hand_timeout = hand_timeout  # s
        self.command_speed = command_speed  # register counts
        self.events: Dict[str, int] = {}
        self.last_command: Optional[Registers] = None  # of the newest hand frame (None: it gave none)
        self.last_gripper_command: Optional[CommandOutcome] = None
        self._last_regs: Optional[Registers] = None  # last registers sent (activate keeps them)
        self._hand_seen = None  # (present, arrival) of the newest hand frame

    def count(self, ev: str) -> None:
        self.events[ev] = self.events.get(ev, 0) + 1

    def take_events(self) -> Dict[str, int]:
        """The events counted since the last call."""
        ev, self.events = self.events, {}
        return ev

    def hand_driving(self, mode: str, stopped: bool, now: float) -> bool:
        """True when the operator's hand drives the gripper (console open/close are refused then)."""
        if mode != MANIPULATING or stopped or self._hand_seen is None:
            return False
        present, t_arr = self._hand_seen
        return present and now - t_arr <= self.hand_timeout

    def _sent(self, regs: Registers) -> Registers:
        self._last_regs = dict(regs)
        return regs

    def on_hand(
        self, present: bool, grab_strength: float, stamp: float, t_arr: float, mode: str, stopped: bool
    ) -> Optional[Registers]:
        """One hand frame (stamp: its header time, <= 0 if unset; t_arr: its arrival). Returns the
        registers to send, or None (the gripper holds)."""
        regs = self._frame(bool(present), grab_strength, stamp, t_arr, mode, stopped)
        self.last_command = None if regs is None else {k: regs[k] for k in ('rPRA', 'rSPA', 'rFRA')}
        return regs

    def _frame(self, present, grab_strength, stamp, t_arr, mode, stopped):
        prev_seen, self._hand_seen = self._hand_seen, (present, t_arr)
        if prev_seen is not None and t_arr - prev_seen[1] > self.ctrl.cfg.max_frame_interval:
            # A gap in the stream (a replay seek may also move the stamps backwards, which the grab
            # speed estimate would take for reordered frames): start a new estimate.
            self.ctrl.reset()
        if mode != MANIPULATING or stopped:
            self.ctrl.reset()  # stopped: no command, the gripper holds where it is
            if stopped and mode == MANIPULATING:
                self.count('software_stop')
            return None
        if not present:
            self.ctrl.reset()
            self.count('hand_lost')
            return None
        regs = self.ctrl.registers(float(grab_strength), stamp if stamp > 0.0 else t_arr)
        if regs is None:
            self.count('invalid_hand')
            return None
        self.count('commands')
        return self._sent(regs)

    def on_command(self, cmd, mode: str, stopped: bool, now: float) -> Optional[Registers]:
        """One console gripper command. Returns the registers to send, or None when refused (see
        last_gripper_command for why)."""
        if cmd not in GRIPPER_COMMANDS:
            self.count('gripper_command_unknown')
            self.last_gripper_command = CommandOutcome(str(cmd)[:40], False, 'unknown')
            return None
        if cmd in ('open', 'close') and self.hand_driving(mode, stopped, now):
            self.count('gripper_command_ignored')
            self.last_gripper_command = CommandOutcome(cmd, False, 'hand_driving')
            return None
        regs = self._command_registers(cmd)
        self.ctrl.reset()  # the next hand frame starts a new grab-speed estimate
        self.count('gripper_command_' + cmd)
        self.last_gripper_command = CommandOutcome(cmd, True)
        return self._sent(regs)

    def _command_registers(self, cmd: str) -> Registers:
        c = self.ctrl.cfg
        spd = self.command_speed
        if cmd == 'reset':
            return {k: 0 for k in COMMAND_FIELDS}
        if cmd == 'activate':  # keeps the last command of an active gripper, else fingers open
            if self._last_regs and self._last_regs.get('rACT') == 1:
                return dict(self._last_regs, rACT=1, rGTO=1)
            return fingers_together(c.mode, 0, spd, c.force)
        return fingers_together(c.mode, 0 if cmd == 'open' else c.position_max, spd, c.force)


__all__ = ['GRIPPER_COMMANDS', 'CommandOutcome', 'GraspPolicy']
