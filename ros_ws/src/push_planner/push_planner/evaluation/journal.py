"""trials.partial.jsonl: every finished trial of a running evaluation, appended by the driver as it
arrives, so that a stopped run (or a lost worker) loses none, and a re-run with the same settings
resumes with the trials still missing, on either backend. Removed once trials.jsonl is written.

Line 1 is {"settings": {...}}; each further line is a trials.jsonl record (evaluate.trial_json).
"""
from __future__ import annotations

import json
import math
import pathlib

from push_planner.evaluation.metrics import StepRecord, TrialRecord
from push_planner.evaluation.trials import TrialResult
from push_planner.planning.causes import CAUSE_OTHER
from push_planner.planning.goal import Goal

NAME = 'trials.partial.jsonl'


def trial_key(line_or_trial) -> tuple:
    """(object, trial index, seed) of a trials.jsonl line or a TrialSpec."""
    if isinstance(line_or_trial, dict):
        return line_or_trial['object'], line_or_trial['trial'], line_or_trial['seed']
    return line_or_trial.object_name, line_or_trial.index, line_or_trial.seed


def read_trials(folder) -> list[dict]:
    """The records of `folder`/trials.jsonl, one per trial, in file order."""
    text = (pathlib.Path(folder) / 'trials.jsonl').read_text()
    return [json.loads(line) for line in text.splitlines() if line]


def _pose(values) -> tuple:
    return tuple(math.nan if v is None else float(v) for v in values)


def result_from_json(line: dict) -> TrialResult:
    """The TrialResult a trials.jsonl line was written from (NaN written as null comes back NaN)."""
    steps = [StepRecord(s['stage'], _pose(s['before']), _pose(s['after']), s.get('planning_time'))
             for s in line['steps']]
    record = TrialRecord(_pose(line['initial']), _pose(line['target']), _pose(line['final']), steps,
                         line['symmetry'])
    pcom = line['pcom_error_mm']
    return TrialResult(record, Goal(**line['goal']), line['planner_succeeded'], line['reason'],
                       line['seconds'], None if pcom is None else pcom / 1000,
                       cause=line.get('planner_cause', CAUSE_OTHER), final_tilt_deg=line.get('final_tilt_deg'))


class TrialJournal:
    """The journal of one method's run in `folder` under `settings` (those that change results)."""

    def __init__(self, folder, settings: dict):
        self.path = pathlib.Path(folder) / NAME
        self.settings = json.loads(json.dumps(settings))

    def load(self) -> dict[tuple, dict]:
        """{trial_key: line} of the trials already finished under the same settings; a journal of
        other settings is set aside (renamed *.stale) and nothing is resumed."""
        if not self.path.exists():
            return {}
        lines = self.path.read_text().splitlines()
        try:
            head = json.loads(lines[0]) if lines else {}
            records = [json.loads(line) for line in lines[1:]]
        except json.JSONDecodeError:          # a line cut by a crash: keep the whole ones
            records = []
            for line in lines[1:]:
                try:
                    records.append(json.loads(line))
                except json.JSONDecodeError:
                    break
        if head.get('settings') != self.settings:
            self.path.rename(self.path.with_suffix('.stale'))
            return {}
        return {trial_key(r): r for r in records}

    def append(self, line: dict, dumps=json.dumps) -> None:
        """One finished trial, flushed to disk at once."""
        new = not self.path.exists()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with open(self.path, 'a') as f:
            if new:
                f.write(json.dumps({'settings': self.settings}) + '\n')
            f.write(dumps(line) + '\n')

    def remove(self) -> None:
        self.path.unlink(missing_ok=True)
