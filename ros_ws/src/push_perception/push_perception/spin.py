"""The end of every node's main(): spin until Ctrl-C or an external shutdown, then clean up."""
import rclpy
from rclpy.executors import ExternalShutdownException


def spin_until_shutdown(node, executor=None) -> None:
    """Spins `node` (on `executor` if given), then destroys it and shuts rclpy down."""
    try:
        if executor is None:
            rclpy.spin(node)
        else:
            executor.add_node(node)
            executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
