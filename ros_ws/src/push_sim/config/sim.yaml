# Parameters of the `sim` node (push_sim.sim_node). Start with:
#   ros2 run push_sim sim --ros-args --params-file config/sim.yaml
sim:
  ros__parameters:
    object_file: ""          # object YAML (docs/INTERFACES.md, "Object specification"); "" = installed share/push_sim/objects/novel.yaml
    object: ""               # object name in object_file; "" = the first
    seed: 0                  # seed of a random PCOM (pcom: random) and of randomize
    randomize: false         # randomise size (x0.8-1.2) and aspect ratio (x0.8-1.25) of the object
    mode: arm                # arm: UR10 under joint control | fast: arm-free pusher, same contacts
    real_time: false         # true: pace the physics to wall time; false: as fast as possible
    push_speed: 0.05         # default pusher speed along a segment (m/s); 0 = the mode's default
    initial_x: 0.0           # initial pose of the object's own frame in `table` (m, rad)
    initial_y: 0.0
    initial_yaw: 0.0
    mask_rate: 2.0           # the last mask is republished at this rate for late subscribers (Hz); interface ur: rendered afresh
    joint_state_rate: 30.0   # /joint_states rate (Hz), idle and during pushes
    object_pose_rate: 10.0   # /sim/object_pose (ground truth, evaluation only) rate (Hz)
    scene_image_rate: 2.0    # /sim/scene_image (RGB, 3/4 view of arm and object) rate (Hz), only while subscribed; 0 = off
    queue_depth: 8           # commands that may wait for execution; a command finding it full is refused
    max_command_age: 10.0    # commands stamped longer ago are refused (s); 0 = no limit
    interface: push          # push: the push driver contract (/push/command, /push/result) | ur: ur_robot_driver's trajectory controllers, status topics and /sim/ fault services (needs mode arm; README)
    tf_prefix: ""            # prefix of the joint names in /joint_states and trajectories (interface ur)
    camera: mask             # mask: the top-down mask on /push/mask | rgbd: a D435-like RGB-D camera on /camera/camera/... (frames at mask_rate), no /push/mask (rgbd_publisher.py)
    camera_seed: 0           # rgbd: seed of the camera pose perturbation (2-4 deg tilt, 1-3 cm); -1 = the nominal pose
    noise_seed: 0            # rgbd: seed of the depth noise
    depth_noise: true        # rgbd: D435-like depth noise and missing readings, colour blur and read noise; false = exact colour, 1 mm depth steps
    board: true              # rgbd: the ChArUco calibration board lies on the table at start (/sim/board shows or hides it)
