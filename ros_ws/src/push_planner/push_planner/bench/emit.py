"""The one line format every planner benchmark prints: `{"name", "value", "unit"}` (scripts/run_bench.py)."""
from __future__ import annotations

import json


def emit(name: str, value: float, unit: str, digits: int = 6) -> None:
    """Prints one bench line, the value rounded to `digits` decimals."""
    print(json.dumps({'name': name, 'value': round(float(value), digits), 'unit': unit}), flush=True)
