"""The paper's evaluation metrics (sec. III) over plain per-trial records, judged on ground truth.

A `TrialRecord` holds the true object poses as (cx, cy, yaw): the footprint centroid (m, `table`)
and the yaw of the object's frame (rad). Success: the final centroid within 5 cm of the target
centroid and the final yaw within 10 deg of the target yaw (i.e. the true yaw change within 10 deg
of the asked change), whatever the planner believed. A symmetric object (`TrialRecord.symmetry`,
from its YAML: an order n or 'continuous') is scored modulo its symmetry: the yaw error is the
distance to the nearest of the n yaws that look like the target (360/n deg apart), and 0 for a
continuous one, whose orientation always counts as reached.

Both efforts count only the N2 executed stage-2 pushes in the numerator (the paper: stage-1 steps
are "not involved in calculations"). Two readings of the denominator:

- `path`: what the stage-2 pushes actually moved the object.
  rotation effort = N2 / (sum over stage-2 pushes of |wrap(yaw_after - yaw_before)| / 10 deg),
  translation effort = N2 / (sum over stage-2 pushes of |c_after - c_before| / 1 cm).
- `removed`: the error removed over the whole episode, from the pose when the goal was given
  (before stage 1) to the final pose.
  rotation effort = N2 / ((|e_yaw(initial)| - |e_yaw(final)|) / 10 deg),
  translation effort = N2 / ((|e_xy(initial)| - |e_xy(final)|) / 1 cm).

Which one the paper used: `removed`. Its minimum translation efforts are 0.15-0.22 steps/cm, i.e.
4.5-6.7 cm per stage-2 push; every push ends 2.5 cm beyond the first contact, so one push moves the
object by at most ~2.5 cm and the `path` reading can never go below ~0.4 steps/cm. The error left
at the start of stage 2 (stage 2 begins inside the goal region) is a few cm, which would make the
translation effort several steps/cm, not 0.56-0.73; only a denominator that includes the stage-1
translation fits. The means agree with it too: random initial and target poses give about 90 deg
of mean initial rotation error and about 20 cm of mean distance in a 0.4 m square, a ratio of ~2.2
(in 10 deg and 1 cm units), and the paper's mean efforts are in the ratio 1.19 / 0.56 = 2.1.

An effort statistic excludes (and counts) trials without stage-2 pushes and trials whose
denominator is under 1 deg (rotation) or 1 mm (translation), negative ones included. The `removed`
reading also excludes, per effort, the trials that did not ask for it: those that began inside the
goal region in that dimension (within 5 cm of the target centroid for the translation effort,
within 10 deg of its yaw for the rotation effort). Such a trial turns an object on the spot (or
only moves it) and removes a few millimetres (degrees) of the error it had, so its per-trial ratio
is tens of steps per unit and the mean becomes that of a handful of trials. `removed-all` keeps
them (the rule before); the per-method tables show both beside the paper's table, whose
translation efforts never exceed 3.0-6.9 steps/cm (std 0.47-1.02): compare `paper`'s rows.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from push_perception.transforms import wrap_angle
from push_planner.evaluation import statistics
from push_sim.objects import CONTINUOUS

STAGE2 = 2
POSITION_TOLERANCE = 0.05            # m, the paper's goal region
ORIENTATION_TOLERANCE_DEG = 10.0
ROTATION_UNIT = math.radians(10.0)   # rotation effort: steps per 10 deg
TRANSLATION_UNIT = 0.01              # translation effort: steps per 1 cm
MIN_ROTATION = math.radians(1.0)     # smaller denominators are excluded
MIN_TRANSLATION = 0.001
READINGS = ('removed', 'path', 'removed-all')
PRIMARY_READING = 'removed'

DEFINITIONS = {
    'rotation_effort': 'N2 / ((|yaw error at goal time| - |final yaw error|) / 10 deg); N2 = executed '
                       'stage-2 pushes; ground truth; stage-1 pushes not counted',
    'translation_effort': 'N2 / ((|centroid error at goal time| - |final centroid error|) / 1 cm); '
                          'N2 = executed stage-2 pushes; ground truth; stage-1 pushes not counted',
    'rotation_effort_path': 'N2 / (sum over stage-2 pushes of |true yaw change| / 10 deg)',
    'translation_effort_path': 'N2 / (sum over stage-2 pushes of |true centroid displacement| / 1 cm)',
    'excluded': 'trials with N2 = 0, or a denominator below 1 deg / 1 mm (negative included); '
                'removed reading: also, per effort, the trials that began inside the goal region in '
                'that dimension (5 cm, 10 deg); removed-all keeps those',
    'acc': 'fraction of trials whose final true pose is within 5 cm and 10 deg of the target',
}


@dataclass
class StepRecord:
    """One executed push: its stage and the true (cx, cy, yaw) before and after it."""

    stage: int
    before: tuple
    after: tuple
    planning_time: float | None = None    # s the planner spent choosing it (None: not measured)


@dataclass
class TrialRecord:
    """One trial: true poses (cx, cy, yaw) at goal time, asked for, and at the end, and its pushes."""

    initial: tuple
    target: tuple
    final: tuple
    steps: list = field(default_factory=list)
    symmetry: object = 1      # the object's rotational symmetry: an order n >= 1 or 'continuous'
    tolerance: tuple = (POSITION_TOLERANCE, ORIENTATION_TOLERANCE_DEG)   # goal region it is scored at (m, deg)


def yaw_error(dyaw: float, symmetry=1) -> float:
    """|yaw difference| (rad) modulo the symmetry: to the nearest equivalent yaw (0 if continuous)."""
    if symmetry == CONTINUOUS:
        return 0.0
    if isinstance(symmetry, bool) or not isinstance(symmetry, int) or symmetry < 1:
        raise ValueError(f"symmetry must be an order >= 1 or '{CONTINUOUS}', got {symmetry!r}")
    period = 2 * math.pi / symmetry
    e = math.fmod(abs(wrap_angle(dyaw)), period)
    return min(e, period - e)


def pose_errors(pose, target, symmetry=1) -> tuple[float, float]:
    """(centroid distance (m), yaw error (rad) modulo the symmetry) of a pose from the target."""
    return (math.hypot(pose[0] - target[0], pose[1] - target[1]),
            yaw_error(pose[2] - target[2], symmetry))


def succeeded(trial: TrialRecord, position_tolerance: float | None = None,
              orientation_tolerance_deg: float | None = None) -> bool:
    """Whether the final true pose is inside the goal region around the target (modulo symmetry);
    the region: the record's `tolerance` unless given."""
    pos, yaw = pose_errors(trial.final, trial.target, trial.symmetry)
    position_tolerance = trial.tolerance[0] if position_tolerance is None else position_tolerance
    orientation_tolerance_deg = trial.tolerance[1] if orientation_tolerance_deg is None else orientation_tolerance_deg
    return pos <= position_tolerance and yaw <= math.radians(orientation_tolerance_deg)


