"""Evaluation trials: seeded initial and target poses, and the node-graph runner (`--via-ros`).

Trial i of object k is drawn from its own seed `trial_seed(seed, k, i)`, so every method sees the
same initial pose, target pose and PCOM. Both poses put the footprint centroid uniformly in the
object workspace |x|, |y| <= 0.25 m shrunk by the footprint's radius about its centroid (the whole
object stays inside), with a uniform yaw; a target whose goal region (modulo the object's
symmetry) already holds the initial pose is drawn again. The planner's goal (ARCHITECTURE.md) is
the target centroid and the target yaw minus the true yaw when the goal is sent.

`RosTrialRunner` runs trials through the real node graph: sim, perception, PPE and planner as
subprocesses on their own ROS domain; per trial it resets the world, sends /push/goal as a user
would (absolute: the yaw of /push/object_pose, the planner's tracked pose, plus the turn asked
for), follows /push/status to the end, and reads the truth from /sim/ground_truth. Its `Hardware`
says what plays the robot and the camera: the sim executing /push/command itself (fast or arm
mode), or push_ur driving the sim that serves ur_robot_driver's interfaces (`robot='ur'`: resets
go through push_ur's /push_ur/reset, the truth after a push is asked by the stamp of the mask
after it); with `camera='rgbd'` the sim renders colour and depth, the runner calibrates from its
board first (push_perception calibrate), hides the board, and rgbd_mask makes the masks.
"""
from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass

import numpy as np
import yaml

from push_perception.contract import OBJECT_WORKSPACE
from push_perception.ros_io import stamp_ns
from push_perception.transforms import wrap_angle
from push_planner.evaluation.metrics import (ORIENTATION_TOLERANCE_DEG, POSITION_TOLERANCE, StepRecord,
                                             TrialRecord, pose_errors)
from push_planner.nodes.bringup import stop_group
from push_planner.nodes.graph_client import GraphClient, graph_env
from push_planner.nodes.stop_with_parent import guarded
from push_planner.planning.causes import CAUSE_NONE
from push_planner.planning.goal import Goal
from push_sim.objects import ObjectSpec, sample_pcom

SEED_STRIDE = 1_000_003
MAX_TARGET_DRAWS = 100
FOREIGN_GRAPH_WAIT = 2.0   # s the node-graph runner looks for nodes already on its domain ...
FOREIGN_GRAPH_LEAVE = 15.0  # ... and, if it finds some, waits for them to leave


@dataclass(frozen=True)
class Hardware:
    """What plays the robot and the camera in a node-graph run."""

    robot: str = 'sim'          # sim: the sim executes /push/command; ur: push_ur drives it
    camera: str = 'mask'        # mask: the sim's masks; rgbd: rgbd_mask on its colour and depth
    sim_mode: str = 'fast'      # the sim's physics with robot sim (ur always runs the arm)

    def __post_init__(self):
        if self.robot not in ('sim', 'ur') or self.camera not in ('mask', 'rgbd') \
                or self.sim_mode not in ('fast', 'arm'):
            raise ValueError(f'unknown hardware {self}')
        if self.camera == 'rgbd' and self.robot != 'ur':
            raise ValueError("camera 'rgbd' needs robot 'ur'")

    @property
    def label(self) -> str:
        """'ros' (the sim in fast mode), 'ros-arm', 'ros-ur' or 'ros-ur-rgbd'."""
        if self.robot == 'ur':
            return 'ros-ur' + ('-rgbd' if self.camera == 'rgbd' else '')
        return 'ros' if self.sim_mode == 'fast' else 'ros-arm'


@dataclass(frozen=True)
class TrialSpec:
    """One trial: the object, the initial pose of its frame, the target (cx, cy, yaw), the PCOM."""

    object_index: int
    object_name: str
    index: int
    seed: int
    initial: tuple          # (x, y, yaw) of the object's own frame in `table`
    target: tuple           # (cx, cy, yaw): footprint centroid and yaw of the frame
    pcom_offset: tuple      # (dx, dy) from the centroid, object frame


