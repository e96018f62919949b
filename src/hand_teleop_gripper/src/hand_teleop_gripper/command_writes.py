"""When gripper_driver_node writes which command (no ROS): a new command as soon as it arrives but
never sooner than min_command_interval after the previous write; after a connection error, not
before the next status tick; after a reconnect, the last written command again."""

from hand_teleop_gripper import robotiq_registers as rq


def command_from_msg(msg):
    """Command dict of an SModel_robot_output (or any object with its fields)."""
    return {name: int(getattr(msg, name)) for name in rq.COMMAND_FIELDS}


class CommandWrites:
    def __init__(self, min_interval, retry_delay):
        self.min_interval = min_interval  # s between two writes
        self.retry_delay = retry_delay  # s after a failed write (one status period)
        self.last_written = None  # command dict last written successfully
        self.last_write_time = -1e9
        self.blocked_until = 0.0
        self.resend = False  # the last written command must be written again
        self.connects_seen = 0

    def write_at(self):
        """Monotonic time from which the next write may go out."""
        return max(self.last_write_time + self.min_interval, self.blocked_until)

    def wait_time(self, now, next_read, pending):
        """Seconds to sleep before the next status read or write (0: act now); `pending`: a new
        command is waiting."""
        pending = pending or self.resend
        write_at = self.write_at()
        wake = min(next_read, max(now, write_at)) if pending else next_read
        if wake > now and not (pending and now >= write_at):
            return wake - now
        return 0.0

    def choose(self, cmd):
        """(command to write or None, {field: requested value} of the fields clamped). `cmd`: the
        newest command not yet written, or None."""
        if cmd is not None:
            clamped = rq.clamp_command(cmd)
            return clamped, {k: cmd[k] for k in cmd if cmd[k] != clamped[k]}
        return (self.last_written if self.resend else None), {}

    def written(self, cmd, now):
        self.resend = False
        self.last_written = cmd
        self.last_write_time = now

    def write_failed(self, now):
        """Connection error: retry on the next status tick."""
        self.blocked_until = now + self.retry_delay

    def connection_seen(self, connects):
        """After a successful status read with the client's connection count: 'connected' or
        'reconnected' when it changed (then the last command is written again), else None."""
        if connects == self.connects_seen:
            return None
        event = 'reconnected' if self.connects_seen else 'connected'
        self.connects_seen = connects
        self.resend = self.last_written is not None
        return event


__all__ = ['command_from_msg', 'CommandWrites']
