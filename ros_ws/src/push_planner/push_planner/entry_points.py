"""The node graph's console scripts of push_planner, ended quietly by Ctrl-C (the
recorder keeps rclpy's shutdown: it must close its bag)."""
from push_perception.quiet_entry import entry

ppe = entry('push_planner.nodes.ppe_node')
planner = entry('push_planner.nodes.planner_node')
