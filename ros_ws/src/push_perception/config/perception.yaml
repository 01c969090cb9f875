# Parameters of the perception node (push_perception/perception_node.py).
perception:
  ros__parameters:
    min_blob_area_px: 20      # px: components smaller than this are noise; more than one larger -> invalid
    contour_spacing: 0.003    # m: arc-length spacing of the published contour points
    normal_smoothing: 0.012   # m: tangents for the normals are averaged over +- this arc length
    edge_blur_px: 0.5         # px: Gaussian blur of the mask before its outline is traced (0 = none)
    warn_throttle_s: 2.0      # s: at most one warning per this period for rejected masks
