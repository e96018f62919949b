"""Per-node hand input pipeline (no ROS import): Human_Orion message -> validated MappedHand in
base_link (hand_mapping) -> One-Euro filtered position and rotation (filters), on a strictly
increasing filter clock built from the header stamps (or arrival times)."""

from hand_teleop_control.filters import OneEuroPosition, OneEuroRotation
from hand_teleop_control.hand_mapping import InvalidHand, MappedHand, from_msg, hand_of, map_hand


class HandPipeline:
    """Human_Orion -> MappedHand (validated, base_link, filtered). Returns (hand or None, reason)."""

    def __init__(self, side, mapping, pos_filter_params, rot_filter_params):
        self.side = side
        self.mapping = mapping
        self.fp = OneEuroPosition(pos_filter_params)
        self.fr = OneEuroRotation(rot_filter_params)
        self._last = None  # (stamp, arrival) of the previous valid frame
        self._tf = 0.0

    def restart_filters(self):
        """Forget the filters' state: the next frame passes through unfiltered. Called while the
        clutch is open, so re-engaging anchors on the palm itself and not on a filter estimate
        that still lags the open-hand motion (that lag would then be delivered as arm motion)."""
        self.fp.reset()
        self.fr.reset()

    def _clock(self, stamp, arrival):
        """Strictly increasing filter time: advances by the header-stamp step when the stamps look
        sane (Unity's stamps are not ROS time, only their differences are used), else by the
        arrival step (rosbridge may deliver frames in bursts, so stamps are preferred)."""
        if self._last is None:
            self._tf = arrival
        else:
            ls, la = self._last
            ds = stamp - ls
            self._tf += ds if (stamp > 0.0 and ls > 0.0 and 0.0 < ds <= 0.5) else max(arrival - la, 1e-4)
        self._last = (stamp, arrival)
        return self._tf

    def __call__(self, human_msg, t):
        try:
            sample = from_msg(hand_of(human_msg, self.side), self.side, stamp=human_msg.header.stamp.to_sec())
            hand = map_hand(sample, self.mapping)
        except (InvalidHand, ValueError, TypeError, AttributeError) as e:
            self.restart_filters()
            self._last = None
            return None, str(e) or type(e).__name__
        ts = self._clock(hand.stamp, t)
        pos = self.fp(hand.position, ts)
        R = self.fr(hand.rotation, ts)
        H = R.copy()
        if self.side == 'right':
            H[:, 2] = -H[:, 2]
        return MappedHand(hand.side, pos, H, R, hand.grab_strength, hand.pinch_strength, hand.stamp), ''


def feed_frame(pipeline: HandPipeline, ctrl, human_msg, arrival):
    """One Human_Orion into an arm controller (control_laws.ArmController) as the arm nodes feed it:
    through the pipeline into ctrl.hand_frame; while the controller's clutch is open the filters
    restart (see restart_filters). Shared by arm_node and the session verification (closed_loop)."""
    hand, reason = pipeline(human_msg, arrival)
    ctrl.hand_frame(hand, arrival, reason)
    if not ctrl.engaged:
        pipeline.restart_filters()
