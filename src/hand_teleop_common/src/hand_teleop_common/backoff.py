"""Exponential reconnect back-off shared by the driver clients (UR, Robotiq) and anything else that
reconnects."""


class Backoff:
    """Exponential reconnect delay: first, first*2, ... capped at `maximum`; reset() on success."""

    def __init__(self, first=0.1, maximum=2.0):
        if not 0 < first <= maximum:
            raise ValueError('back-off needs 0 < first <= maximum, got %r, %r' % (first, maximum))
        self.first, self.maximum = first, maximum
        self._next = first

    def next(self):
        d = self._next
        self._next = min(self._next * 2.0, self.maximum)
        return d

    def reset(self):
        self._next = self.first
