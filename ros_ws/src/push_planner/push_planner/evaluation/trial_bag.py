"""A fast-path trial as a recording (`evaluate --record failed|all DIR`): the messages the node
graph would have carried, built from the trial's EpisodeLog, serialized in the worker and written
by the driver as a bag (push_planner.recording.bag) that render_bag and Foxglove open.

Time is the trial's own: the first mask at t = 1 s, one push per second (the fast path has no
wall clock worth keeping); every header stamp is that time. Ground truth goes to /sim/object_pose.
"""
from __future__ import annotations

import pathlib
import shutil

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, PointStamped, PoseStamped
from rclpy.serialization import serialize_message

from push_msgs.msg import PlannerStatus, PushCommand, PushResult
from push_perception.contract import TABLE_FRAME
from push_perception.perception_node import state_to_msg
from push_perception.geometry import mask_state
from push_perception.ros_io import camera_info_msg, mask_to_image
from push_perception.transforms import quaternion_from_yaw
from push_planner.recording.bag import BagWriter, Topic

RECORD_MODES = ('failed', 'all')
STEP_NS = 10**9


def should_record(mode: str | None, succeeded: bool) -> bool:
    return mode == 'all' or (mode == 'failed' and not succeeded)


def _stamp(t_ns: int) -> Time:
    return Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9)


def _pose(x, y, yaw, t_ns) -> PoseStamped:
    msg = PoseStamped()
    msg.header.stamp, msg.header.frame_id = _stamp(t_ns), TABLE_FRAME
    msg.pose.position.x, msg.pose.position.y = float(x), float(y)
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = quaternion_from_yaw(float(yaw))
    return msg


def _status(step, log, t_ns, k: int, final: bool) -> PlannerStatus:
    msg = PlannerStatus(goal_id=1, stage=3 if final else int(step.stage),
                        outcome=int(log.outcome) if final else 0, cause=int(log.cause) if final else 0,
                        reason=log.reason if final else step.reason, step=int(step.step),
                        total_steps=k, position_error=float(step.position_error),
                        orientation_error=float(step.orientation_error),
                        orientation_ambiguous=bool(step.ambiguous))
    msg.header.stamp, msg.header.frame_id = _stamp(t_ns), TABLE_FRAME
    msg.goal.x, msg.goal.y, msg.goal.theta = log.goal.x, log.goal.y, log.goal.yaw
    return msg


def episode_messages(log, camera_info: dict, camera) -> list[tuple[str, str, int, bytes]]:
    """(topic, type, time ns, CDR bytes) of an EpisodeLog run with keep_masks=True."""
    out = []

    def put(topic, msg, t_ns):
        kind = type(msg)
        out.append((topic, f'{kind.__module__.split(".")[0]}/msg/{kind.__name__}', t_ns,
                    serialize_message(msg)))

    t = STEP_NS
    info = camera_info
    cam_pose = PoseStamped()
    cam_pose.header.stamp, cam_pose.header.frame_id = _stamp(t), TABLE_FRAME
    p, q = cam_pose.pose.position, cam_pose.pose.orientation
    p.x, p.y, p.z = map(float, info['position'])
    q.x, q.y, q.z, q.w = map(float, info['quaternion'])
    put('/push/camera_pose', cam_pose, t)
    pushes = 0
    for k, step in enumerate(log.steps):
        image = mask_to_image(step.mask, _stamp(t))
        put('/push/mask', image, t)
        put('/push/camera_info', camera_info_msg(info['K'], info['width'], info['height'], _stamp(t)), t)
        put('/push/object_state', state_to_msg(mask_state(step.mask, camera), image.header), t)
        put('/sim/object_pose', _pose(*step.pose, t), t)
        if k == 0:
            put('/push/goal', _pose(log.goal.x, log.goal.y, log.goal.yaw, t), t)
        put('/push/pcom', PointStamped(header=image.header, point=Point(
            x=float(step.pcom_estimate[0]), y=float(step.pcom_estimate[1]))), t)
        put('/push/status', _status(step, log, t, pushes, False), t)
        if step.start is not None:
            cmd = PushCommand(id=k, start=Point(x=float(step.start[0]), y=float(step.start[1])),
                              end=Point(x=float(step.end[0]), y=float(step.end[1])))
            cmd.header.stamp, cmd.header.frame_id = _stamp(t), TABLE_FRAME
            put('/push/command', cmd, t + 1)
            result = PushResult(id=k, start=cmd.start, end=cmd.end,
                                status=PushResult.EXECUTED if step.push_ok else PushResult.REJECTED)
            result.header.stamp, result.header.frame_id = _stamp(t + STEP_NS // 2), TABLE_FRAME
            put('/push/result', result, t + STEP_NS // 2)
            pushes += int(step.push_ok)
        t += STEP_NS
    if log.steps:
        put('/push/status', _status(log.steps[-1], log, t, pushes, True), t)
    return out


def write_trial_bag(path, messages) -> pathlib.Path:
    """The messages of episode_messages as a bag directory at `path` (the bag of an earlier run of
    the same trial there is replaced, as results.json is)."""
    path = pathlib.Path(path)
    if (path / 'metadata.yaml').exists():
        shutil.rmtree(path)
    with BagWriter(path) as bag:
        for topic, kind, t_ns, data in messages:
            bag.add_topic(Topic(topic, kind))
            bag.write(topic, data, t_ns)
    return pathlib.Path(path)
