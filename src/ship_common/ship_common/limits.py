"""
Physical limits every package agrees on (pure: no rclpy).

One home for the numbers that the plant, the autopilot and the analysis must share, so that a
limit is never spelled twice (and two saturation thresholds can not drift apart).
"""

import math

#: The rudder stop: the paper's saturation |delta| <= 35 deg (section 6) and the Esso Osaka's
#: rudder limit [rad]. The autopilot's ``delta_max`` may not exceed it.
RUDDER_STOP_RAD = math.radians(35.0)

#: A command within this of the limit counts as saturated in the metrics [rad].
SATURATION_TOLERANCE_RAD = 1e-9
