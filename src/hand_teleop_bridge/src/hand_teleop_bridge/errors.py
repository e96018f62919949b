"""Exceptions of the bridge's protocol layer (no ROS import).

A `ProtocolError` is what a client did wrong; the session turns it into a `status` message with
level "error", the request's `id` and the text, and carries on with the next frame.
"""


class ProtocolError(Exception):
    """A client request that is malformed, not allowed or cannot be carried out."""

    def __init__(self, text, req_id=None, level='error'):
        super().__init__(text)
        self.text = text
        self.req_id = req_id
        self.level = level


class ConversionError(ProtocolError):
    """A JSON value that does not fit the ROS message field it is meant for."""


class BackendError(ProtocolError):
    """The ROS side refused (type conflict, service missing, ...)."""
