"""make demo: the whole graph on a novel object, one goal that needs translation and a large turn.

Starts `bringup` (sim in arm mode, perception, ppe, planner; separate processes), waits for the
graph, publishes one goal on /push/goal, prints the planner's progress from /push/status, and when
the episode ends prints a summary and writes out/demo.gif (masks, goal outline, pushes, PCOM
estimate against the truth, beside the sim's RGB view of the arm), out/demo.png (errors per push)
and out/demo_summary.json; `--record DIR` also keeps every topic as a bag (README, "Recording").
The demo is an observer like the evaluator: it alone reads the simulator's truth (/sim/). Its exit
code says whether the goal was reached on ground truth (0) or not (3), from /sim/ground_truth at
goal time and at the end; the planner's own belief is printed beside it.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import subprocess
import sys
import time

import numpy as np
from geometry_msgs.msg import PointStamped, PoseStamped
from push_msgs.msg import PlannerStatus, PushCommand, PushResult
from push_msgs.srv import GetGroundTruth
from sensor_msgs.msg import CameraInfo, Image

from push_perception.cli import parse_strict
from push_perception.geometry import mask_state
from push_perception.qos import LATCHED, RELIABLE, SENSOR_DATA
from push_perception.ros_io import camera_model_from_msgs, image_to_mask, image_to_rgb
from push_planner.demo.episode_render import EpisodeTrace, write_gif, write_plot
from push_planner.nodes.bringup import stop_group
from push_planner.nodes.graph_client import GraphClient, start_bringup
from push_planner.planning.goal import Goal, goal_mask, truth_errors
from push_planner.planning.two_stage import PlannerConfig

GOAL_REGION = PlannerConfig()      # the goal region: position_tolerance, orientation_tolerance_deg
STAGES = {0: 'idle', 1: 'stage 1', 2: 'stage 2', 3: 'done'}
OUTCOMES = {0: 'running', 1: 'SUCCEEDED', 2: 'FAILED', 3: 'REJECTED', 4: 'PREEMPTED', 5: 'CANCELED'}


class Observer:
    """Feeds what the topics say during the episode into an EpisodeTrace, on the graph client's
    node (spun by the client's caller)."""

    def __init__(self, client: GraphClient):
        self.client = client
        self.trace = EpisodeTrace()
        self.info = self.camera_pose = None
        n = client.node
        n.create_subscription(Image, '/push/mask', self._on_mask, SENSOR_DATA)
        n.create_subscription(CameraInfo, '/push/camera_info', lambda m: setattr(self, 'info', m), SENSOR_DATA)
        n.create_subscription(PoseStamped, '/push/camera_pose', lambda m: setattr(self, 'camera_pose', m), LATCHED)
        n.create_subscription(PlannerStatus, '/push/status', self._on_status, RELIABLE)
        n.create_subscription(PointStamped, '/push/pcom', self._on_pcom, RELIABLE)
        n.create_subscription(PushCommand, '/push/command', self._on_command, RELIABLE)
        n.create_subscription(PushResult, '/push/result', self._on_result, RELIABLE)
        n.create_subscription(Image, '/sim/scene_image', self._on_scene, 2)
        self._log = n.get_logger()

    def _on_mask(self, msg):
        try:
            mask = image_to_mask(msg)
        except ValueError as error:
            self._log.warning(f'bad mask: {error}')
            return
        self.trace.mask = mask

    def _on_scene(self, msg):
        try:
            rgb = image_to_rgb(msg)
        except ValueError as error:
            self._log.warning(f'bad scene image: {error}')
            return
        self.trace.on_scene(rgb)

    def _on_status(self, msg):
        self.trace.status = msg

    def _on_pcom(self, msg):
        self.trace.pcom = np.array([msg.point.x, msg.point.y])

    def _on_command(self, msg):
        self.trace.on_command((msg.start.x, msg.start.y), (msg.end.x, msg.end.y))

    def _on_result(self, msg):
        self.trace.on_result()
        truth = self.client.truth_client
        if truth.service_is_ready():         # the true PCOM right after this push
            truth.call_async(GetGroundTruth.Request(after_push=msg.id)).add_done_callback(self._on_truth)

    def _on_truth(self, future):
        res = future.result()
        if res is not None and res.success:
            self.trace.truth = np.array([res.pcom.x, res.pcom.y])

    def camera(self):
        return camera_model_from_msgs(self.info, self.camera_pose)


def run(args) -> int:
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    sim_args = [f'mode:={args.mode}', f'object:={args.object}', f'initial_x:={args.start[0]}',
                f'initial_y:={args.start[1]}', f'initial_yaw:={args.start[2]}', f'seed:={args.seed}']
    record = ['--record', args.record] if args.record else []
    domain = int(os.environ.get('ROS_DOMAIN_ID', '0'))
    log = subprocess.DEVNULL if args.quiet else None
    bringup = start_bringup(domain, [*record, '--sim-args', *sim_args], log)
    client = GraphClient(domain, 'demo_observer', check=lambda: _check(bringup))
    node = Observer(client)

    def wait_for(predicate, timeout: float, what: str) -> None:
        if not client.spin_until(predicate, timeout):
            raise TimeoutError(f'demo: no {what} after {timeout:.0f} s')
    try:
        wait_for(lambda: node.trace.mask is not None and node.info and node.camera_pose, 90, 'mask and camera')
        wait_for(client.graph_up, 90, 'planner and ppe')
        client.spin_until(lambda: False, 1.0)
        start_pose = client.ground_truth()
        goal = Goal(*args.goal)
        start_mask, camera = node.trace.mask.copy(), node.camera()
        target = goal_mask(start_mask, mask_state(start_mask, camera), camera, goal)
        print(f'demo: {args.object} at ({args.start[0]:+.2f}, {args.start[1]:+.2f}) -> goal '
              f'({goal.x:+.2f}, {goal.y:+.2f}) turned {math.degrees(goal.yaw):+.0f} deg', flush=True)
        t0 = time.monotonic()
        client.send_goal(goal.x, goal.y, goal.yaw)
        last = None
        while True:
            if time.monotonic() - t0 > args.timeout:
                raise TimeoutError(f'demo: the episode did not end within {args.timeout:.0f} s')
            s = node.trace.status
            if s is not None and s.outcome == PlannerStatus.OUTCOME_REJECTED and 'yet' in s.reason:
                print(f'  goal refused ({s.reason}); sending it again', flush=True)
                node.trace.status = None          # the graph is still starting up
                client.spin_until(lambda: False, 1.0)
                client.send_goal(goal.x, goal.y, goal.yaw)
                continue
            if s is not None and (s.stage, s.step, s.outcome) != last:
                last = (s.stage, s.step, s.outcome)
                print(f'  {STAGES.get(s.stage, s.stage):8s} step {s.step:2d} (total {s.total_steps:2d}): '
                      f'position error {s.position_error * 100:5.1f} cm, orientation error '
                      f'{math.degrees(s.orientation_error):6.1f} deg  {OUTCOMES.get(s.outcome, "")} '
                      f'{s.reason}', flush=True)
                if s.outcome != PlannerStatus.OUTCOME_NONE:
                    break
            client.spin_until(lambda: False, 0.05)
        client.spin_until(lambda: False, 1.0)     # the last mask
        trace = node.trace
        final, steps = trace.status, list(trace.steps)
        true_pos, true_yaw = truth_errors(start_pose, client.ground_truth(), goal)
        reached = (true_pos <= GOAL_REGION.position_tolerance
                   and true_yaw <= math.radians(GOAL_REGION.orientation_tolerance_deg))
        stage1 = sum(1 for st in steps if st.stage == 1)
        summary = {
            'object': args.object, 'goal': list(args.goal),
            'reached': reached, 'true_position_error_m': true_pos,
            'true_orientation_error_deg': math.degrees(true_yaw),
            'outcome': OUTCOMES[final.outcome], 'reason': final.reason, 'stage1_pushes': stage1, 'stage2_pushes': len(steps) - stage1,
            'final_position_error_m': final.position_error,
            'final_orientation_error_deg': math.degrees(final.orientation_error),
            'mean_pcom_error_mm': float(np.nanmean([np.linalg.norm(st.pcom_estimate - st.pcom_true) * 1000
                                                    for st in steps])) if steps else None,
            'wall_time_s': time.monotonic() - t0,
        }
        frames = write_gif(out / 'demo.gif', steps, trace.mask, target, camera, final_scene=trace.scene)
        write_plot(out / 'demo.png', steps, (final.position_error, final.orientation_error))
        (out / 'demo_summary.json').write_text(json.dumps(summary, indent=2))
        print(f"demo: goal {'reached' if reached else 'NOT reached'} (ground truth: "
              f"{true_pos * 100:.1f} cm, {math.degrees(true_yaw):.1f} deg off) after {stage1} + "
              f"{summary['stage2_pushes']} pushes (stage 1 + stage 2) in {summary['wall_time_s']:.0f} s; "
              f"the planner says {summary['outcome']} at {final.position_error * 100:.1f} cm, "
              f"{summary['final_orientation_error_deg']:.1f} deg; "
              f"mean PCOM error {summary['mean_pcom_error_mm'] or float('nan'):.1f} mm")
        print(f'demo: wrote {out}/demo.gif ({frames} frames), {out}/demo.png, {out}/demo_summary.json')
        return 0 if reached else 3
    finally:
        client.close()
        stop_group(bringup, 15.0)


def _check(bringup) -> None:
    if bringup.poll() is not None:
        raise RuntimeError(f'demo: bringup exited with {bringup.returncode}')


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--object', default='arrow', help='object of the novel library')
    parser.add_argument('--start', type=float, nargs=3, default=[-0.10, -0.08, 0.3], metavar=('X', 'Y', 'YAW'))
    parser.add_argument('--goal', type=float, nargs=3, default=[0.08, 0.06, 2.0], metavar=('X', 'Y', 'YAW'),
                        help='goal VCOM position (m) and turn relative to the start (rad)')
    parser.add_argument('--mode', default='arm', choices=['arm', 'fast'])
    parser.add_argument('--seed', type=int, default=3, help='seed of the hidden random PCOM')
    parser.add_argument('--timeout', type=float, default=600.0)
    parser.add_argument('--out', default='out')
    parser.add_argument('--quiet', action='store_true', help="hide the nodes' own logs")
    parser.add_argument('--record', metavar='DIR', default=None,
                        help='record the episode into the new bag directory DIR (bringup --record)')
    args = parse_strict(parser, argv)
    try:
        return run(args)
    except TimeoutError as error:
        print(error, file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
