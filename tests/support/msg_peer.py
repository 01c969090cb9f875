"""A peer process for the round-trip tests: publishes every sample message on /rt/<Type> and
serves /rt/reset (echoing the request into the response) and /rt/ground_truth."""
import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile

from push_msgs.srv import GetGroundTruth, ResetEpisode
from push_perception.spin import spin_until_shutdown
from support.sample_messages import ground_truth_response, sample_messages


class MsgPeer(Node):
    def __init__(self):
        super().__init__('msg_peer')
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        for name, msg in sample_messages().items():
            self.create_publisher(type(msg), f'/rt/{name}', latched).publish(msg)
        self.create_service(ResetEpisode, '/rt/reset', self._on_reset)
        self.create_service(GetGroundTruth, '/rt/ground_truth', lambda _req, _res: ground_truth_response())

    def _on_reset(self, request, response):
        response.success = True
        response.object_name = request.object_name
        response.message = f'seed={request.seed} pcom={[float(v) for v in request.pcom]} randomize={request.randomize}'
        response.pose.position.x, response.pose.position.y = request.x, request.y
        return response


def main():
    rclpy.init()
    node = MsgPeer()
    spin_until_shutdown(node)


if __name__ == '__main__':
    main()
