"""A ChArUco board lying flat on the table: its texture and its PyBullet body (ROS-free).

The board is the one of `push_perception.charuco_frame` (which defines `table` from it: centred on
the table origin, board x = table x, board y = table -y); default 12 x 9 squares of 6 cm with
4.5 cm DICT_5X5_100 markers (72 cm x 54 cm, in view from every camera pose of rgbd_camera), on a
white margin of 1 cm. It is a visual-only quad mesh (no collision, no mass) 0.3 mm above the table
top, textured with OpenCV 5's `CharucoBoard.generateImage` over its whole face through its own
texture coordinates (a box's texture would cover only part of a face). `show(False)` hides it (a
fully transparent body, which the renderer skips) so that objects are not pushed over the pattern;
a world rebuilt by a reset needs `add` again (PyBullet forgets its bodies and textures).

The body is the board that any PyBullet rendering shows (the sim's scene view); rgbd_camera draws
the same texture at the same place itself, anti-aliased, instead of letting TinyRenderer
point-sample it (its test checks that both agree).
"""
from __future__ import annotations

import pathlib
import tempfile

import cv2
import numpy as np
import pybullet as pb

from push_perception import charuco_frame

LIFT = 0.0003               # m above the table top: no z-fighting with it
MARGIN = 0.01               # m of white around the squares
PIXELS_PER_SQUARE = 100     # texture resolution (0.6 mm texels for 6 cm squares)
SHOWN_RGBA, HIDDEN_RGBA = (1.0, 1.0, 1.0, 1.0), (1.0, 1.0, 1.0, 0.0)


def make_board(squares=charuco_frame.SQUARES, square_length: float = charuco_frame.SQUARE_LENGTH,
               marker_length: float = charuco_frame.MARKER_LENGTH,
               dictionary: str = charuco_frame.DICTIONARY) -> cv2.aruco.CharucoBoard:
    """The OpenCV board (squares along table x, along table y; lengths in m; a DICT_* name)."""
    return cv2.aruco.CharucoBoard(tuple(int(s) for s in squares), float(square_length),
                                  float(marker_length),
                                  cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, dictionary)))


def board_texture(board: cv2.aruco.CharucoBoard, margin_px: int,
                  pixels_per_square: int = PIXELS_PER_SQUARE) -> np.ndarray:
    """(h, w) uint8 image of the board: its squares exactly pixels_per_square texels wide (square
    (i, j) at rows margin + i * pps...), on a white margin of margin_px texels."""
    nx, ny = board.getChessboardSize()
    image = board.generateImage((nx * pixels_per_square, ny * pixels_per_square), marginSize=0,
                                borderBits=1)
    return cv2.copyMakeBorder(image, margin_px, margin_px, margin_px, margin_px,
                              cv2.BORDER_CONSTANT, value=255)


def _quad_obj(half_x: float, half_y: float) -> str:
    """OBJ text of the board's upward-facing quad, texture v = 1 at the image's top row (table +y)."""
    return (f'v {-half_x} {-half_y} 0\nv {half_x} {-half_y} 0\nv {half_x} {half_y} 0\n'
            f'v {-half_x} {half_y} 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n'
            'f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n')


class CharucoBoardBody:
    """The board's files (in a temporary directory) and its body in one PyBullet world."""

    def __init__(self, squares=charuco_frame.SQUARES,
                 square_length: float = charuco_frame.SQUARE_LENGTH,
                 marker_length: float = charuco_frame.MARKER_LENGTH,
                 dictionary: str = charuco_frame.DICTIONARY, visible: bool = True):
        self.squares = tuple(int(s) for s in squares)
        self.square_length = float(square_length)
        self.texel = self.square_length / PIXELS_PER_SQUARE     # m per texture pixel
        self.board = make_board(squares, square_length, marker_length, dictionary)
        self.visible = bool(visible)
        self.body: int | None = None
        self._client: int | None = None
        self._tmp = tempfile.TemporaryDirectory(prefix='charuco_')
        pps = PIXELS_PER_SQUARE
        margin_px = round(MARGIN / self.square_length * pps)
        self.half_size = tuple((n * pps + 2 * margin_px) * self.texel / 2 for n in self.squares)
        self.texture = board_texture(self.board, margin_px)
        directory = pathlib.Path(self._tmp.name)
        self._texture = str(directory / 'board.png')
        self._mesh = str(directory / 'board.obj')
        cv2.imwrite(self._texture, self.texture)
        pathlib.Path(self._mesh).write_text(_quad_obj(*self.half_size))

    def texel_to_table(self) -> np.ndarray:
        """3x3: texture pixel (column, row, 1), pixel centres at integers -> table (x, y, 1)."""
        texel, (hx, hy) = self.texel, self.half_size
        return np.array([[texel, 0.0, -hx + texel / 2], [0.0, -texel, hy - texel / 2],
                         [0.0, 0.0, 1.0]])

    def board_to_table(self) -> np.ndarray:
        """4x4: OpenCV board coordinates -> table (charuco_frame.board_to_table of this board)."""
        return charuco_frame.board_to_table(self.squares, self.square_length)

    def corners_in_table(self) -> np.ndarray:
        """(N, 3) table coordinates of the chessboard corners by id, on the board's top (z = LIFT)."""
        corners = np.asarray(self.board.getChessboardCorners(), dtype=float)
        T = self.board_to_table()
        return corners @ T[:3, :3].T + T[:3, 3] + (0.0, 0.0, LIFT)

    def add(self, client: int) -> int:
        """Create the body in `client` (shown or hidden as `visible` says); returns its id."""
        vis = pb.createVisualShape(pb.GEOM_MESH, fileName=self._mesh, physicsClientId=client)
        self.body = pb.createMultiBody(0.0, -1, vis, (0.0, 0.0, LIFT), physicsClientId=client)
        texture = pb.loadTexture(self._texture, physicsClientId=client)
        pb.changeVisualShape(self.body, -1, textureUniqueId=texture, physicsClientId=client)
        self._client = client
        self.show(self.visible)
        return self.body

    def show(self, visible: bool) -> None:
        """Show (True) or hide (False) the board; remembered for the next `add`."""
        self.visible = bool(visible)
        if self.body is not None:
            pb.changeVisualShape(self.body, -1, rgbaColor=SHOWN_RGBA if self.visible else HIDDEN_RGBA,
                                 physicsClientId=self._client)

    def close(self) -> None:
        """Delete the texture and mesh files."""
        self._tmp.cleanup()
