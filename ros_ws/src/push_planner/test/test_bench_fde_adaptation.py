"""bench_fde_adaptation: fine-tuning learns what can be learnt (a turn the FDE misses by a constant
on every push of an object), and the benchmark reports every object and step count."""
import json
import math

import numpy as np
import torch

from push_planner.bench import bench_fde_adaptation as bench
from push_planner.models.fde import load_fde
from push_sim.objects import library_path, load_objects
from push_sim.world import PushWorld


def test_a_turn_missed_by_a_constant_is_learnt_from_the_first_poses():
    fde = load_fde('models/fde.pt')
    world = PushWorld('fast')
    try:
        spec = load_objects(library_path('validation'))[0]
        samples = bench.pose_samples(spec, 4, 8, np.random.default_rng(0), world)
    finally:
        world.close()
    assert len(samples) == 4
    with torch.no_grad():       # the object turns 5 deg more than the FDE predicts, on every push
        shifted = [(f, fde(torch.from_numpy(f)).double().numpy() + [0.0, 0.0, math.radians(5.0)])
                   for f, _ in samples]
    r = bench.object_errors(fde, shifted, [100], 3e-3)
    assert abs(bench.rms(r['test'][0]) - 5.0) < 1e-3       # the FDE as shipped misses it by 5 deg
    assert bench.rms(r['test'][100]) < 2.5     # learnt on the first two poses, holds on the others
    assert bench.rms(r['fit'][100]) < 2.5


def test_it_reports_every_object_and_step_count_and_fits_its_own_half(capsys):
    assert bench.main(['--poses', '2', '--pushes', '4', '--steps', '1,50']) == 0
    rows = {r['name']: r['value'] for r in map(json.loads, capsys.readouterr().out.splitlines())}
    for spec in load_objects(library_path('validation')):
        for part in ('test', 'fit'):
            assert {f'fde_turn_rms_error_{part}_after_{k}_steps/{spec.name}' for k in (0, 1, 50)} <= set(rows)
    assert rows['fde_turn_rms_error_fit_after_50_steps'] < rows['fde_turn_rms_error_fit_after_0_steps']
    assert rows['fde_adaptation_pushes_per_object'] == 4