def trial_seed(seed: int, object_index: int, trial_index: int) -> int:
    """The seed of trial i of object k (distinct per (k, i) for k, i < 1e6, stable across runs)."""
    return int(np.random.SeedSequence([seed, object_index * SEED_STRIDE + trial_index])
               .generate_state(1)[0])


def footprint_radius(spec: ObjectSpec) -> float:
    """Largest distance from the footprint's centroid to its boundary (m)."""
    return float(np.linalg.norm(spec.footprint() - spec.centroid(), axis=1).max())


def rotate(xy, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * xy[0] - s * xy[1], s * xy[0] + c * xy[1]])


def centroid_pose(spec: ObjectSpec, frame_pose) -> tuple:
    """(cx, cy, yaw) of the footprint centroid for a pose (x, y, yaw) of the object's frame."""
    c = np.asarray(frame_pose[:2], float) + rotate(spec.centroid(), frame_pose[2])
    return float(c[0]), float(c[1]), float(frame_pose[2])


def frame_pose(spec: ObjectSpec, centroid_pose_) -> tuple:
    """(x, y, yaw) of the object's frame whose footprint centroid is at (cx, cy) with that yaw."""
    p = np.asarray(centroid_pose_[:2], float) - rotate(spec.centroid(), centroid_pose_[2])
    return float(p[0]), float(p[1]), float(centroid_pose_[2])


def sample_trial(spec: ObjectSpec, object_index: int, trial_index: int, seed: int,
                 workspace: float = OBJECT_WORKSPACE) -> TrialSpec:
    """The trial's poses and PCOM, drawn from trial_seed(seed, object_index, trial_index)."""
    s = trial_seed(seed, object_index, trial_index)
    rng = np.random.default_rng(s)
    limit = workspace - footprint_radius(spec)
    if limit <= 0:
        raise ValueError(f"object '{spec.name}' does not fit the workspace |x|, |y| <= {workspace} m")

    def draw():
        return (*rng.uniform(-limit, limit, 2), rng.uniform(-math.pi, math.pi))

    start = draw()
    for _ in range(MAX_TARGET_DRAWS):
        target = draw()
        pos, yaw = pose_errors(start, target, spec.symmetry)
        if pos > POSITION_TOLERANCE or yaw > math.radians(ORIENTATION_TOLERANCE_DEG):
            break
    offset = spec.pcom_offset()
    offset = sample_pcom(spec, rng) if offset is None else offset
    return TrialSpec(object_index, spec.name, trial_index, s, frame_pose(spec, start),
                     tuple(float(v) for v in target), (float(offset[0]), float(offset[1])))


def make_trials(specs: list, trials: int, seed: int) -> list[TrialSpec]:
    """trials per object, object by object."""
    return [sample_trial(spec, k, i, seed) for k, spec in enumerate(specs) for i in range(trials)]


def planner_goal(trial: TrialSpec, true_yaw: float) -> Goal:
    """The planner's goal: the target centroid, and the target yaw relative to the yaw now."""
    return Goal(trial.target[0], trial.target[1], wrap_angle(trial.target[2] - true_yaw))


@dataclass
class TrialResult:
    """What a runner returns: the metric record and what the planner reported."""

    record: TrialRecord
    goal: Goal
    planner_succeeded: bool
    reason: str
    seconds: float
    pcom_error: float | None = None     # mean |PCOM planned with - true PCOM| over decisions (m):
                                        # the PPE estimate, or full's PCOM fit of it
    messages: list | None = None        # the episode as serialized messages (evaluate --record)
    cause: int = CAUSE_NONE             # the planner's causes.CAUSE_* (PlannerStatus.cause)
    final_tilt_deg: float | None = None  # fast path: the object's tilt from upright at the end


