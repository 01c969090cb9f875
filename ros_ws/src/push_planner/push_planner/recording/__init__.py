"""Recording and replay of the node graph's topics as rosbag2 directories with MCAP storage."""
