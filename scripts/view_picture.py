"""The README's picture of the live view, drawn from a file the view saved (no Foxglove app here).

    python scripts/view_picture.py out/view.mcap docs/view.png
"""
import argparse
import sys

from push_planner.view.render import render


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('mcap', help='a file of `ros2 run push_planner view --save FILE`')
    parser.add_argument('png', help='the picture to write')
    args = parser.parse_args()
    drawn = render(args.mcap, args.png)
    print(f"view_picture: {len(drawn['entities'])} entities, {drawn['errors']} error samples -> {args.png}")
    return 0


if __name__ == '__main__':
    sys.exit(main())
