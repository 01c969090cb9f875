"""Puts every ros_ws/src/<pkg> on sys.path so the plain modules test without a colcon build;
the `ray` marker and a session-wide local Ray instance."""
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
    they are deselected and the summary says so."""
    if importlib.util.find_spec('ray') is not None:
        return
    ray_items = [item for item in items if item.get_closest_marker('ray')]
    if ray_items:
        config.hook.pytest_deselected(items=ray_items)
        items[:] = [item for item in items if not item.get_closest_marker('ray')]
        config._ray_deselected = len(ray_items)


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
