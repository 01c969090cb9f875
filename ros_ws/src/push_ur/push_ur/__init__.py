"""Driver for a Universal Robots arm: kinematics (`kinematics`), the trajectory of one push
(`push_motion`) and the driver node."""
