"""Reassembly of incoming `fragment` ops into whole messages, per client (no ROS import).

Bounded: at most `max_pending` messages in reassembly and `max_bytes` characters in total; lists
untouched for `timeout` seconds are dropped. A fragment that does not fit raises ProtocolError.
"""

from hand_teleop_bridge.errors import ProtocolError


class FragmentAssembler:
    def __init__(self, timeout=600.0, max_bytes=16 * 1024 * 1024, max_pending=64):
        self.timeout = float(timeout)
        self.max_bytes = int(max_bytes)
        self.max_pending = int(max_pending)
        self._lists = {}  # id -> [total, {num: data}, last_touch, nbytes]
        self._bytes = 0

    @property
    def pending(self):
        return len(self._lists)

    def _expire(self, now):
        for key in [k for k, v in self._lists.items() if now - v[2] > self.timeout]:
            self._bytes -= self._lists.pop(key)[3]

    def add(self, frag, now):
        """Store one fragment op (a dict). Returns the joined text when complete, else None."""
        self._expire(now)
        fid = frag.get('id')
        for field in ('id', 'data', 'num', 'total'):
            if field not in frag:
                raise ProtocolError(f'invalid fragment: expected a {field} field but none was found', fid)
        data, num, total = frag['data'], frag['num'], frag['total']
        if not isinstance(fid, (str, int)) or isinstance(fid, bool):
            raise ProtocolError('invalid fragment: id must be a string or an integer', None)
        if not isinstance(data, str):
            raise ProtocolError('invalid fragment: data must be a string', fid)
        if isinstance(num, bool) or isinstance(total, bool) or not isinstance(num, int) or not isinstance(total, int):
            raise ProtocolError('invalid fragment: num and total must be integers', fid)
        if total < 1 or not 0 <= num < total:
            raise ProtocolError(f'invalid fragment: need 0 <= num < total, got num={num} total={total}', fid)
        entry = self._lists.get(fid)
        if entry is None:
            if len(self._lists) >= self.max_pending:
                raise ProtocolError(f'too many messages in reassembly (max {self.max_pending})', fid)
            entry = self._lists[fid] = [total, {}, now, 0]
        elif entry[0] != total:
            self._bytes -= self._lists.pop(fid)[3]
            raise ProtocolError(f'fragment total changed from {entry[0]} to {total}; message dropped', fid)
        if self._bytes + len(data) > self.max_bytes:
            self._bytes -= self._lists.pop(fid)[3]
            raise ProtocolError(f'fragmented message exceeds {self.max_bytes} characters; dropped', fid)
        old = entry[1].get(num)
        if old is not None:
            entry[3] -= len(old)
            self._bytes -= len(old)
        entry[1][num] = data
        entry[2] = now
        entry[3] += len(data)
        self._bytes += len(data)
        if len(entry[1]) < total:
            return None
        del self._lists[fid]
        self._bytes -= entry[3]
        return ''.join(entry[1][i] for i in range(total))
