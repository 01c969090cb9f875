"""What the view shows, from the graph's messages: `ViewModel.on(topic, msg, t_ns)` -> the records
(view channel, Foxglove message or JSON dict, log time) to write.

The messages are read by their fields only (the live node's and a bag's alike); nothing here
needs rclpy. A malformed message (a mask of the wrong size, a NaN pose, a frame other than
`table`) becomes a warning on /view/log and changes nothing else; a handler that raises does the
same, so no message stops the view.
"""
from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from foxglove.messages import (CameraCalibration, FrameTransform, JointState, JointStates, Log,
                               LogLevel, Quaternion, RawImage, Vector3)

from push_perception.contract import TABLE_FRAME
from push_perception.ros_io import image_to_mask, stamp_ns
from push_perception.transforms import yaw_from_quaternion
from push_planner.view import scene
from push_planner.view.health import Throttle, TopicWatch

SCENE, MASK, COLOUR, CALIBRATION, TF = ('/view/scene', '/view/mask', '/view/colour',
                                        '/view/camera_calibration', '/view/tf')
JOINTS, LOG, ERRORS, PCOM_ERROR, PLANNER = ('/view/joints', '/view/log', '/view/errors',
                                            '/view/pcom_error', '/view/planner')
CAMERA_FRAME = 'camera_optical'
COLOUR_TOPIC = '/camera/camera/color/image_raw'
TRUTH = '/sim/ground_truth'          # not a topic: the node's answers of the sim's service
# topic -> (type, QoS class: 'stream' = sensor data, depth 1; 'latched' = transient local, depth 1)
TOPICS = {
    '/push/mask': ('sensor_msgs/msg/Image', 'stream'),
    '/push/camera_info': ('sensor_msgs/msg/CameraInfo', 'stream'),
    '/push/camera_pose': ('geometry_msgs/msg/PoseStamped', 'latched'),
    COLOUR_TOPIC: ('sensor_msgs/msg/Image', 'stream'),
    '/push/object_state': ('push_msgs/msg/ObjectState', 'stream'),
    '/push/object_pose': ('geometry_msgs/msg/PoseStamped', 'latched'),
    '/push/markers': ('visualization_msgs/msg/MarkerArray', 'stream'),
    '/push/command': ('push_msgs/msg/PushCommand', 'stream'),
    '/push/result': ('push_msgs/msg/PushResult', 'stream'),
    '/push/pcom': ('geometry_msgs/msg/PointStamped', 'latched'),
    '/push/pcom_covariance': ('geometry_msgs/msg/PoseWithCovarianceStamped', 'latched'),
    '/push/status': ('push_msgs/msg/PlannerStatus', 'stream'),
    '/push_ur/tip_path': ('visualization_msgs/msg/MarkerArray', 'stream'),
    '/joint_states': ('sensor_msgs/msg/JointState', 'stream'),
}
STALE_AFTER = {'/push/mask': 10.0, '/push/camera_info': 10.0, COLOUR_TOPIC: 10.0, '/joint_states': 10.0}
STAGES = {0: 'idle', 1: 'stage 1 (translate)', 2: 'stage 2 (orient)', 3: 'done'}
OUTCOMES = {0: 'running', 1: 'SUCCEEDED', 2: 'FAILED', 3: 'REJECTED', 4: 'PREEMPTED', 5: 'CANCELED'}
RESULTS = {0: 'EXECUTED', 1: 'REJECTED', 2: 'FAILED'}
PLANNER_MARKERS = {0: 'goal', 1: 'contour', 2: 'subgoal', 3: 'push', 4: 'pcom', 5: 'candidates',
                   6: 'pcom_fit_disc', 7: 'predicted'}   # push_planner.nodes.markers' ids in namespace `push`
ARROW, SPHERE, CYLINDER, LINE_STRIP, LINE_LIST = 0, 2, 3, 4, 5      # visualization_msgs/Marker
DELETE, DELETEALL = 2, 3
PUSH_HISTORY = 50                    # pushes kept as arrows
TEXT_AT = (-0.30, 0.32)              # m in `table`: where the planner's stage and reason float
IMAGE_ENCODINGS = {'mono8': 1, '8UC1': 1, 'rgb8': 3, 'bgr8': 3, 'rgba8': 4, 'bgra8': 4, '16UC1': 2}


@dataclass
class Record:
    channel: str
    message: object                  # a foxglove.messages object, or a dict for a JSON channel
    log_time_ns: int
    text: str = ''                   # a /view/log line's words (the SDK's messages have no getters)


