"""No goal is lost under a flood: 250 malformed goals at 20 Hz on /push/goal, while masks, camera
infos, push commands and PCOMs are flooded at the same rate, get 250 refusals with reasons on
/push/status (the graph in fast mode over DDS)."""
import math
import sys
import time

import pytest
import rclpy
from geometry_msgs.msg import PointStamped, PoseStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image

from push_msgs.msg import PlannerStatus, PushCommand
from push_perception.qos import SENSOR_DATA
from support.processes import Processes

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(240)]
DOMAIN = 229
GOALS = 250
RATE = 20.0
DEEP = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def _malformed_goal(k: int) -> PoseStamped:
    """Goal k: another frame, a NaN, or a position outside the object workspace, in turn."""
    msg = PoseStamped()
    msg.header.frame_id = 'map' if k % 3 == 0 else 'table'
    msg.pose.position.x = math.nan if k % 3 == 1 else 0.05
    msg.pose.position.y = 0.9 + 0.001 * k if k % 3 == 2 else 0.0     # no two alike
    msg.pose.orientation.w = 1.0
    return msg


def test_every_malformed_goal_of_a_flood_is_refused_with_a_reason(tmp_path):
    log = tmp_path / 'graph.log'
    with Processes(DOMAIN) as procs:
        graph = procs.start([sys.executable, '-m', 'push_planner.nodes.bringup', '--sim-args',
                             'mode:=fast', 'object:=arrow'], log=log)
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=DOMAIN)
        node = rclpy.create_node('flooder', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        seen = {'mask': None, 'info': None}
        statuses = []
        node.create_subscription(Image, '/push/mask', lambda m: seen.update(mask=m), SENSOR_DATA)
        node.create_subscription(CameraInfo, '/push/camera_info', lambda m: seen.update(info=m),
                                 SENSOR_DATA)
        node.create_subscription(PlannerStatus, '/push/status', statuses.append, DEEP)
        goal_pub = node.create_publisher(PoseStamped, '/push/goal', DEEP)
        flood = {'mask': node.create_publisher(Image, '/push/mask', 10),
                 'info': node.create_publisher(CameraInfo, '/push/camera_info', 10)}
        command_pub = node.create_publisher(PushCommand, '/push/command', 10)
        pcom_pub = node.create_publisher(PointStamped, '/push/pcom', 10)

        def spin_until(predicate, timeout):
            end = time.monotonic() + timeout
            while time.monotonic() < end and not predicate():
                executor.spin_once(timeout_sec=0.02)
            return predicate()
        try:
            assert spin_until(lambda: seen['mask'] and seen['info']
                              and node.count_subscribers('/push/goal') >= 1
                              and node.count_publishers('/push/status') >= 1, 90.0), \
                f'graph did not come up:\n{log.read_text()[-3000:]}'
            spin_until(lambda: False, 3.0)         # the planner past its start-up
            for k in range(GOALS):
                goal_pub.publish(_malformed_goal(k))
                flood['mask'].publish(seen['mask'])
                flood['info'].publish(seen['info'])
                command = PushCommand(id=k + 1)            # unstamped: refused by the sim
                command.header.frame_id = 'table'
                command_pub.publish(command)
                pcom = PointStamped()
                pcom.header.frame_id = 'map'
                pcom_pub.publish(pcom)
                spin_until(lambda: False, 1.0 / RATE)

            def refused():
                return [s for s in statuses if s.outcome == PlannerStatus.OUTCOME_REJECTED]
            spin_until(lambda: len(refused()) >= GOALS, 60.0)
            assert len({s.goal_id for s in refused()}) == GOALS, \
                f'{len(refused())} of {GOALS} goals refused'
            assert all(s.reason.strip() for s in refused())
            assert graph.poll() is None, 'the graph died'
        finally:
            node.destroy_node()
            executor.shutdown()
            context.try_shutdown()