def stage2_steps(trial: TrialRecord) -> int:
    return sum(1 for s in trial.steps if s.stage == STAGE2)


def all_steps(trial: TrialRecord) -> int:
    """Executed pushes of both stages."""
    return len(trial.steps)


def stage2_path(trial: TrialRecord) -> tuple[float, float]:
    """(rotation (rad), translation (m)) travelled during the stage-2 pushes."""
    rot = sum(abs(wrap_angle(s.after[2] - s.before[2])) for s in trial.steps if s.stage == STAGE2)
    trans = sum(math.hypot(s.after[0] - s.before[0], s.after[1] - s.before[1])
                for s in trial.steps if s.stage == STAGE2)
    return rot, trans


def error_removed(trial: TrialRecord) -> tuple[float, float]:
    """(rotation (rad), translation (m)) error removed from goal time to the end (may be < 0)."""
    pos0, yaw0 = pose_errors(trial.initial, trial.target, trial.symmetry)
    pos1, yaw1 = pose_errors(trial.final, trial.target, trial.symmetry)
    return yaw0 - yaw1, pos0 - pos1


def asked(trial: TrialRecord) -> tuple[bool, bool]:
    """(rotation, translation): whether the trial began outside its goal region in that dimension."""
    pos0, yaw0 = pose_errors(trial.initial, trial.target, trial.symmetry)
    return yaw0 > math.radians(trial.tolerance[1]), pos0 > trial.tolerance[0]


