"""config/planner.yaml shows, commented out, the value every planner field has in the default preset."""
import dataclasses
import pathlib
import re

import yaml

from push_planner.planning.presets import DEFAULT_PLANNER, preset_config

YAML = pathlib.Path(__file__).resolve().parents[1] / 'config' / 'planner.yaml'


def test_the_commented_defaults_are_the_default_presets():
    shown = {}
    for line in YAML.read_text().splitlines():
        m = re.match(r'\s*# ([a-z0-9_]+): (\S+)\s+#', line)
        if m:
            shown[m.group(1)] = yaml.safe_load(m.group(2))
    config = preset_config(DEFAULT_PLANNER)
    fields = {f.name for f in dataclasses.fields(config)}
    assert fields <= set(shown), f'planner.yaml does not show {sorted(fields - set(shown))}'
    wrong = {n: (shown[n], getattr(config, n)) for n in fields if shown[n] != getattr(config, n)}
    assert not wrong, f'planner.yaml shows (value, preset value): {wrong}'
