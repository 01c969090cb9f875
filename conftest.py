"""Puts every ros_ws/src/<pkg> on sys.path so the plain modules test without a colcon build;
the `ray` marker, a session-wide local Ray instance and the groups of pytest-xdist."""
import importlib.util
import pathlib
import sys

import pytest

_src = pathlib.Path(__file__).parent / 'ros_ws' / 'src'
for _pkg in sorted(_src.iterdir()):
    if (_pkg / 'package.xml').exists() and str(_pkg) not in sys.path:
        sys.path.insert(0, str(_pkg))


def pytest_collection_modifyitems(config, items):
    """Tests marked `ray` run where Ray is installed (`make setup-ray`, as .ci/run does); elsewhere
    they are deselected and the summary says so. Then the groups of pytest-xdist (_group_tests)."""
    if importlib.util.find_spec('ray') is None:
        ray_items = [item for item in items if item.get_closest_marker('ray')]
        if ray_items:
            config.hook.pytest_deselected(items=ray_items)
            items[:] = [item for item in items if not item.get_closest_marker('ray')]
            config._ray_deselected = len(ray_items)
    _group_tests(config, items)


def _group_tests(config, items):
    """For `--dist loadgroup` (scripts/run_tests.sh): a test runs in one worker with the other tests
    of its file (their module fixtures, the file's ROS domain), unless it is marked `spread` (a
    group of its own) or names its own `xdist_group`; the `ray` tests share one worker (one Ray
    instance). In a worker, the groups with `slow`, `ray` or `ros` tests are queued first, so
    that no long one starts last."""
    weights = {}
    for item in items:
        if item.get_closest_marker('ray'):
            item.add_marker(pytest.mark.xdist_group('ray'))
        elif not item.get_closest_marker('xdist_group'):
            spread = item.get_closest_marker('spread') is not None
            item.add_marker(pytest.mark.xdist_group(item.nodeid if spread else item.nodeid.split('::')[0]))
        weight = next((w for w, mark in enumerate(('slow', 'ray', 'ros')) if item.get_closest_marker(mark)), 3)
        weights[_group(item)] = min(weight, weights.get(_group(item), weight))
    if hasattr(config, 'workerinput'):
        items.sort(key=lambda item: weights[_group(item)])


def _group(item) -> str:
    """The item's xdist group name, as pytest-xdist forms it."""
    return '_'.join(sorted({str(m.args[0] if m.args else m.kwargs.get('name', 'default'))
                            for m in item.iter_markers('xdist_group')}))


def pytest_terminal_summary(terminalreporter, config):
    if getattr(config, '_ray_deselected', 0):
        terminalreporter.write_line(f'{config._ray_deselected} tests marked ray deselected: Ray is '
                                    'not installed (make setup-ray installs it)')


@pytest.fixture(scope='session')
def ray_instance():
    """A local Ray instance with 2 CPUs for the whole session, shut down at its end."""
    import ray
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             object_store_memory=200 * 1024 * 1024)
    yield ray
    ray.shutdown()
