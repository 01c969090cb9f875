"""What every node of the graph must agree on (docs/INTERFACES.md), read from one file:
`config/contract.yaml` of push_perception (beside the package in the source tree, in the
package's share folder once installed).

Both sides of the topics use them: a driver refuses pushes outside PUSH_WORKSPACE and places
objects inside OBJECT_WORKSPACE; the planner plans inside the same limits; perception, the PPE, the
planner and the driver meet the table at PLANE_HEIGHT; goals default to the paper's region.
"""
from pathlib import Path

import yaml


def contract_file() -> Path:
    """The contract's YAML file: beside the sources, else in the installed share folder."""
    beside = Path(__file__).resolve().parent.parent / 'config' / 'contract.yaml'
    if beside.is_file():
        return beside
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory('push_perception')) / 'config' / 'contract.yaml'


def _load() -> dict:
    path = contract_file()
    values = yaml.safe_load(path.read_text())['contract']
    expected = {'table_frame', 'push_workspace', 'object_workspace', 'pusher_radius', 'plane_height',
                'position_tolerance', 'orientation_tolerance_deg'}
    if set(values) != expected:
        raise ValueError(f'{path}: expected the keys {sorted(expected)}, got {sorted(values)}')
    return values


_VALUES = _load()
TABLE_FRAME: str = str(_VALUES['table_frame'])
PUSH_WORKSPACE: float = float(_VALUES['push_workspace'])
OBJECT_WORKSPACE: float = float(_VALUES['object_workspace'])
PUSHER_RADIUS: float = float(_VALUES['pusher_radius'])
PLANE_HEIGHT: float = float(_VALUES['plane_height'])
POSITION_TOLERANCE: float = float(_VALUES['position_tolerance'])
ORIENTATION_TOLERANCE_DEG: float = float(_VALUES['orientation_tolerance_deg'])
