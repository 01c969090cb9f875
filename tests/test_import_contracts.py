"""The layer rules of docs/ARCHITECTURE.md, enforced with import-linter's contracts in .importlinter."""
import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
SRC = ROOT / 'ros_ws' / 'src'


def _lint(config: pathlib.Path, *paths: pathlib.Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(str(p) for p in paths))
    exe = shutil.which('lint-imports')
    assert exe, 'lint-imports is not installed (requirements.txt pins import-linter)'
    return subprocess.run([exe, '--config', str(config), '--no-cache'], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)


def test_every_import_contract_is_kept():
    out = _lint(ROOT / '.importlinter', SRC / 'push_perception', SRC / 'push_planner', SRC / 'push_sim')
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    assert 'Contracts: 7 kept, 0 broken.' in out.stdout


@pytest.mark.parametrize('module, line', [
    ('planning/goal.py', 'from push_planner.nodes import ros_common'),     # ROS in the plain core
    ('nodes/planner_node.py', 'import push_sim.world'),                   # a deployment needing the sim
])
def test_a_forbidden_import_breaks_a_contract(tmp_path, module, line):
    """The same contracts over a copy of the planner package with one forbidden import added."""
    for pkg in ('push_perception', 'push_planner', 'push_sim'):
        shutil.copytree(SRC / pkg / pkg, tmp_path / pkg / pkg,
                        ignore=shutil.ignore_patterns('__pycache__'))
    bad = tmp_path / 'push_planner' / 'push_planner' / module
    bad.write_text(bad.read_text() + f'\n{line}  # noqa\n')
    out = _lint(ROOT / '.importlinter', *(tmp_path / p for p in ('push_perception', 'push_planner', 'push_sim')))
    assert out.returncode != 0
    importer = 'push_planner.' + module.removesuffix('.py').replace('/', '.')
    assert 'BROKEN' in out.stdout and importer in out.stdout
