"""Puts every ros_ws/src/<pkg> on sys.path so the plain modules test without a colcon build."""
import pathlib
import sys

_src = pathlib.Path(__file__).parent / 'ros_ws' / 'src'
for _pkg in sorted(_src.iterdir()):
    if (_pkg / 'package.xml').exists() and str(_pkg) not in sys.path:
        sys.path.insert(0, str(_pkg))
