"""The console scripts of push_perception's nodes, ended quietly by Ctrl-C."""
from push_perception.quiet_entry import entry

perception = entry('push_perception.perception_node')
rgbd_mask = entry('push_perception.rgbd_mask_node')
