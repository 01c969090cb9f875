"""A stand-in for the whole graph in recording tests: publishes every topic of the project, with
the types and QoS of the real nodes, at the sim's rates, for `--seconds`; prints the counts sent.

    python -m support.topic_script --seconds 3     # from tests/: {"/push/mask": 6, ...} on stdout
"""
import argparse
import json
import time

import rclpy
from geometry_msgs.msg import PointStamped, PoseStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image, JointState

from push_msgs.msg import ObjectState, PlannerStatus, PushCommand, PushResult

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
# topic: (type, QoS, rate in Hz; 0 = once, latched)
TOPICS = {
    '/push/mask': (Image, RELIABLE, 2.0), '/push/camera_info': (CameraInfo, RELIABLE, 2.0),
    '/push/camera_pose': (PoseStamped, LATCHED, 0.0), '/joint_states': (JointState, 10, 30.0),
    '/sim/object_pose': (PoseStamped, 10, 10.0), '/push/object_state': (ObjectState, RELIABLE, 2.0),
    '/push/command': (PushCommand, RELIABLE, 1.0), '/push/result': (PushResult, RELIABLE, 1.0),
    '/push/status': (PlannerStatus, RELIABLE, 1.0), '/push/pcom': (PointStamped, RELIABLE, 1.0),
    '/push/goal': (PoseStamped, RELIABLE, 0.5),
}


def filled(cls, k: int, stamp):
    msg = cls()
    if hasattr(msg, 'header'):
        msg.header.stamp, msg.header.frame_id = stamp, 'table'
    if cls is Image:
        msg.height, msg.width, msg.step, msg.encoding = 256, 256, 256, 'mono8'
        msg.data = bytes([k % 256]) * (256 * 256)
    elif cls is JointState:
        msg.name, msg.position = [f'j{i}' for i in range(6)], [0.1 * k] * 6
    elif cls is ObjectState:
        msg.valid, msg.area, msg.contour = True, 0.001 * k, [msg.vcom] * 40
    elif hasattr(msg, 'id'):
        msg.id = k
    return msg


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument('--seconds', type=float, default=3.0)
    parser.add_argument('--wait', type=float, default=20.0, help='for a subscriber on every topic')
    args = parser.parse_args()
    rclpy.init()
    node = rclpy.create_node('topic_script')
    pubs = {t: node.create_publisher(cls, t, qos) for t, (cls, qos, _r) in TOPICS.items()}
    deadline = time.monotonic() + args.wait
    while any(p.get_subscription_count() == 0 for p in pubs.values()) and time.monotonic() < deadline:
        time.sleep(0.05)
    sent = dict.fromkeys(TOPICS, 0)
    t0 = time.monotonic()
    while True:
        now = time.monotonic() - t0
        if now > args.seconds:
            break
        for topic, (cls, _qos, rate) in TOPICS.items():
            due = 1 if rate == 0.0 else int(now * rate) + 1
            while sent[topic] < due:
                pubs[topic].publish(filled(cls, sent[topic], node.get_clock().now().to_msg()))
                sent[topic] += 1
        time.sleep(0.005)
    time.sleep(1.0)                 # let the reliable writers deliver before the process ends
    print(json.dumps(sent), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
