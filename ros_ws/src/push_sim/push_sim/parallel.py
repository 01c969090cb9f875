"""Run independent jobs on a local process pool or on a Ray cluster; results come back to the driver.

    for result in imap_unordered(fn, jobs, backend='ray', workers=4, ray_address='auto'): ...

Both backends yield `fn(job)` as each job completes, in completion order (callers that need an
order carry an index in the job). `fn`, the jobs and the results travel by pickle, so `fn` must
be a module-level function. An `initializer(*initargs)` runs once per worker process before its
first job (a simulator, loaded models). With Ray a job whose worker dies is retried (`max_retries`);
the driver writes each result as it arrives, so a lost worker never loses a finished job.
Ray is optional (`make setup-ray`); the local backend needs only the standard library.
"""
from __future__ import annotations

import importlib.util
import multiprocessing
import pickle
from typing import Any, Callable, Iterable, Iterator

BACKENDS = ('local', 'ray')
MAX_RETRIES = 3

_initialized: set = set()


def unavailable(backend: str) -> str:
    """Why `backend` cannot run here ('' when it can)."""
    if backend not in BACKENDS:
        return f"unknown backend '{backend}' (choose from {', '.join(BACKENDS)})"
    if backend == 'ray' and importlib.util.find_spec('ray') is None:
        return "backend 'ray' needs Ray, which is not installed: run `make setup-ray`"
    return ''


def _ensure_initialized(initializer, initargs) -> None:
    key = (initializer.__module__, initializer.__qualname__, pickle.dumps(initargs))
    if key not in _initialized:
        initializer(*initargs)
        _initialized.add(key)


def _call(fn, job, initializer, initargs):
    if initializer is not None:
        _ensure_initialized(initializer, initargs)
    return fn(job)


def imap_unordered(fn: Callable, jobs: Iterable, backend: str = 'local', workers: int = 1,
                   ray_address: str | None = None, initializer: Callable | None = None,
                   initargs: tuple = ()) -> Iterator[Any]:
    """fn(job) for every job, yielded as each completes (see the module docstring)."""
    jobs = list(jobs)
    if backend == 'local':
        yield from _local(fn, jobs, workers, initializer, initargs)
    elif backend == 'ray':
        yield from _ray(fn, jobs, workers, ray_address, initializer, initargs)
    else:
        raise ValueError(f"unknown backend '{backend}' (choose from {', '.join(BACKENDS)})")


def _local(fn, jobs, workers, initializer, initargs):
    if not jobs:
        return
    with multiprocessing.get_context('spawn').Pool(workers, initializer, initargs) as pool:
        yield from pool.imap_unordered(fn, jobs)


def connect_ray(ray_address: str | None, workers: int):
    """ray, connected to `ray_address` ('auto', 'ray://host:10001', ...) or to a new local
    instance with `workers` CPUs when it is None; an instance already up in this process is kept."""
    try:
        import ray
    except ImportError as err:
        raise RuntimeError("backend 'ray' needs Ray: run `make setup-ray`") from err
    if not ray.is_initialized():
        if ray_address:
            ray.init(address=ray_address, log_to_driver=False)
        else:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    return ray


def _ray(fn, jobs, workers, ray_address, initializer, initargs):
    if not jobs:
        return
    ray = connect_ray(ray_address, workers)
    task = ray.remote(num_cpus=1, max_retries=MAX_RETRIES)(_call)
    shared = [ray.put(value) for value in (fn, initializer, initargs)]   # sent once, not per job
    pending = [task.remote(shared[0], job, shared[1], shared[2]) for job in jobs]
    while pending:
        done, pending = ray.wait(pending, num_returns=1)
        yield ray.get(done[0])