class RosTrialRunner:
    """Runs trials through the node graph on an isolated ROS domain (see the module docstring)."""

    NODES = {'sim': 'push_sim.sim_node', 'driver': 'push_ur.driver_node',
             'rgbd_mask': 'push_perception.rgbd_mask_node',
             'perception': 'push_perception.perception_node',
             'ppe': 'push_planner.nodes.ppe_node', 'planner': 'push_planner.nodes.planner_node'}

    def __init__(self, specs: list, domain_id: int, models_dir, planner_params: dict,
                 use_ppe: bool = True, trial_timeout: float = 300.0, start_timeout: float = 90.0,
                 hardware: Hardware = Hardware()):
        from push_msgs.msg import ObjectState, PlannerStatus, PushResult
        from push_msgs.srv import ResetEpisode
        self._msgs = {'PlannerStatus': PlannerStatus, 'PushResult': PushResult, 'ResetEpisode': ResetEpisode}
        self.specs = {s.name: s for s in specs}
        self.hardware = hardware
        self.trial_timeout = trial_timeout
        self._tmp = tempfile.TemporaryDirectory(prefix='trials_')
        self._procs: dict[str, subprocess.Popen] = {}
        self._env = graph_env(domain_id, PUSH_MODELS_DIR=str(models_dir),
                              OMP_NUM_THREADS='1')   # one torch thread, as the fast path: the same floats
        self._logs: dict[str, object] = {}      # node name -> its output file (a pipe would fill up)
        self.client = GraphClient(domain_id, 'evaluator', check=self._check_nodes,
                                  reset_service='/push_ur/reset' if hardware.robot == 'ur' else '/sim/reset')
        self.node = self.client.node
        self._state_stamps = []
        self.node.create_subscription(ObjectState, '/push/object_state',
                                      lambda m: self._state_stamps.append(m.header.stamp), 10)
        try:
            self._refuse_foreign_graph(domain_id)
            self._start_nodes(planner_params, use_ppe, start_timeout)
            self._wait_ready(use_ppe, start_timeout)
        except Exception:
            self.close()
            raise

    # ---- processes ----------------------------------------------------------------------
    def _refuse_foreign_graph(self, domain_id: int) -> None:
        """RuntimeError if a driver or planner already runs on this domain (e.g. the nodes of an
        earlier run that was killed): its pushes and statuses would mix with this run's."""
        topics = ('/push/status', '/push/result', '/push/mask')

        def found():
            return [t for t in topics if self.node.count_publishers(t)]
        if self._spin_until(found, FOREIGN_GRAPH_WAIT):       # a graph stopped just now leaves soon
            self._spin_until(lambda: not found(), FOREIGN_GRAPH_LEAVE)
        if found():
            raise RuntimeError(f'ROS domain {domain_id} already has publishers of {", ".join(found())}: '
                               'another node graph runs there (stop it, or choose another --domain-id)')

    def _node_params(self, planner_params: dict) -> dict:
        """{node: parameters} of the graph for this runner's hardware, in start order."""
        hw = self.hardware
        if hw.robot == 'ur':
            sim = {'interface': 'ur', 'mode': 'arm', 'mask_rate': 5.0}
            if hw.camera == 'rgbd':
                sim['camera'] = 'rgbd'
        else:
            sim = {'mode': hw.sim_mode, 'push_speed': 0.0, 'mask_rate': 5.0}
        nodes = {'sim': sim}
        if hw.robot == 'ur':
            # The sim's trajectory time is not wall time: on a loaded machine it runs slower than
            # real time, and its first goal answer can take seconds. No trial is lost to that.
            nodes['driver'] = {'reset_service': '/sim/reset', 'server_timeout': 15.0,
                               'result_margin': 120.0}
        if hw.camera == 'rgbd':
            # reliable: a best-effort pair of 0.9 MB frames over loopback loses half of them
            nodes['rgbd_mask'] = {'calibration': self._calibration_file(), 'reliable_input': True}
        return {**nodes, 'perception': {}, 'ppe': {}, 'planner': planner_params}

    def _start(self, name: str, params: dict) -> None:
        cmd = [sys.executable, '-m', self.NODES[name], '--ros-args']
        for key, value in params.items():
            cmd += ['-p', f'{key}:={value}']
        self._logs[name] = tempfile.TemporaryFile('w+')
        self._procs[name] = subprocess.Popen(guarded(cmd), env=self._env, stdout=self._logs[name],
                                             stderr=subprocess.STDOUT, text=True,
                                             start_new_session=True)

    def _start_nodes(self, planner_params: dict, use_ppe: bool, timeout: float) -> None:
        params = self._node_params(planner_params)
        self._start('sim', params.pop('sim'))
        if self.hardware.camera == 'rgbd':       # the masks need the camera's pose first
            self._calibrate(timeout)
        for name, node_params in params.items():
            if name != 'ppe' or use_ppe:
                self._start(name, node_params)

    def _calibration_file(self) -> str:
        return os.path.join(self._tmp.name, 'calibration.yaml')

    def _calibrate(self, timeout: float) -> None:
        """Calibrate the camera from the sim's board as a user would (calibrate --out), then hide
        the board for pushing."""
        from std_srvs.srv import SetBool
        cmd = [sys.executable, '-m', 'push_perception.calibrate_node', '--out',
               self._calibration_file(), '--timeout', str(timeout), '--reliable']
        done = subprocess.run(guarded(cmd), env=self._env, capture_output=True, text=True,
                              timeout=timeout + 30)
        if done.returncode != 0:
            raise RuntimeError(f'calibration failed ({done.returncode}):\n{done.stdout[-2000:]}'
                               f'{done.stderr[-2000:]}\n{self.node_output(running=True)}')
        self.calibration_output = done.stdout
        board = self.node.create_client(SetBool, '/sim/board')
        try:
            if not self._spin_until(board.service_is_ready, 30.0):
                raise RuntimeError('/sim/board did not come up')
            answer = self._call(board, SetBool.Request(data=False))
            if not answer.success:
                raise RuntimeError(f'/sim/board refused to hide the board: {answer.message}')
        finally:
            self.node.destroy_client(board)

    def _wait_ready(self, use_ppe: bool, timeout: float) -> None:
        c = self.client
        ready = self._spin_until(lambda: c.reset_client.service_is_ready() and c.truth_client.service_is_ready()
                                 and c.graph_up(use_ppe), timeout)
        if not ready:
            raise RuntimeError('node graph did not come up within '
                               f'{timeout:.0f} s:\n{self.node_output(running=True)}')

    def node_output(self, tail: int = 2000, running: bool = False) -> str:
        """The last output of every node that has exited, and with `running` of the others too
        (for error messages)."""
        return '\n'.join(f'--- {name} ' + ('running' if p.poll() is None else f'exited with {p.returncode}')
                          + f':\n{self._log_tail(name, tail)}'
                          for name, p in self._procs.items() if running or p.poll() is not None)

    def _log_tail(self, name: str, tail: int) -> str:
        log = self._logs[name]
        log.flush()
        log.seek(0)
        return log.read()[-tail:]

    def close(self) -> None:
        """Stop the nodes (SIGINT, then SIGKILL) and shut down this runner's context."""
        for proc in self._procs.values():
            stop_group(proc, 5.0)
        for log in self._logs.values():
            log.close()
        self._tmp.cleanup()
        self.client.close()

    def __enter__(self):
        return self

    def __exit__(self, *_exc):
        self.close()

    # ---- ROS helpers ---------------------------------------------------------------------
    def _check_nodes(self) -> None:
        if any(p.poll() is not None for p in self._procs.values()):
            raise RuntimeError(f'a node exited:\n{self.node_output()}')

    def _spin_until(self, predicate, timeout: float) -> bool:
        return self.client.spin_until(predicate, timeout)

    def _call(self, client, request, timeout: float = 30.0):
        return self.client.call(client, request, timeout)

    # ---- one trial -------------------------------------------------------------------------
    def run(self, trial: TrialSpec) -> TrialResult:
        """Reset the sim to the trial, send its goal, follow the episode, return its record."""
        t0 = time.perf_counter()
        spec = self.specs[trial.object_name]
        req = self._msgs['ResetEpisode'].Request()
        req.object_yaml = yaml.safe_dump({'objects': [spec.to_dict()]})
        req.x, req.y, req.yaw = trial.initial
        req.use_pcom, req.pcom = True, list(trial.pcom_offset)
        requested = self.node.get_clock().now().nanoseconds
        try:
            self.client.reset(req)
        except RuntimeError as err:
            raise RuntimeError(f'trial {trial.index} of {trial.object_name}: {err}') from None
        # The planner takes the latest mask + object state when the goal arrives: wait for the
        # state of a mask published after the reset, then a little for the planner to have it.
        if not self._spin_until(lambda: any(stamp_ns(s) > requested for s in self._state_stamps), 10.0):
            raise RuntimeError('no object state after /sim/reset within 10 s')
        self._spin_until(lambda: False, 0.5)
        self._state_stamps.clear()
        initial = self.client.ground_truth()
        goal = planner_goal(trial, initial[2])
        # As a user would: the goal is absolute in the planner's tracked yaw (/push/object_pose).
        tracked = self.client.tracked_pose(after_ns=requested)[2]
        self.client.poses.clear()
        sent = Goal(goal.x, goal.y, tracked + goal.yaw)
        PS = self._msgs['PlannerStatus']
        steps, done = self._follow(trial, sent, initial)
        final = self.client.ground_truth()
        record = TrialRecord(initial, trial.target, final, steps)
        return TrialResult(record, goal, done.outcome == PS.OUTCOME_SUCCEEDED, done.reason,
                           time.perf_counter() - t0, cause=done.cause)

    def _follow(self, trial: TrialSpec, goal: Goal, initial: tuple) -> tuple[list, object]:
        """Sends the goal and follows its episode: (step records, the final PlannerStatus).

        Statuses (planner) and results (driver) come from different publishers, so either may
        arrive first: the k-th executed result is the push announced by the status whose
        total_steps is k - 1, and the episode is over once the final status and as many
        results as it counts pushes have arrived. The truth of each push is the state the sim
        recorded right after it (asked for by its id): the planner's next push may already have
        run when this process gets to ask, most likely on a loaded machine.
        """
        events = self.client.events
        events.clear()
        self.client.send_goal(goal.x, goal.y, goal.yaw)
        goal_id = self.client.goals_sent
        afters, stages, done = [], {}, None
        PS, PR = self._msgs['PlannerStatus'], self._msgs['PushResult']
        deadline = time.monotonic() + self.trial_timeout
        while done is None or len(afters) < done.total_steps:
            if not self._spin_until(lambda: events, max(0.0, deadline - time.monotonic())):
                if done is not None:
                    break
                raise RuntimeError(f'trial {trial.index} of {trial.object_name} did not end within '
                                   f'{self.trial_timeout:.0f} s:\n{self.node_output(running=True)}')
            msg = events.pop(0)
            if isinstance(msg, PS) and msg.goal_id == goal_id:
                if msg.stage == PS.STAGE_DONE:
                    done = msg
                    deadline = min(deadline, time.monotonic() + 5.0)
                elif msg.stage != PS.STAGE_IDLE:          # IDLE: held until the graph is ready
                    stages[int(msg.total_steps)] = int(msg.stage)
            elif isinstance(msg, PR) and msg.status == PR.EXECUTED:       # push_ur knows no sim ids
                afters.append(self.client.ground_truth(mask_stamp=msg.mask_stamp)
                              if self.hardware.robot == 'ur' else self.client.ground_truth(msg.id))
        steps, before = [], initial
        for k, after in enumerate(afters):
            steps.append(StepRecord(stages.get(k, stages.get(k - 1, 1)), before, after))
            before = after
        return steps, done