def _xy(point) -> tuple[float, float]:
    return float(point.x), float(point.y)


def _json_number(value: float, scale: float = 1.0):
    return float(value) * scale if math.isfinite(value) else None


class ViewModel:
    """The view's state; `on()` for each message, `tick()` now and then, `snapshot()` for a
    client that connects late."""

    def __init__(self, stale_after: dict[str, float] | None = None, warn_period: float = 5.0):
        self.entities: OrderedDict[str, object] = OrderedDict()     # id -> SceneEntity shown
        self.watch = TopicWatch(STALE_AFTER if stale_after is None else stale_after)
        self._throttle = Throttle(warn_period)
        self._calibration = self._transform = None
        self._info_size = self._info_key = None    # (width, height), and all of /push/camera_info
        self._commands: OrderedDict[int, tuple] = OrderedDict()     # id -> (start, end, goal_id)
        self._goal_id = None
        self._pcom = None                          # (stamp ns, (x, y)) of /push/pcom
        self._radii = None
        self._estimates: OrderedDict[int, tuple] = OrderedDict()    # stamp ns -> (x, y)
        self.warnings = 0

    # -- dispatch
    def on(self, topic: str, msg, t_ns: int, now_s: float | None = None) -> list[Record]:
        """The records for one message on `topic` received at t_ns (`now_s`: the watch's clock,
        default t_ns in s); a warning record for a malformed one."""
        out = []
        resumed = self.watch.heard(topic, t_ns / 1e9 if now_s is None else now_s)
        if resumed:
            out.append(self._log(LogLevel.Info, resumed, t_ns))
        handler = HANDLERS.get(topic)
        if handler is None:
            return out
        try:
            out += handler(self, msg, t_ns)
        except (ValueError, TypeError, AttributeError, IndexError, OverflowError) as error:
            out += self.warn(topic, f'{topic}: {error}', t_ns)
        return out

    def tick(self, now_s: float, t_ns: int) -> list[Record]:
        """Warnings for the watched topics that went quiet."""
        return [r for line in self.watch.silent(now_s) for r in self.warn(line.split()[0], line, t_ns)]

    def snapshot(self, t_ns: int) -> list[Record]:
        """The current scene, camera and transform again (a WebSocket client that connected late
        has seen none of them)."""
        out = [Record(SCENE, scene.update(self.entities.values()), t_ns)] if self.entities else []
        out += [Record(c, m, t_ns) for c, m in ((CALIBRATION, self._calibration), (TF, self._transform))
                if m is not None]
        return out

    # -- helpers
    def _log(self, level, text: str, t_ns: int) -> Record:
        return Record(LOG, Log(timestamp=scene.timestamp(t_ns), level=level, message=text,
                               name='push_view'), t_ns, text)

    def warn(self, key: str, text: str, t_ns: int) -> list[Record]:
        """A warning on /view/log, at most one per key every few seconds (the count held back)."""
        self.warnings += 1
        held = self._throttle(key, t_ns / 1e9)
        if held is None:
            return []
        return [self._log(LogLevel.Warning, text + (f' ({held} more like it)' if held else ''), t_ns)]

    def _show(self, t_ns: int, *shown: tuple[str, object], deleted=()) -> Record:
        """A SceneUpdate of the (id, SceneEntity) pairs `shown` and the ids `deleted`."""
        for i in deleted:
            self.entities.pop(i, None)
        self.entities.update(shown)
        return Record(SCENE, scene.update([e for _, e in shown], deleted), t_ns)

    @staticmethod
    def _frame(header) -> None:
        if header.frame_id != TABLE_FRAME:
            raise ValueError(f"frame '{header.frame_id}' is not '{TABLE_FRAME}'")

    # -- camera
    def _on_mask(self, msg, t_ns: int) -> list[Record]:
        mask = image_to_mask(msg)
        if self._info_size is not None and (mask.shape[1], mask.shape[0]) != self._info_size:
            raise ValueError(f'mask is {mask.shape[1]}x{mask.shape[0]}, the camera info says '
                             f'{self._info_size[0]}x{self._info_size[1]}: not shown')
        return [Record(MASK, RawImage(timestamp=scene.timestamp(stamp_ns(msg.header.stamp)),
                                      frame_id=CAMERA_FRAME, width=mask.shape[1], height=mask.shape[0],
                                      encoding='mono8', step=mask.shape[1], data=mask.tobytes()), t_ns)]

    def _on_colour(self, msg, t_ns: int) -> list[Record]:
        channels = IMAGE_ENCODINGS.get(msg.encoding)
        if channels is None:
            raise ValueError(f"encoding '{msg.encoding}' is not one of {sorted(IMAGE_ENCODINGS)}")
        size = len(msg.data)
        if msg.width == 0 or msg.height == 0 or msg.step < channels * msg.width or size != msg.step * msg.height:
            raise ValueError(f'{msg.width}x{msg.height} image with step {msg.step} cannot hold {size} bytes')
        return [Record(COLOUR, RawImage(timestamp=scene.timestamp(stamp_ns(msg.header.stamp)),
                                        frame_id=msg.header.frame_id, width=msg.width, height=msg.height,
                                        encoding=msg.encoding, step=msg.step, data=bytes(msg.data)), t_ns)]

    def _on_camera_info(self, msg, t_ns: int) -> list[Record]:
        k = [float(v) for v in msg.k]
        if msg.width == 0 or msg.height == 0 or len(k) != 9 or not scene.finite(*k):
            raise ValueError(f'camera info of {msg.width}x{msg.height} with K {k} is not usable')
        key = (msg.width, msg.height, tuple(k), tuple(msg.p), tuple(msg.d))
        changed = key != self._info_key
        self._info_key, self._info_size = key, (int(msg.width), int(msg.height))
        self._calibration = CameraCalibration(
            timestamp=scene.timestamp(stamp_ns(msg.header.stamp)), frame_id=CAMERA_FRAME,
            width=int(msg.width), height=int(msg.height), distortion_model=msg.distortion_model,
            D=[float(v) for v in msg.d], K=k, R=[float(v) for v in msg.r], P=[float(v) for v in msg.p])
        return [Record(CALIBRATION, self._calibration, t_ns)] if changed else []

    def _on_camera_pose(self, msg, t_ns: int) -> list[Record]:
        self._frame(msg.header)
        p, q = msg.pose.position, msg.pose.orientation
        if not scene.finite(p.x, p.y, p.z, q.x, q.y, q.z, q.w):
            raise ValueError('camera pose is not finite')
        self._transform = FrameTransform(
            timestamp=scene.timestamp(stamp_ns(msg.header.stamp)), parent_frame_id=TABLE_FRAME,
            child_frame_id=CAMERA_FRAME, translation=Vector3(x=p.x, y=p.y, z=p.z),
            rotation=Quaternion(x=q.x, y=q.y, z=q.z, w=q.w))
        return [Record(TF, self._transform, t_ns)]

    # -- object
    def _on_object_state(self, msg, t_ns: int) -> list[Record]:
        if not msg.valid:
            return [self._show(t_ns, deleted=['object/contour'])] + self.warn(
                'object_state', f'no object state: {msg.reason}', t_ns)
        self._frame(msg.header)
        contour = np.array([[p.x, p.y] for p in msg.contour], dtype=float).reshape(-1, 2)
        if len(contour) < 3 or not np.all(np.isfinite(contour)):
            raise ValueError(f'contour of {len(contour)} points is not a finite outline')
        line = scene.line(contour, scene.COLOURS['contour'], closed=True)
        return [self._show(t_ns, ('object/contour', scene.entity('object/contour', stamp_ns(msg.header.stamp),
                                                                 lines=[line])))]

    def _on_object_pose(self, msg, t_ns: int) -> list[Record]:
        self._frame(msg.header)
        p, q = msg.pose.position, msg.pose.orientation
        yaw = yaw_from_quaternion(q.x, q.y, q.z, q.w)
        if not scene.finite(p.x, p.y, yaw):
            raise ValueError(f'object pose ({p.x}, {p.y}, yaw {yaw}) is not finite: not shown')
        return [self._show(t_ns, ('object/pose', scene.pose_entity(stamp_ns(msg.header.stamp), _xy(p), yaw)))]

    # -- pushes
    def _push_entity(self, push_id: int, stamp: int, start, end, colour):
        name = f'push/{push_id}'
        return name, scene.entity(name, stamp, arrows=[scene.arrow(start, end, colour)])

    def _on_command(self, msg, t_ns: int) -> list[Record]:
        self._frame(msg.header)
        start, end = _xy(msg.start), _xy(msg.end)
        if not scene.finite(*start, *end):
            raise ValueError(f'push {msg.id} from {start} to {end} is not finite: not shown')
        deleted = []
        if self._goal_id is not None and msg.goal_id != self._goal_id:      # a new goal: new arrows
            deleted, self._commands = [f'push/{i}' for i in self._commands], OrderedDict()
        self._goal_id = msg.goal_id
        self._commands[msg.id] = (start, end, msg.goal_id)
        while len(self._commands) > PUSH_HISTORY:
            deleted.append(f'push/{self._commands.popitem(last=False)[0]}')
        arrow = self._push_entity(msg.id, stamp_ns(msg.header.stamp), start, end, scene.COLOURS['push'])
        return [self._show(t_ns, arrow, deleted=deleted)]

    def _on_result(self, msg, t_ns: int) -> list[Record]:
        start, end = _xy(msg.start), _xy(msg.end)
        if msg.id in self._commands:
            start, end = self._commands[msg.id][:2]
        if not scene.finite(*start, *end):
            raise ValueError(f'result of push {msg.id} has a non-finite segment')
        executed = msg.status == 0
        colour = scene.COLOURS['executed' if executed else 'refused']
        out = [self._show(t_ns, self._push_entity(msg.id, stamp_ns(msg.header.stamp), start, end, colour))]
        if not executed:
            out += self.warn(f'result {msg.id}', f'push {msg.id} {RESULTS.get(msg.status, msg.status)}: '
                             f'{msg.reason}', t_ns)
        return out

    def _on_markers(self, msg, t_ns: int) -> list[Record]:
        shown, deleted, problems = [], [], []
        for m in msg.markers:
            name = (f'planner/{PLANNER_MARKERS.get(m.id, m.id)}' if m.ns == 'push'
                    else f'{m.ns.strip("/") or "markers"}/{m.id}')
            if m.action == DELETEALL:
                deleted += [i for i in self.entities if i.split('/')[0] == (m.ns.strip('/') or 'markers')]
            elif m.action == DELETE:
                deleted.append(name)
            else:
                try:
                    shown.append((name, marker_entity(m, name)))
                except ValueError as error:
                    problems.append(f'{name}: {error}')
        out = [self._show(t_ns, *shown, deleted=deleted)] if shown or deleted else []
        for text in problems:
            out += self.warn(text.split(':')[0], f'markers {text}', t_ns)
        return out

    # -- PCOM
    def _pcom_records(self, t_ns: int) -> list[Record]:
        stamp, xy = self._pcom
        return [self._show(t_ns, ('pcom/estimate', scene.pcom_entity(stamp, xy, self._radii)))]

    def _on_pcom(self, msg, t_ns: int) -> list[Record]:
        self._frame(msg.header)
        xy = _xy(msg.point)
        if not scene.finite(*xy):
            raise ValueError(f'PCOM estimate {xy} is not finite: not shown')
        self._pcom = (stamp_ns(msg.header.stamp), xy)
        self._estimates[self._pcom[0]] = xy
        while len(self._estimates) > 64:
            self._estimates.popitem(last=False)
        return self._pcom_records(t_ns)

    def _on_pcom_covariance(self, msg, t_ns: int) -> list[Record]:
        self._frame(msg.header)
        self._radii = scene.disc_radii(msg.pose.covariance)
        if self._pcom is None:
            p = msg.pose.pose.position
            if not scene.finite(p.x, p.y):
                raise ValueError('PCOM of the covariance is not finite')
            self._pcom = (stamp_ns(msg.header.stamp), _xy(p))
        return self._pcom_records(t_ns)

    def _on_truth(self, answer, t_ns: int) -> list[Record]:
        """answer: (stamp ns of the estimate asked about, GetGroundTruth response)."""
        stamp, response = answer
        if not response.success:
            return self.warn('truth', f'/sim/ground_truth: {response.message}', t_ns)
        truth = _xy(response.pcom)
        estimate = self._estimates.get(stamp)
        line = [scene.line([estimate, truth], scene.COLOURS['truth'], thickness=0.001)] if estimate else []
        out = [self._show(t_ns, ('pcom/truth', scene.entity(
            'pcom/truth', stamp, lines=line, spheres=[scene.sphere(truth, 0.006, scene.COLOURS['truth'])])))]
        if estimate is not None:
            error = math.dist(estimate, truth)
            out.append(Record(PCOM_ERROR, {'stamp_ns': stamp, 'pcom_error_m': error,
                                           'pcom_error_mm': error * 1000.0}, t_ns))
        return out

    # -- planner and arm
    def _on_status(self, msg, t_ns: int) -> list[Record]:
        stage, outcome = STAGES.get(msg.stage, str(msg.stage)), OUTCOMES.get(msg.outcome, str(msg.outcome))
        position, orientation = float(msg.position_error), float(msg.orientation_error)
        errors = {'goal_id': int(msg.goal_id), 'stage': int(msg.stage), 'step': int(msg.step),
                  'total_steps': int(msg.total_steps), 'position_error_m': _json_number(position),
                  'position_error_cm': _json_number(position, 100.0),
                  'orientation_error_deg': _json_number(orientation, 180.0 / math.pi)}
        planner = {'goal_id': int(msg.goal_id), 'stage': stage, 'outcome': outcome,
                   'cause': int(msg.cause), 'reason': msg.reason, 'step': int(msg.step),
                   'total_steps': int(msg.total_steps)}
        words = f'goal {msg.goal_id}: {stage}, step {msg.step} ({msg.total_steps} in all), {outcome}'
        if math.isfinite(position) and math.isfinite(orientation):
            words += f'\n{position * 100:.1f} cm, {math.degrees(orientation):.1f} deg from the goal'
        if msg.reason:
            words += f'\n{msg.reason}'
        label = scene.entity('planner/status', stamp_ns(msg.header.stamp), texts=[scene.text(TEXT_AT, words)])
        return [Record(ERRORS, errors, t_ns), Record(PLANNER, planner, t_ns),
                self._show(t_ns, ('planner/status', label))]

    def _on_joints(self, msg, t_ns: int) -> list[Record]:
        names, positions = list(msg.name), [float(v) for v in msg.position]
        if len(names) != len(positions):
            raise ValueError(f'{len(names)} joint names but {len(positions)} positions')
        velocities = [float(v) for v in msg.velocity] if len(msg.velocity) == len(names) else None
        joints = [JointState(name=n, position=p, velocity=velocities[i] if velocities else None)
                  for i, (n, p) in enumerate(zip(names, positions))]
        return [Record(JOINTS, JointStates(timestamp=scene.timestamp(stamp_ns(msg.header.stamp)),
                                           joints=joints), t_ns)]


