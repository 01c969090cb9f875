"""The section "The hardware stack" of docs/RESULTS.md, from `make hardware`'s outputs (out/hardware).

Every number comes from those files: calibration.json (scripts/calibration_check.py),
rgbd_mask.json (scripts/rgbd_mask_check.py) and the trials.jsonl / results.json of the same
trials run four ways: the in-process fast path (`fast`), the node graph with the sim executing
its own pushes in arm mode (`ros-arm`, today's arm mode), push_ur driving the sim that plays
ur_robot_driver (`ros-ur`), and that with rgbd_mask on the sim's RGB-D camera (`ros-ur-rgbd`).
The section replaces the one between the markers in docs/RESULTS.md (results_doc.py keeps it
when it regenerates the rest).

    python scripts/hardware_doc.py [--dir out/hardware] [--doc docs/RESULTS.md]
"""
from __future__ import annotations

import json
import pathlib
import sys

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / 'ros_ws' / 'src' / 'push_planner'))
sys.path.insert(0, str(REPO / 'scripts'))
from doc_sections import markers, write_section  # noqa: E402
from push_planner.evaluation import failures, statistics  # noqa: E402
from push_planner.evaluation.journal import read_trials  # noqa: E402
from push_planner.evaluation.results_table import interval, signed_interval  # noqa: E402

BEGIN, END = markers('hardware')
RUNS = {'fast': 'in-process fast path (gantry pusher)',
        'ros-arm': 'node graph, the sim executing /push/command itself (arm mode)',
        'ros-ur': 'node graph, push_ur driving the sim as ur_robot_driver (arm)',
        'ros-ur-rgbd': 'node graph, push_ur + rgbd_mask on the sim as UR and RealSense (calibrated from its board)'}
PAIRS = (('ros-ur', 'ros-arm'), ('ros-ur-rgbd', 'ros-ur'), ('ros-ur-rgbd', 'fast'))


def run_rows(folder: pathlib.Path) -> tuple[dict, list] | None:
    if not (folder / 'results.json').exists():
        return None
    return json.loads((folder / 'results.json').read_text()), read_trials(folder)


def runs_table(runs: dict) -> list[str]:
    lines = ['| run | what plays the hardware | trials | acc [95 % Wilson] | stage-2 pushes | '
             'all pushes | failures by cause | wall time |', '|---|---|---|---|---|---|---|---|']
    for name, (res, rows) in runs.items():
        iv = res['overall']['intervals']
        causes = failures.cause_counts(r['cause'] for r in rows)
        text = ', '.join(f'{c} {n}' for c, n in causes.items() if n) or '-'
        lines.append(f"| `{name}` | {RUNS[name]} | {len(rows)} | {interval(iv['acc'], 'rate')} | "
                     f"{interval(iv['stage2_steps'], digits=1)} | {interval(iv['all_steps'], digits=1)} | "
                     f"{text} | {res['wall_time_s'] / 60:.0f} min |")
    return lines


def pairs_table(runs: dict) -> list[str]:
    lines = ['| a | b | paired trials | acc a - b | all pushes a - b | stage-2 pushes a - b | verdict on acc |',
             '|---|---|---|---|---|---|---|']
    for a, b in PAIRS:
        if a not in runs or b not in runs:
            continue
        pairs = statistics.match_trials(runs[a][1], runs[b][1])
        acc = statistics.paired([float(x['success']) for x, _ in pairs],
                                [float(y['success']) for _, y in pairs])
        pushes = statistics.paired([float(x['stage1_steps'] + x['stage2_steps']) for x, _ in pairs],
                                   [float(y['stage1_steps'] + y['stage2_steps']) for _, y in pairs])
        stage2 = statistics.paired([float(x['stage2_steps']) for x, _ in pairs],
                                   [float(y['stage2_steps']) for _, y in pairs])
        worse = statistics.verdict(acc, 'lower')
        text = ('a loses accuracy' if worse == statistics.CONFIRMED else
                'a gains accuracy' if worse == statistics.REFUTED else 'not distinguishable')
        lines.append(f'| `{a}` | `{b}` | {len(pairs)} | {signed_interval(acc)} | '
                     f'{signed_interval(pushes, digits=1)} | {signed_interval(stage2, digits=1)} | {text} |')
    return lines


