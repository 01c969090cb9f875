"""Benchmark: data generation rate with all workers (pushes per second), on a short run, on the
local process pool and on a local Ray instance with as many CPUs (same data, same run).

Prints JSON lines {"name", "value", "unit"} like every benchmark of `make bench`.
"""
import json
import os
import pathlib
import tempfile

from push_sim.datagen import GenConfig, generate


def main() -> None:
    workers = os.cpu_count() or 1
    sequences = 100 * workers
    runs = {}
    for backend in ('local', 'ray'):
        with tempfile.TemporaryDirectory() as tmp:
            runs[backend] = generate(GenConfig(sequences=sequences, shard_size=50, seed=12345),
                                     pathlib.Path(tmp), workers, backend)
    run = runs['local']
    for name, value, unit in (
            (f'datagen_pushes_per_second_{workers}_workers', run['pushes_per_second'], 'pushes/s'),
            (f'datagen_ray_pushes_per_second_{workers}_cpus', runs['ray']['pushes_per_second'],
             'pushes/s'),
            (f'datagen_sequences_{sequences}_seconds', run['seconds'], 's'),
            ('datagen_57000_sequences_projected_minutes',
             57000 / sequences * run['seconds'] / 60, 'min')):
        print(json.dumps({'name': name, 'value': value, 'unit': unit}))


if __name__ == '__main__':
    main()
