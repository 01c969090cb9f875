# The tolerances of one joint (control_msgs, Jazzy release): 0 = the server's default, -1 = none.
string name
float64 position  # in radians or meters (for a revolute or prismatic joint, respectively)
float64 velocity  # in rad/sec or m/sec
float64 acceleration  # in rad/sec^2 or m/sec^2
