"""Offline metrics of the trained models against simple baselines; writes metrics.json and .md.

`model_metrics --models-dir models --heldout data/heldout --novel data/novel`

Definitions (all on dataset steps; nothing is simulated):
(a) FDE on held-out steps of training objects: MAE and RMSE of dx, dy (mm) and dyaw (deg) of
    - the FDE (with the true PCOM as input, as in training);
    - `mean`: always the training-set mean delta in the FDE's frame (its stored output mean;
      for a push-frame FDE turned with each push, `FDE.mean_prediction`);
    - `rigid`: the object moves rigidly with the pusher after first contact, without turning:
      u = (end - start) / |end - start|, d = max(0, (end - contact) . u + r) u with r = 0.005 m
      the pusher radius (the pusher centre touches r behind the contact point on a face normal to
      u) and the dataset's contact point; dyaw = 0.
(b) PPE on novel objects: mean |PCOM estimate - true PCOM| (mm) after push t = 1..8 vs the
    baseline PCOM = VCOM (after the push); its own sigma against those errors
    (`ppe.spread_calibration`: coverage of 1 and 2 sigma, NLL vs the best constant sigma).
(c) CAP on held-out steps: mean NLL (-log density over the action relative to the VCOM, in cm^4)
    vs a uniform density over the box spanned per coordinate by the evaluated steps' own actions
    relative to the VCOM (min..max: the most favourable box for the uniform).
    Best-of-N: per step, N candidates from CAP (given crop, crop_next as the goal, true PCOM) and
    N from the same uniform box; each keeps the candidates whose start lies outside the crop's
    contour and whose segment touches it (`first_contacts` on the contour of the crop); the FDE
    predicts each one's change, and the candidate whose prediction is closest (costs.change_cost:
    squared metres, DEG_PER_CM degrees of turn weighing as 1 cm) to the dataset's true delta is
    chosen. Reported: the FDE-predicted error of the chosen candidate, the root of that cost in mm
    (how the planner scores it; an optimistic proxy, the FDE judges itself),
    and, more honestly, the distance of the chosen action to the dataset's true action
    ((|start - start*| + |end - end*|) / 2, mm), each with the fraction of steps where CAP's choice
    beats the uniform's. A step where no candidate touches counts as a loss for that sampler.
"""
from __future__ import annotations

import argparse
import json
import pathlib

import numpy as np
import torch

from push_perception.contract import PUSHER_RADIUS
from push_perception.dataset_schema import CROP_RESOLUTION, CROP_SIZE
from push_planner.models.cap import CAP, dataset_targets, encode_steps, load_cap, uniform_nll
from push_planner.models.fde import FDE, dataset_features, delta_errors, load_fde
from push_planner.models.ppe import errors_by_step, load_ppe, spread_calibration
from push_planner.planning.costs import change_cost
from push_planner.training.dataset import PushDataset
_CAMERA_HEIGHT = 1.5


def crop_camera(center_xy):
    """A virtual camera whose 64 x 64 image is the table crop centred at center_xy."""
    from push_perception.contract import PLANE_HEIGHT
    from push_perception.geometry import CameraModel
    f = _CAMERA_HEIGHT / CROP_RESOLUTION
    c = (CROP_SIZE - 1) / 2
    plane = PLANE_HEIGHT
    return CameraModel([[f, 0, c], [0, f, c], [0, 0, 1]], CROP_SIZE, CROP_SIZE,
                       [center_xy[0], center_xy[1], plane + _CAMERA_HEIGHT], [1, 0, 0, 0], plane)


def rigid_deltas(action: np.ndarray, contact: np.ndarray) -> np.ndarray:
    """(K, 3) the `rigid` baseline of (a): pusher travel after contact along u, no rotation."""
    start, end = action[:, :2], action[:, 2:]
    u = end - start
    u /= np.maximum(np.linalg.norm(u, axis=1, keepdims=True), 1e-12)
    travel = np.maximum(0.0, ((end - contact) * u).sum(1) + PUSHER_RADIUS)
    return np.c_[travel[:, None] * u, np.zeros(len(u))]


def fde_metrics(fde: FDE, ds: PushDataset) -> dict:
    steps = ds.steps()
    s, t = steps[:, 0], steps[:, 1]
    true = ds['delta'][s, t]
    features = torch.as_tensor(dataset_features(ds, steps, fde.shape_samples))
    with torch.no_grad():
        pred = fde(features).numpy()
        mean = fde.mean_prediction(features).numpy()
    return {'steps': len(steps), 'fde': delta_errors(pred, true), 'mean': delta_errors(mean, true),
            'rigid': delta_errors(rigid_deltas(ds['action'][s, t], ds['contact'][s, t]), true)}