def calibration_lines(cal: dict) -> list[str]:
    seeds = cal['seeds']
    worst = {k: max(s[k] for s in seeds) for k in ('orientation_error_deg', 'position_error_mm',
                                                   'workspace_median_mm', 'workspace_max_mm')}
    b = cal['board']
    lines = [f"**Calibration** (`scripts/calibration_check.py`; board {b['squares'][0]} x "
             f"{b['squares'][1]} squares of {b['square_length'] * 100:g} cm, {cal['frames']} depth "
             f"frames averaged, depth noise on), over camera seeds "
             f"{', '.join(str(s['seed']) for s in seeds)}: worst orientation error "
             f"{worst['orientation_error_deg']:.4f} deg (target 0.3), position {worst['position_error_mm']:.2f} mm "
             f"(target 5); workspace table points through the true camera and back through the "
             f"calibrated one: worst median {worst['workspace_median_mm']:.3f} mm, worst max "
             f"{worst['workspace_max_mm']:.3f} mm (targets {cal['targets_mm']['median']:g} / "
             f"{cal['targets_mm']['max']:g} mm).", '',
             '| camera seed | corners | reprojection RMS (px) | plane RMS (mm) | orientation (deg) | '
             'position (mm) | workspace median / max (mm) | board PnP alone: orientation (deg) / position (mm) |',
             '|---|---|---|---|---|---|---|---|']
    for s in seeds:
        lines.append(f"| {s['seed']} | {s['corners']} | {s['reprojection_rms_px']:.3f} | "
                     f"{s['plane_rms_m'] * 1000:.2f} | {s['orientation_error_deg']:.4f} | "
                     f"{s['position_error_mm']:.2f} | {s['workspace_median_mm']:.3f} / "
                     f"{s['workspace_max_mm']:.3f} | {s['pnp_orientation_error_deg']:.4f} / "
                     f"{s['pnp_position_error_mm']:.2f} |")
    return lines


def mask_lines(m: dict) -> list[str]:
    lines = [f"**Masks** (`scripts/rgbd_mask_check.py`; library `{m['objects']}`, "
             f"{m['trials_per_object']} random poses per object and camera seed "
             f"{', '.join(map(str, m['camera_seeds']))}, depth and colour noise on, the camera "
             f"calibrated from the board): IoU of rgbd_mask's segmenter against the sim's exact mask "
             f"(/sim/mask) median {m['median']:.3f}, 5th percentile {m['p5']:.3f}, min {m['min']:.3f} "
             f"over {m['n']} frames (targets {m['targets']['median']} / {m['targets']['p5']}); "
             f"frames without a mask {sum(m['refused'].values())} (its time per frame: make bench, "
             f"`rgbd_mask_frame_cpu_*`).", '',
             '| object | frames | IoU median | 5th percentile | min | height error median (mm) |',
             '|---|---|---|---|---|---|']
    for name, r in m['per_object'].items():
        h = '-' if r['height_error_mm_median'] is None else f"{r['height_error_mm_median']:+.1f}"
        lines.append(f"| {name} | {r['n']} | {r['median']:.3f} | {r['p5']:.3f} | {r['min']:.3f} | {h} |")
    return lines


def section(folder: pathlib.Path) -> str:
    runs = {name: got for name in RUNS if (got := run_rows(folder / name)) is not None}
    first = next(iter(runs.values()))[0] if runs else None
    lines = [BEGIN, '## The hardware stack: push_ur and rgbd_mask on the sim playing the hardware', '',
             'Generated by `make hardware` (scripts/hardware.sh, then scripts/hardware_doc.py). The sim '
             'plays Universal Robots\' driver (`interface:=ur`: FollowJointTrajectory, joint states, '
             'program and speed scaling) and a RealSense D435 (`camera:=rgbd`: colour, aligned depth '
             'with a D435\'s noise, its pose off the nominal one), so that push_ur and rgbd_mask run '
             'exactly as on hardware (docs/REAL_ROBOT.md).', '']
    if (folder / 'calibration.json').exists():
        lines += calibration_lines(json.loads((folder / 'calibration.json').read_text())) + ['']
    if (folder / 'rgbd_mask.json').exists():
        lines += mask_lines(json.loads((folder / 'rgbd_mask.json').read_text())) + ['']
    if runs:
        lines += [f"**Pushing** through the whole stack: the same trials (novel library, seed "
                  f"{first['seed']}, {first['trials_per_object']} per object, method `{first['method']}`, "
                  f'the goal region 5 cm / 10 deg) run four ways, success on the ground truth:', '',
                  *runs_table(runs), '',
                  'The sim runs a trajectory as fast as it can, which a loaded machine makes slower '
                  "than real time: the evaluator gives push_ur 120 s of `result_margin` and 15 s of "
                  "`server_timeout` (a robot's defaults are 5 s), so that no trial is lost to the "
                  "machine's speed. Wall times depend on that speed and on the other jobs it ran.", '',
                  'Paired on the same trials (95 % paired-bootstrap intervals; "not distinguishable": '
                  'the interval holds zero):', '', *pairs_table(runs), '']
    lines.append(END)
    return '\n'.join(lines) + '\n'


def main() -> int:
    return write_section('hardware', section, __doc__.split('\n\n')[0])


if __name__ == '__main__':
    raise SystemExit(main())
