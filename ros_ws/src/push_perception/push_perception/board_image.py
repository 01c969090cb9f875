"""`ros2 run push_perception board_image --out board.png`: the calibration board, to print.

Writes the ChArUco board that `calibrate` looks for (the default: 12 x 9 squares of 6 cm, 4.5 cm
DICT_5X5_100 markers, 72 x 54 cm; or the `--squares`, `--square-length`, `--marker-length`,
`--dictionary` given to calibrate too) as a PNG at `--dpi`, with a white margin, and prints the
size it must have on paper. Print it at 100 % (no 'fit to page'), check one square with a ruler,
and lay it flat on the table where `table` is to be: its centre is the origin, its columns run
along table x (docs/REAL_ROBOT.md).
"""
from __future__ import annotations

import argparse
import sys

import cv2

from push_perception.charuco_calibration import BoardSpec
from push_perception.cli import parse_strict

INCH = 0.0254


def board_png(board: BoardSpec, dpi: float, margin: float):
    """The board image (uint8 grey) at `dpi` with a white margin of `margin` metres."""
    nx, ny = (int(s) for s in board.squares)
    px_per_m = dpi / INCH
    margin_px = int(round(margin * px_per_m))
    size = (int(round(nx * board.square_length * px_per_m)) + 2 * margin_px,
            int(round(ny * board.square_length * px_per_m)) + 2 * margin_px)
    return board.make().generateImage(size, marginSize=margin_px, borderBits=1)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog='board_image', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    d = BoardSpec()
    p.add_argument('--out', required=True, help='the PNG to write')
    p.add_argument('--dpi', type=float, default=150.0, help='print resolution')
    p.add_argument('--margin', type=float, default=0.01, help='white margin around the squares (m)')
    p.add_argument('--squares', type=int, nargs=2, default=list(d.squares), metavar=('NX', 'NY'))
    p.add_argument('--square-length', type=float, default=d.square_length, help='m')
    p.add_argument('--marker-length', type=float, default=d.marker_length, help='m')
    p.add_argument('--dictionary', default=d.dictionary)
    args = parse_strict(p, argv)
    board = BoardSpec(tuple(args.squares), args.square_length, args.marker_length, args.dictionary)
    try:
        image = board_png(board, args.dpi, args.margin)
    except (ValueError, cv2.error) as err:
        print(f'board_image: {err}', file=sys.stderr)
        return 1
    if not cv2.imwrite(args.out, image):
        print(f'board_image: cannot write {args.out}', file=sys.stderr)
        return 1
    h, w = image.shape[:2]
    print(f'wrote {args.out}: {w} x {h} px; print at {args.dpi:g} dpi = '
          f'{w / args.dpi * INCH * 100:.1f} x {h / args.dpi * INCH * 100:.1f} cm, squares of '
          f'{board.square_length * 100:g} cm')
    return 0


if __name__ == '__main__':
    sys.exit(main())
