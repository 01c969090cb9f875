# Parameters of the rgbd_mask node (push_perception/rgbd_mask_node.py): a calibrated RGB-D camera
# (realsense2_camera with align_depth.enable:=true) to /push/mask, /push/camera_info,
# /push/camera_pose and /push/object_height. `calibration` has no default: pass the file.
rgbd_mask:
  ros__parameters:
    color_topic: /camera/camera/color/image_raw                        # rgb8 / bgr8
    depth_topic: /camera/camera/aligned_depth_to_color/image_raw       # 16UC1 mm or 32FC1 m, aligned to the colour
    info_topic: /camera/camera/color/camera_info                       # the colour camera's model
    calibration: ''             # calibration YAML (camera_pose, table_plane): required
    camera_frame: camera_optical  # frame_id of /push/mask and /push/camera_info
    sync_slop: 0.02             # s: colour and depth stamps this close pair up
    max_rate: 10.0              # Hz: at most this many frames segmented a second, by stamp (0 = all)
    reliable_input: false       # true: subscribe the camera topics RELIABLE (no frame lost from a reliable
                                #   publisher such as the sim; best effort drops many 0.9 MB frames)
    warn_throttle_s: 2.0        # s: at most one log line per period per kind
    min_height: 0.005           # m above the table: lower is table (D435 noise ~1-2 mm at 0.7 m)
    max_height: 0.30            # m: higher is not the object (the arm); above it in view: no mask
    workspace: 0.35             # m: object pixels have |x|, |y| <= this in table (PUSH_WORKSPACE)
    min_blob_area: 0.0002       # m^2: smaller blobs are noise
    edge_jump: 0.015            # m: a depth step to a neighbour that marks a discontinuity
    band_px: 3                  # px: the colour decides within this distance of the depth outline
    unknown_px: 8               # px: and on depth holes and edges within this distance
    min_contrast: 20.0          # RGB distance of object and table colours under which the depth decides
    arm_gap_px: 4               # px: a blob this close to raised non-object pixels is the arm
    arm_clear_px: 30            # px above max_height in the workspace tolerated before 'arm in view'
    still_change: 0.005         # m: a height change between two frames that counts as motion (at least)
    still_fraction: 0.02        # at most this share of the object region may move between two frames
