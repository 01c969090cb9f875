"""The `table` frame defined by a ChArUco board lying on the table, and the default board (ROS-free).

The board lies flat on the table, centred on the table origin, its squares' rows along table x
and y, the first square (OpenCV's top-left, black) at table -x, +y:
- table origin = the board's centre (a chessboard corner when both square counts are even);
- table x = the board's +x (OpenCV's board frame x: along the squares' columns);
- table y = minus the board's y (OpenCV's board y points 'down' the rows of the board image);
- table z = up, minus the board's z (OpenCV's board z points into the board).

OpenCV 5's board frame (`cv2.aruco.CharucoBoard`) has its origin at the board's outer top-left
corner (the first square's corner); chessboard corner k = (i, j) lies at ((j + 1) L, (i + 1) L, 0).
The board image of `generateImage` shows the frame as an image: x along the columns, y down the rows.
"""
import numpy as np

SQUARES = (12, 9)            # squares along table x, along table y
SQUARE_LENGTH = 0.06         # m: the board is 0.72 m x 0.54 m
MARKER_LENGTH = 0.045        # m
DICTIONARY = 'DICT_5X5_100'  # a cv2.aruco predefined dictionary name


def board_to_table(squares=SQUARES, square_length: float = SQUARE_LENGTH) -> np.ndarray:
    """4x4 transform taking a point in OpenCV board coordinates to `table` (p_table = T p_board)."""
    width, height = squares[0] * square_length, squares[1] * square_length
    T = np.diag([1.0, -1.0, -1.0, 1.0])
    T[:3, 3] = (-width / 2.0, height / 2.0, 0.0)
    return T