def marker_entity(m, entity_id: str):
    """A visualization_msgs/Marker (arrow, sphere, cylinder, line strip or list) as a SceneEntity
    in `table`; ValueError for another frame or type, or a non-finite point."""
    if m.header.frame_id != TABLE_FRAME:
        raise ValueError(f"frame '{m.header.frame_id}' is not '{TABLE_FRAME}'")
    rgba = (m.color.r, m.color.g, m.color.b, m.color.a)
    pts = [(p.x, p.y, p.z) for p in m.points]
    p = m.pose.position
    if not scene.finite(*[v for pt in pts for v in pt], p.x, p.y, p.z, m.scale.x, m.scale.y, m.scale.z):
        raise ValueError('a point, the pose or the scale is not finite')
    stamp = stamp_ns(m.header.stamp)
    if m.type == ARROW and len(pts) == 2:
        arrow = scene.arrow(pts[0], pts[1], rgba, z=pts[0][2], shaft=m.scale.x, head=m.scale.y,
                            head_length=m.scale.z)
        return scene.entity(entity_id, stamp, arrows=[arrow])
    if m.type in (LINE_STRIP, LINE_LIST):
        if m.type == LINE_STRIP and len(pts) < 2:
            raise ValueError(f'a line of {len(pts)} points')
        line = scene.line(pts, rgba, thickness=m.scale.x, segments=m.type == LINE_LIST)
        return scene.entity(entity_id, stamp, lines=[line])
    if m.type == SPHERE:
        return scene.entity(entity_id, stamp, spheres=[scene.sphere((p.x, p.y), m.scale.x, rgba, z=p.z)])
    if m.type == CYLINDER:
        return scene.entity(entity_id, stamp, cylinders=[
            scene.disc((p.x, p.y), (m.scale.x / 2, m.scale.y / 2), rgba, z=p.z)])
    raise ValueError(f'marker type {m.type} is not shown')


HANDLERS = {
    '/push/mask': ViewModel._on_mask, '/push/camera_info': ViewModel._on_camera_info,
    '/push/camera_pose': ViewModel._on_camera_pose, COLOUR_TOPIC: ViewModel._on_colour,
    '/push/object_state': ViewModel._on_object_state, '/push/object_pose': ViewModel._on_object_pose,
    '/push/markers': ViewModel._on_markers, '/push/command': ViewModel._on_command,
    '/push/result': ViewModel._on_result, '/push/pcom': ViewModel._on_pcom,
    '/push/pcom_covariance': ViewModel._on_pcom_covariance, '/push/status': ViewModel._on_status,
    '/push_ur/tip_path': ViewModel._on_markers, '/joint_states': ViewModel._on_joints,
    TRUTH: ViewModel._on_truth,
}