def _choose(fde: FDE, rel: np.ndarray, vcom, pcom, area, contour, normals, delta) -> tuple:
    """(index of the chosen candidate or -1, its FDE-predicted error in mm) among rel (N, 4)."""
    from push_perception.geometry import first_contacts
    from push_planner.planning.stage2 import predict_changes
    absolute = rel + np.tile(vcom, 2)
    hit = first_contacts(contour, normals, absolute[:, :2], absolute[:, 2:])
    ok = np.flatnonzero(hit.touch & ~hit.start_overlaps)
    if len(ok) == 0:
        return -1, np.inf
    err = change_cost(predict_changes(fde, absolute[ok, 2:], hit.point[ok], hit.normal[ok], vcom, pcom, area),
                      delta)
    best = int(np.argmin(err))
    return int(ok[best]), 1000.0 * float(np.sqrt(err[best]))


def _summary(results: np.ndarray) -> dict:
    """Means over steps of (FDE-predicted error, action distance mm) rows; inf rows: no touch."""
    touched = np.isfinite(results[:, 0])
    mean = (lambda x: float(x.mean()) if len(x) else None)
    return {'fde_error': mean(results[touched, 0]),
            'action_distance_mm': mean(results[touched, 1]),
            'no_touch_frac': float(np.mean(~touched)) if len(results) else None}


def best_of_n(cap: CAP, fde: FDE, ds: PushDataset, steps, features, pcom_rel, box,
              samples: int, seed: int) -> dict:
    """The best-of-N comparison of the module docstring over dataset steps (K, 2)."""
    from push_perception.geometry import mask_state
    rng = np.random.default_rng(seed)
    gen = torch.Generator().manual_seed(seed)
    results = {'cap': [], 'uniform': []}
    for i, (s, t) in enumerate(steps):
        vcom = ds['vcom'][s, t]
        state = mask_state(ds.crops('crop', s, t).astype(np.uint8) * 255, crop_camera(vcom))
        if not state.valid:
            continue
        candidates = {
            'cap': cap.sample_from_features(features[0][i:i + 1], features[1][i:i + 1],
                                            torch.as_tensor(pcom_rel[i:i + 1]), samples, gen),
            'uniform': rng.uniform(box[0], box[1], (samples, 4))}
        true_rel = ds['action'][s, t] - np.tile(vcom, 2)
        for name, rel in candidates.items():
            k, err = _choose(fde, rel, vcom, ds['pcom'][s, t], ds['area'][s, t], state.contour,
                             state.normals, ds['delta'][s, t])
            if k < 0:
                results[name].append((np.inf, np.inf))
                continue
            diff = rel[k] - true_rel
            results[name].append((err, 500.0 * (np.hypot(*diff[:2]) + np.hypot(*diff[2:]))))
    cap_r, uni_r = (np.array(results[n]).reshape(-1, 2) for n in ('cap', 'uniform'))
    wins = (lambda col: float(np.mean(cap_r[:, col] < uni_r[:, col])) if len(cap_r) else None)
    return {'steps': len(cap_r), 'samples': samples, 'cap': _summary(cap_r),
            'uniform': _summary(uni_r), 'cap_wins_fde_error': wins(0),
            'cap_wins_action_distance': wins(1)}


def cap_metrics(cap: CAP, fde: FDE, ds: PushDataset, samples: int, max_steps: int,
                seed: int) -> dict:
    """Mean NLL of CAP vs the uniform box density, and best_of_n on up to max_steps steps."""
    steps = ds.steps()
    features = encode_steps(cap.encode, ds, steps)
    pcom_rel, action_rel = dataset_targets(ds, steps)
    with torch.no_grad():
        nll = CAP.nll(cap.mixture(*features, torch.as_tensor(pcom_rel)),
                      torch.as_tensor(action_rel)).numpy()
    box = action_rel.min(0), action_rel.max(0)
    pick = np.sort(np.random.default_rng(seed).permutation(len(steps))[:max_steps])
    return {'steps': len(steps), 'nll': float(nll.mean()),
            'uniform_nll': uniform_nll(action_rel, *box),
            'action_box_m': [box[0].tolist(), box[1].tolist()],
            'best_of_n': best_of_n(cap, fde, ds, steps[pick], [f[pick] for f in features],
                                   pcom_rel[pick], box, samples, seed)}


def _fmt(x, digits=2) -> str:
    return '-' if x is None else f'{x:.{digits}f}'


