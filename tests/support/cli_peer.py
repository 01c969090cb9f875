"""A peer process for the `ros2 param | service | action` tests: node `cli_peer` with a validated
parameter, a read-only one and an array, service /cli/reset, and action /cli/push_to_pose, whose
goal sends three feedbacks (or waits to be cancelled when the yaw tolerance is negative)."""
import time

import rclpy
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.action import ActionServer, CancelResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node

from push_msgs.action import PushToPose
from push_msgs.srv import ResetEpisode
from push_perception.spin import spin_until_shutdown


class CliPeer(Node):
    def __init__(self):
        super().__init__('cli_peer')
        self.declare_parameter('candidates', 400, ParameterDescriptor(description='a count >= 1'))
        self.declare_parameter('model_path', 'models/ppe.pt', ParameterDescriptor(read_only=True))
        self.declare_parameter('gains.weights', [0.5, 1.5])
        self.add_on_set_parameters_callback(self._on_set)
        self.create_service(ResetEpisode, '/cli/reset', self._on_reset)
        ActionServer(self, PushToPose, '/cli/push_to_pose', self._execute,
                     cancel_callback=lambda _goal: CancelResponse.ACCEPT,
                     callback_group=ReentrantCallbackGroup())

    def _on_set(self, params):
        for param in params:
            if param.name == 'candidates' and (param.type_ != param.Type.INTEGER or param.value < 1):
                return SetParametersResult(successful=False, reason='candidates must be an integer >= 1')
        return SetParametersResult(successful=True)

    def _on_reset(self, request, response):
        response.success = True
        response.message = f'reset {request.object_name} seed={request.seed}'
        return response

    def _execute(self, goal_handle):
        result = PushToPose.Result()
        steps = 0
        while goal_handle.request.yaw_tolerance < 0 or steps < 3:
            if goal_handle.is_cancel_requested:
                goal_handle.canceled()
                result.outcome, result.reason = PushToPose.Result.OUTCOME_CANCELED, 'cancelled'
                return result
            steps += 1
            goal_handle.publish_feedback(PushToPose.Feedback(stage=1, step=steps, total_steps=steps))
            time.sleep(0.1)
        goal_handle.succeed()
        result.outcome, result.translate_pushes = PushToPose.Result.OUTCOME_SUCCEEDED, steps
        result.position_error = goal_handle.request.target.pose.position.x
        return result


def main():
    rclpy.init()
    node = CliPeer()
    spin_until_shutdown(node, MultiThreadedExecutor(num_threads=8))


if __name__ == '__main__':
    main()
