"""board_image writes the board calibrate detects, at the printed scale it states."""
import cv2
import numpy as np

from push_perception.board_image import INCH, board_png, main
from push_perception.charuco_calibration import BoardSpec


def test_the_written_board_is_the_one_calibrate_detects(tmp_path, capsys):
    out = tmp_path / 'board.png'
    assert main(['--out', str(out), '--dpi', '40']) == 0
    assert '74.0 x 56.0 cm' in capsys.readouterr().out   # 72 x 54 cm of squares, 1 cm margins
    image = cv2.imread(str(out), cv2.IMREAD_GRAYSCALE)
    board = BoardSpec()
    corners, ids, _, _ = cv2.aruco.CharucoDetector(board.make()).detectBoard(image)
    assert ids is not None and len(ids) == (board.squares[0] - 1) * (board.squares[1] - 1)


def test_the_scale_follows_the_dpi():
    board = BoardSpec()
    image = board_png(board, 50.0, 0.0)
    assert image.shape[1] == round(board.squares[0] * board.square_length * 50.0 / INCH)
    assert np.isin(np.unique(image), [0, 255]).all()


def test_a_bad_board_fails_with_the_reason(tmp_path, capsys):
    assert main(['--out', str(tmp_path / 'b.png'), '--marker-length', '0.1']) == 1
    assert 'marker length' in capsys.readouterr().err
