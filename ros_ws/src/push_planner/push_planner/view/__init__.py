"""`ros2 run push_planner view`: a live view of the node graph for the Foxglove app (docs/VIEW.md).

The plain modules turn the graph's messages into Foxglove's well-known schemas (`scene`, `model`,
`health`, `mailbox`), write them to a WebSocket server and an MCAP file (`sink`), and read a saved
file back (`proto`, `readback`, `render`); `node` is the thin ROS wrapper, `bench_view` measures
what the view costs the planner.
"""