def efforts(trial: TrialRecord, reading: str) -> tuple[float | None, float | None]:
    """(rotation effort (steps / 10 deg), translation effort (steps / cm)); None where excluded."""
    if reading not in READINGS:
        raise ValueError(f'reading must be one of {READINGS}, got {reading!r}')
    n = stage2_steps(trial)
    if n == 0:
        return None, None
    rot, trans = stage2_path(trial) if reading == 'path' else error_removed(trial)
    asked_rot, asked_trans = asked(trial) if reading == 'removed' else (True, True)
    return (n / (rot / ROTATION_UNIT) if asked_rot and rot >= MIN_ROTATION else None,
            n / (trans / TRANSLATION_UNIT) if asked_trans and trans >= MIN_TRANSLATION else None)


def stats(values) -> dict:
    """mean, std (population), max, min and n of the values (NaN for an empty list)."""
    v = np.asarray([x for x in values if x is not None], float)
    if len(v) == 0:
        return {'mean': float('nan'), 'std': float('nan'), 'max': float('nan'),
                'min': float('nan'), 'n': 0}
    return {'mean': float(v.mean()), 'std': float(v.std()), 'max': float(v.max()),
            'min': float(v.min()), 'n': int(len(v))}


def effort_summary(trials: list, reading: str) -> dict:
    """Both efforts' statistics under one reading, with the excluded counts."""
    pairs = [efforts(t, reading) for t in trials]
    with_stage2 = [t for t in trials if stage2_steps(t) > 0]
    no_stage2 = len(trials) - len(with_stage2)
    out = {}
    for i, name in enumerate(('rotation_effort', 'translation_effort')):
        values = [p[i] for p in pairs]
        not_asked = sum(1 for t in with_stage2 if not asked(t)[i]) if reading == 'removed' else 0
        out[name] = stats(values)
        out[name]['excluded_no_stage2'] = no_stage2
        out[name]['excluded_not_asked'] = not_asked
        out[name]['excluded_small_denominator'] = (sum(1 for v in values if v is None) - no_stage2
                                                   - not_asked)
    return out


def success_curve(trials: list, max_steps: int = 26) -> list[float]:
    """Fraction of trials that succeeded with at most k stage-2 pushes, k = 0..max_steps."""
    if not trials:
        return [float('nan')] * (max_steps + 1)
    done = [stage2_steps(t) for t in trials if succeeded(t)]
    return [sum(1 for n in done if n <= k) / len(trials) for k in range(max_steps + 1)]


def planning_time_stats(trials: list) -> dict:
    """Per-decision planning time (ms) of the executed pushes, per stage: mean, median, p95, max."""
    out = {}
    for stage, name in ((1, 'stage1'), (STAGE2, 'stage2')):
        t = np.asarray([s.planning_time for tr in trials for s in tr.steps
                        if s.stage == stage and s.planning_time is not None], float) * 1000
        out[name] = ({'mean': float(t.mean()), 'median': float(np.median(t)),
                      'p95': float(np.percentile(t, 95)), 'max': float(t.max()), 'n': int(len(t))}
                     if len(t) else {'n': 0})
    return out


def intervals(trials: list) -> dict:
    """95 % intervals: acc (Wilson), stage-2 pushes, all pushes and both efforts under both
    readings (bootstrap)."""
    out = {'acc': statistics.wilson(sum(1 for t in trials if succeeded(t)), len(trials)),
           'stage2_steps': statistics.bootstrap_mean([stage2_steps(t) for t in trials]),
           'all_steps': statistics.bootstrap_mean([all_steps(t) for t in trials])}
    for reading in READINGS:
        pairs = [efforts(t, reading) for t in trials]
        out[reading] = {name: statistics.bootstrap_mean([p[i] for p in pairs])
                        for i, name in enumerate(('rotation_effort', 'translation_effort'))}
    return out


def object_summary(trials: list, max_steps: int = 26) -> dict:
    """Everything results.json reports for one object (docs/INTERFACES.md keys first)."""
    readings = {r: effort_summary(trials, r) for r in READINGS}
    return {'trials': len(trials),
            'acc': sum(1 for t in trials if succeeded(t)) / len(trials) if trials else float('nan'),
            'intervals': intervals(trials),
            **readings[PRIMARY_READING],
            'stage2_steps': stats([stage2_steps(t) for t in trials]),
            'effort_readings': readings,
            'success_vs_stage2_steps': success_curve(trials, max_steps),
            'planning_time_ms': planning_time_stats(trials)}
