# What perception sees of the object in one mask (perception -> PPE, planner, /push/object_state).

std_msgs/Header header        # stamp: copied from the mask; frame_id: "table"
bool valid                    # false: empty mask, several blobs, no camera model yet, ...
string reason                 # why valid is false; empty when valid
uint32 blob_count             # connected components found in the mask
geometry_msgs/Point vcom      # visual centre of mass: centroid of the mask on the table (m, `table`)
float64 vcom_u                # the same centroid in image pixels (column)
float64 vcom_v                # the same centroid in image pixels (row)
float64 area                  # mask area on the table (m^2)
geometry_msgs/Point[] contour     # outer contour, counter-clockwise seen from above (m, `table`)
geometry_msgs/Vector3[] normals   # outward unit normal at each contour point (`table`, z = 0)
