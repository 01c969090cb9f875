"""Data generation on both backends (push_sim.parallel): the same shards, bit for bit, and a run
resumed on the other backend completes the same dataset."""
import os
import sys

import numpy as np
import pytest

from push_sim import parallel
from push_sim.datagen import GenConfig, generate

CFG = dict(shard_size=2, seed=7)


def shards(folder) -> dict:
    return {p.name: dict(np.load(p)) for p in sorted(folder.glob('shard_*[0-9].npz'))}


def assert_same(a: dict, b: dict) -> None:
    assert sorted(a) == sorted(b)
    for name in a:
        assert sorted(a[name]) == sorted(b[name])
        for key in a[name]:
            np.testing.assert_array_equal(a[name][key], b[name][key], err_msg=f'{name}:{key}')


def test_unknown_backend_is_refused():
    with pytest.raises(ValueError, match='unknown backend'):
        list(parallel.imap_unordered(abs, [1], backend='slurm'))


def test_local_pool_returns_every_result():
    assert sorted(parallel.imap_unordered(abs, [-3, 1, -2], workers=2)) == [1, 2, 3]


@pytest.mark.ray
def test_ray_reproduces_local_shards_and_resumes_a_local_run(tmp_path, ray_instance):
    generate(GenConfig(sequences=6, **CFG), tmp_path / 'local', workers=1)
    generate(GenConfig(sequences=2, **CFG), tmp_path / 'mixed', workers=1)        # shard 0 only
    run = generate(GenConfig(sequences=6, **CFG), tmp_path / 'mixed', workers=2, backend='ray')
    assert run['shards_written'] == 2 and run['backend'] == 'ray'
    local, mixed = shards(tmp_path / 'local'), shards(tmp_path / 'mixed')
    assert len(local) == 3
    assert_same(local, mixed)


def _dies_once(job):
    """Kills its worker process the first time it runs (a lost machine), then returns its value."""
    marker, value = job
    if not os.path.exists(marker):
        open(marker, 'w').close()
        os._exit(1)
    return value


@pytest.mark.ray
def test_a_job_whose_ray_worker_dies_is_run_again(tmp_path, ray_instance):
    import ray.cloudpickle
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])   # workers cannot import tests
    jobs = [(str(tmp_path / f'marker{k}'), k) for k in range(3)]
    assert sorted(parallel.imap_unordered(_dies_once, jobs, backend='ray')) == [0, 1, 2]
    assert all(os.path.exists(marker) for marker, _ in jobs)         # each worker died once


def test_a_backend_that_cannot_run_says_why(monkeypatch):
    import importlib.util
    assert parallel.unavailable('local') == ''
    assert 'unknown backend' in parallel.unavailable('dask')
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, 'find_spec', lambda name: None if name == 'ray' else real(name))
    assert 'make setup-ray' in parallel.unavailable('ray')
