"""The QoS profiles of the topic contract (docs/INTERFACES.md), one home for every node.

Camera-like streams follow REP 2003: the driver publishes them RELIABLE (system default) and
every consumer subscribes with SENSOR_DATA (best effort), which matches a reliable or a
best-effort publisher alike.
"""
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)   # commands, results, goals, state
LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL,
                     reliability=ReliabilityPolicy.RELIABLE)              # the camera pose
# Goals and the statuses that answer them: a burst (a script's goals, a flood of bad ones) must not
# overwrite messages not yet taken by a busy node; every goal gets its status.
REQUESTS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
SENSOR_DATA = qos_profile_sensor_data   # best effort, volatile, keep last 5: subscribers of the mask and camera info