def markdown(metrics: dict) -> str:
    """A Markdown snippet of metrics.json for the model card."""
    f = metrics['fde']
    lines = [f'### FDE on held-out steps ({f["steps"]})', '',
             '| predictor | MAE dx mm | MAE dy mm | MAE dyaw deg | RMSE dx mm | RMSE dy mm '
             '| RMSE dyaw deg |',
             '|---|---|---|---|---|---|---|']
    for name in ('fde', 'mean', 'rigid'):
        e = f[name]
        lines.append(f'| {name} | ' + ' | '.join(_fmt(e[f'{k}_{c}']) for k in ('mae', 'rmse')
                                                 for c in ('dx_mm', 'dy_mm', 'dyaw_deg')) + ' |')
    p = metrics['ppe']
    lines += ['', '### PPE on novel objects: mean PCOM error (mm) after push t', '',
              '| t | ' + ' | '.join(str(t + 1) for t in range(8)) + ' |', '|---' * 9 + '|',
              '| PPE | ' + ' | '.join(_fmt(x, 1) for x in p['ppe_pcom_error_mm']) + ' |',
              '| PCOM = VCOM | ' + ' | '.join(_fmt(x, 1) for x in p['vcom_pcom_error_mm']) + ' |',
              '| sequences | ' + ' | '.join(str(x) for x in p['count']) + ' |']
    if 'spread' in p:
        u = p['spread']
        lines += ['', f'The PPE\'s own sigma on the same steps ({u["steps"]}): the error lies within '
                  f'1 sigma in {_fmt(u["within_1_sigma"])} of the steps and within 2 sigma in '
                  f'{_fmt(u["within_2_sigma"])} (0.39 and 0.86 if calibrated); NLL {_fmt(u["nll"])} '
                  f'against {_fmt(u["nll_constant_sigma"])} for the best constant sigma on these errors.', '',
                  '| t | ' + ' | '.join(str(t + 1) for t in range(8)) + ' |', '|---' * 9 + '|',
                  '| mean sigma mm | ' + ' | '.join(_fmt(x, 1) for x in u['sigma_mm']) + ' |',
                  '| RMS error per axis mm | ' + ' | '.join(_fmt(x, 1) for x in u['rms_error_per_axis_mm']) + ' |']
    c = metrics['cap']
    b = c['best_of_n']
    lines += ['', f'### CAP on held-out steps ({c["steps"]})', '',
              f'Mean NLL (cm^4 density): CAP {_fmt(c["nll"])}, uniform over the action box '
              f'{_fmt(c["uniform_nll"])}.', '',
              f'Best of {b["samples"]} candidates over {b["steps"]} steps:', '',
              '| sampler | FDE-predicted error mm | action distance mm | no touch |',
              '|---|---|---|---|']
    for name in ('cap', 'uniform'):
        r = b[name]
        lines.append(f'| {name} | {_fmt(r["fde_error"], 2)} | '
                     f'{_fmt(r["action_distance_mm"], 1)} | {_fmt(r["no_touch_frac"])} |')
    lines += ['',
              f'CAP beats uniform on FDE-predicted error in {_fmt(b["cap_wins_fde_error"])} of '
              f'steps and on action distance in {_fmt(b["cap_wins_action_distance"])}.']
    return '\n'.join(lines) + '\n'


def compute(models_dir, heldout_dir, novel_dir, max_sequences: int = 0, samples: int = 100,
            max_cap_steps: int = 500, seed: int = 0) -> dict:
    models = pathlib.Path(models_dir)
    fde, ppe, cap = (load_fde(models / 'fde.pt'), load_ppe(models / 'ppe.pt'),
                     load_cap(models / 'cap.pt'))
    heldout = PushDataset.load(heldout_dir, max_sequences or None)
    novel = PushDataset.load(novel_dir, max_sequences or None)
    return {'definitions': __doc__, 'fde': fde_metrics(fde, heldout),
            'ppe': {**errors_by_step(ppe, novel), 'spread': spread_calibration(ppe, novel)},
            'cap': cap_metrics(cap, fde, heldout, samples, max_cap_steps, seed)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--models-dir', default='models')
    parser.add_argument('--heldout', required=True, help='dataset of training objects, unseen')
    parser.add_argument('--novel', required=True, help='dataset of novel objects')
    parser.add_argument('--max-sequences', type=int, default=0, help='0: all')
    parser.add_argument('--samples', type=int, default=100, help='candidates per sampler')
    parser.add_argument('--max-cap-steps', type=int, default=500)
    parser.add_argument('--seed', type=int, default=0)
    args = parser.parse_args(argv)
    torch.manual_seed(args.seed)
    metrics = compute(args.models_dir, args.heldout, args.novel, args.max_sequences, args.samples,
                      args.max_cap_steps, args.seed)
    out = pathlib.Path(args.models_dir)
    (out / 'metrics.json').write_text(json.dumps(metrics, indent=2))
    (out / 'metrics.md').write_text(markdown(metrics))
    print(markdown(metrics))


if __name__ == '__main__':
    main()
