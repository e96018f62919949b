"""One ROS message on its way to the clients, encoded lazily and at most once per encoding."""

import io

from hand_teleop_bridge import msg_convert, wire


class OutgoingMessage:
    """Shared by every client subscribed to the topic; caches the JSON text and the raw dict."""

    __slots__ = ('msg', 'receipt_time', '_json', '_raw', '_serialized')

    def __init__(self, msg, receipt_time=None):
        self.msg = msg
        self.receipt_time = receipt_time  # (secs, nsecs) ROS time of receipt, for cbor-raw
        self._json = {}
        self._raw = None
        self._serialized = None

    def json(self, nonfinite=wire.NONFINITE_NULL):
        """The msg as compact ASCII JSON; raises wire.NonFiniteInMessage in drop mode."""
        text = self._json.get(nonfinite)
        if text is None:
            text = self._json[nonfinite] = wire.dumps_json(msg_convert.to_dict(self.msg), nonfinite)
        return text

    def raw_dict(self):
        """The msg as a dict with uint8[] as bytes (CBOR / BSON)."""
        if self._raw is None:
            self._raw = msg_convert.to_dict(self.msg, binary='raw')
        return self._raw

    def serialized(self):
        """ROS 1 wire bytes of the msg (cbor-raw)."""
        if self._serialized is None:
            buf = io.BytesIO()
            self.msg.serialize(buf)
            self._serialized = buf.getvalue()
        return self._serialized
