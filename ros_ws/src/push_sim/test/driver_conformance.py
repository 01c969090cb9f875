"""Driver conformance: checks that any node claiming the driver contract (docs/INTERFACES.md) honours it.

Reusable against a real-robot driver: start it with `start_driver(cmd, domain_id)`, make a
`DriverProbe`, and call the `check_*` functions (each raises AssertionError with what is
wrong), or subclass `DriverConformance` in a test module to run them all as tests. The checks need an object on the table in view; they only push it along +x by a few
centimetres from where the mask shows it, and push through free space in the workspace corner
farthest from it, at 1 cm/s (a driver must take pushes at that speed as long as they last in wall
time: the sim runs with real_time). `check_reset_rules` needs a way to reset the world (the sim's
/sim/reset).
"""
import contextlib
import os
import shlex
import signal
import subprocess
import time

import numpy as np
import rclpy.duration
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image, JointState

from push_msgs.msg import PushCommand, PushResult
from push_perception.command_id import CommandIds

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
DRIVER_TOPICS = {'/push/mask': 'sensor_msgs/msg/Image',
                 '/push/camera_info': 'sensor_msgs/msg/CameraInfo',
                 '/push/camera_pose': 'geometry_msgs/msg/PoseStamped',
                 '/push/result': 'push_msgs/msg/PushResult',
                 '/joint_states': 'sensor_msgs/msg/JointState'}
WORKSPACE = 0.35


def start_driver(cmd: str, domain_id: int, env: dict | None = None) -> subprocess.Popen:
    """Start the driver command in its own process group on ROS_DOMAIN_ID `domain_id`."""
    full_env = {**os.environ, **(env or {}), 'ROS_DOMAIN_ID': str(domain_id)}
    return subprocess.Popen(shlex.split(cmd), env=full_env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, start_new_session=True)


def stop_driver(proc: subprocess.Popen, timeout: float = 10.0) -> str:
    """SIGINT, then SIGKILL, the driver's process group; returns its output."""
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return proc.stdout.read().decode(errors='replace') if proc.stdout else ''


class DriverProbe(Node):
    """Subscribes to the driver's topics, records what arrives, and sends commands."""

    def __init__(self, executor, context=None):
        super().__init__('driver_conformance_probe', context=context)
        self.executor_ = executor
        executor.add_node(self)
        self.masks, self.results, self.joint_times = [], [], []
        self.info = self.camera_pose = None
        self.create_subscription(Image, '/push/mask', self.masks.append, RELIABLE)
        self.create_subscription(PushResult, '/push/result', self.results.append, RELIABLE)
        self.create_subscription(CameraInfo, '/push/camera_info',
                                 lambda m: setattr(self, 'info', m), RELIABLE)
        self.create_subscription(PoseStamped, '/push/camera_pose',
                                 lambda m: setattr(self, 'camera_pose', m), LATCHED)
        self.create_subscription(JointState, '/joint_states', self._on_joints, 10)
        self.command_pub = self.create_publisher(PushCommand, '/push/command', RELIABLE)
        self.ids = CommandIds()

    def _on_joints(self, msg: JointState) -> None:
        self.joint_times.append((time.monotonic(), msg))

    def spin_until(self, predicate, timeout: float) -> bool:
        """Spin until predicate() is true or timeout seconds pass."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate():
                return True
            self.executor_.spin_once(timeout_sec=0.05)
        return bool(predicate())

    def command(self, start, end, speed: float = 0.0, goal_id: int = 0, age: float = 0.0,
                frame: str = 'table') -> PushCommand:
        """A PushCommand with a fresh id, stamped `age` seconds ago (negative: in the future)."""
        msg = PushCommand(id=self.ids.next(), goal_id=goal_id, speed=float(speed))
        msg.header.frame_id = frame
        msg.header.stamp = (self.get_clock().now()
                            - rclpy.duration.Duration(nanoseconds=int(age * 1e9))).to_msg()
        msg.start.x, msg.start.y = float(start[0]), float(start[1])
        msg.end.x, msg.end.y = float(end[0]), float(end[1])
        return msg

    def send(self, start, end, speed: float = 0.0, **fields) -> int:
        """Publish a PushCommand (fields as in command()); returns its id."""
        msg = self.command(start, end, speed, **fields)
        self.command_pub.publish(msg)
        return msg.id

    def result_for(self, cmd_id: int, timeout: float) -> PushResult:
        assert self.spin_until(lambda: any(r.id == cmd_id for r in self.results), timeout), \
            f'no PushResult for command {cmd_id} within {timeout} s'
        return next(r for r in self.results if r.id == cmd_id)

    def free_segment(self, length: float = 0.05):
        """A segment along +y in the workspace corner farthest from the object: touches nothing."""
        assert self.spin_until(lambda: self.masks and self.info and self.camera_pose, 10.0), \
            'no mask, camera_info or camera_pose'
        xy = self.object_xy(self.masks[-1])
        corner = -np.sign(xy + 1e-9) * (WORKSPACE - 0.03)
        start = (corner[0], corner[1] - length / 2)
        return start, (corner[0], corner[1] + length / 2)

    def object_xy(self, mask_msg: Image) -> np.ndarray:
        """The mask's centroid on the table (z = 0.02 m), from CameraInfo and camera_pose."""
        assert self.info is not None and self.camera_pose is not None
        data = np.frombuffer(bytes(mask_msg.data), np.uint8).reshape(mask_msg.height,
                                                                     mask_msg.step)
        v, u = np.nonzero(data[:, :mask_msg.width])
        assert len(u), 'the mask is empty: put an object in view'
        ray = np.linalg.solve(np.asarray(self.info.k).reshape(3, 3), [u.mean(), v.mean(), 1.0])
        q = self.camera_pose.pose.orientation
        x, y, z, w = q.x, q.y, q.z, q.w
        rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        p = self.camera_pose.pose.position
        origin, direction = np.array([p.x, p.y, p.z]), rot @ ray
        t = (0.02 - origin[2]) / direction[2]
        return (origin + t * direction)[:2]


@contextlib.contextmanager
def probed_driver(cmd: str, domain_id: int, env: dict | None = None, setup=None):
    """Start the driver, a DriverProbe on its domain (setup(probe) may add subscriptions), wait for
    its topics; yields (probe, process) and stops both afterwards, printing the driver's last output."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    proc = start_driver(cmd, domain_id, env=env)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    executor = SingleThreadedExecutor(context=context)
    probe = DriverProbe(executor, context=context)
    if setup is not None:
        setup(probe)
    try:
        check_topics(probe, timeout=30.0)
        yield probe, proc
    finally:
        probe.destroy_node()
        executor.shutdown()
        rclpy.shutdown(context=context)
        print(stop_driver(proc)[-3000:])


def check_topics(probe: DriverProbe, timeout: float = 10.0) -> None:
    """Every contract topic exists with its type, and /push/command has a subscriber."""
    def present():
        types = dict(probe.get_topic_names_and_types())
        return all(t in types.get(n, []) for n, t in DRIVER_TOPICS.items())
    assert probe.spin_until(present, timeout), \
        f'missing topics: {DRIVER_TOPICS} vs {dict(probe.get_topic_names_and_types())}'
    assert probe.spin_until(lambda: probe.count_subscribers('/push/command') >= 1, timeout), \
        'nobody subscribes to /push/command'
    subs = probe.get_subscriptions_info_by_topic('/push/command')
    assert any(s.topic_type == 'push_msgs/msg/PushCommand' for s in subs)


def check_qos(probe: DriverProbe, timeout: float = 10.0) -> None:
    """Results and commands reliable; camera_pose TRANSIENT_LOCAL."""
    probe.spin_until(lambda: all(probe.get_publishers_info_by_topic(t) for t in
                                 ('/push/result', '/push/mask', '/push/camera_pose'))
                     and any(s.node_name != probe.get_name()
                             for s in probe.get_subscriptions_info_by_topic('/push/command')), timeout)
    for topic in ('/push/result', '/push/mask'):
        pubs = probe.get_publishers_info_by_topic(topic)
        assert pubs and all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE
                            for p in pubs), f'{topic} publishers must be reliable'
    subs = [s for s in probe.get_subscriptions_info_by_topic('/push/command')
            if s.node_name != probe.get_name()]
    assert subs and all(s.qos_profile.reliability == ReliabilityPolicy.RELIABLE for s in subs), \
        '/push/command subscription must be reliable'
    pubs = probe.get_publishers_info_by_topic('/push/camera_pose')
    assert pubs and all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                        for p in pubs), '/push/camera_pose must be TRANSIENT_LOCAL (latched)'


def check_latched_camera_pose(probe: DriverProbe, timeout: float = 5.0) -> None:
    """A subscriber that joins late still gets exactly one camera pose (depth 1)."""
    got = []
    sub = probe.create_subscription(PoseStamped, '/push/camera_pose', got.append, LATCHED)
    try:
        assert probe.spin_until(lambda: got, timeout), 'late subscriber got no camera pose'
        probe.spin_until(lambda: len(got) > 1, 1.0)
        assert len(got) == 1, f'late subscriber got {len(got)} camera poses, expected 1'
        assert got[0].header.frame_id == 'table'
    finally:
        probe.destroy_subscription(sub)


def check_mask_and_camera(probe: DriverProbe, timeout: float = 10.0) -> None:
    """Masks are mono8, 0/255, of CameraInfo's size, and keep coming for late subscribers."""
    assert probe.spin_until(lambda: probe.masks and probe.info, timeout), 'no mask/camera_info'
    m, info = probe.masks[-1], probe.info
    assert m.encoding == 'mono8' and m.step >= m.width
    assert (m.width, m.height) == (info.width, info.height)
    values = set(np.unique(np.frombuffer(bytes(m.data), np.uint8)).tolist())
    assert values <= {0, 255} and 255 in values, f'mask values {values}'
    k = np.asarray(info.k).reshape(3, 3)
    assert k[0, 0] > 0 and k[1, 1] > 0 and k[2, 2] == 1.0
    n = len(probe.masks)
    assert probe.spin_until(lambda: len(probe.masks) > n, 3.0), 'masks are not republished'


def check_joint_states(probe: DriverProbe, min_rate: float = 10.0) -> None:
    """Six named joints at >= min_rate Hz."""
    probe.joint_times.clear()
    probe.spin_until(lambda: False, 2.0)
    times = [t for t, _ in probe.joint_times]
    assert len(times) >= 2, 'no /joint_states'
    rate = (len(times) - 1) / (times[-1] - times[0])
    assert rate >= min_rate, f'/joint_states at {rate:.1f} Hz < {min_rate} Hz'
    msg = probe.joint_times[-1][1]
    assert len(msg.name) == 6 and len(msg.position) == 6, msg.name


def check_push_moves_object(probe: DriverProbe, timeout: float = 60.0) -> None:
    """A push through the object along +x: EXECUTED, its mask arrives, the object moved."""
    assert probe.spin_until(lambda: probe.masks, 10.0)
    before = probe.object_xy(probe.masks[-1])
    start = (max(before[0] - 0.12, -WORKSPACE + 0.01), before[1])
    end = (before[0] + 0.01, before[1])
    command = probe.command(start, end, goal_id=77)
    probe.command_pub.publish(command)
    result = probe.result_for(command.id, timeout)
    assert result.status == PushResult.EXECUTED, result.reason
    assert result.goal_id == 77 and result.command_stamp == command.header.stamp, \
        'PushResult must echo PushCommand.goal_id and header.stamp'
    assert not result.world_reset
    stamp = result.mask_stamp

    def after_mask():
        return next((m for m in probe.masks if m.header.stamp == stamp), None)
    assert probe.spin_until(lambda: after_mask() is not None, 10.0), \
        'no /push/mask with the stamp PushResult.mask_stamp'
    moved = probe.object_xy(after_mask()) - before
    assert moved[0] > 0.01, f'object moved {moved} m, expected > 1 cm along +x'


def check_rejections(probe: DriverProbe, proc, timeout: float = 30.0) -> None:
    """Malformed commands: one REJECTED result each, with a reason; the driver stays up."""
    bad = {'NaN': ((float('nan'), 0.0), (0.1, 0.0)),
           'zero length': ((0.3, 0.3), (0.3, 0.3)),
           'outside the workspace': ((0.0, 0.3), (0.0, 0.9))}
    ids = {probe.send(s, e): name for name, (s, e) in bad.items()}
    for cmd_id, name in ids.items():
        r = probe.result_for(cmd_id, timeout)
        assert r.status == PushResult.REJECTED, f'{name}: status {r.status}'
        assert r.reason.strip(), f'{name}: rejection without a reason'
    probe.spin_until(lambda: False, 0.5)
    for cmd_id in ids:
        assert sum(r.id == cmd_id for r in probe.results) == 1, 'more than one result'
    assert proc is None or proc.poll() is None, 'the driver died'


def check_no_truth_under_push(probe: DriverProbe) -> None:
    """Nothing under /push/ but the contract's driver topics is published by the driver."""
    allowed = set(DRIVER_TOPICS) | {'/push/command'}
    extra = []
    for name, _ in probe.get_topic_names_and_types():
        if name.startswith('/push/') and name not in allowed:
            pubs = [p for p in probe.get_publishers_info_by_topic(name)
                    if p.node_name != probe.get_name()]
            if pubs:
                extra.append(name)
    assert not extra, f'the driver publishes non-contract topics under /push/: {extra}'


def check_stale_commands(probe: DriverProbe, max_age: float, timeout: float = 30.0) -> None:
    """Commands older than the driver's max command age, stamped in the future, unstamped or in
    another frame than `table`: each REJECTED with a reason (world_reset only if the old one
    predates a reset, e.g. the driver's start)."""
    start, end = probe.free_segment()
    zero = probe.command(start, end)
    zero.header.stamp.sec = zero.header.stamp.nanosec = 0
    cases = {'old': probe.command(start, end, age=max_age + 2.0),
             'future': probe.command(start, end, age=-(max_age + 10.0)),
             'unstamped': zero,
             'frame map': probe.command(start, end, frame='map')}
    for msg in cases.values():
        probe.command_pub.publish(msg)
    for name, msg in cases.items():
        r = probe.result_for(msg.id, timeout)
        assert r.status == PushResult.REJECTED, f'{name}: status {r.status}, {r.reason}'
        assert r.reason.strip(), f'{name}: rejection without a reason'
        assert name == 'old' or not r.world_reset, f'{name}: world_reset set without a reset'
    fresh = probe.result_for(probe.send(start, end), timeout)
    assert fresh.status == PushResult.EXECUTED, f'a fresh command after them: {fresh.reason}'


def check_queue_overflow(probe: DriverProbe, depth: int, timeout: float = 120.0) -> None:
    """A burst of depth + 4 slow pushes: one result each; at most depth + 1 (the queue and the one
    in flight) are executed, in the order sent; the others are REJECTED naming the full queue."""
    start, end = probe.free_segment(0.02)
    ids = [probe.send(start, end, speed=0.01) for _ in range(depth + 4)]     # 2 s each
    results = [probe.result_for(i, timeout) for i in ids]
    executed = [r.id for r in results if r.status == PushResult.EXECUTED]
    refused = [r for r in results if r.status != PushResult.EXECUTED]
    assert len(executed) <= depth + 1, f'{len(executed)} executed from a queue of depth {depth}'
    assert refused and all(r.status == PushResult.REJECTED and 'queue' in r.reason for r in refused), \
        [(r.status, r.reason) for r in refused]
    order = [r.id for r in sorted(probe.results, key=lambda r: (r.header.stamp.sec,
                                                                 r.header.stamp.nanosec))]
    assert [i for i in order if i in executed] == executed, 'executed out of order'
    probe.spin_until(lambda: False, 0.5)
    assert all(sum(r.id == i for r in probe.results) == 1 for i in ids), 'more than one result'


def check_reset_rules(probe: DriverProbe, reset, timeout: float = 60.0) -> None:
    """`reset(probe)` returns a future that completes when the world was reset. A command stamped
    before a reset is REJECTED with world_reset set, whether it arrives after the reset or was
    waiting in the queue while the reset happened; a fresh command afterwards executes."""
    start, end = probe.free_segment(0.04)
    before = probe.command(start, end)
    future = reset(probe)
    assert probe.spin_until(future.done, timeout), 'the reset did not finish'
    probe.command_pub.publish(before)
    late = probe.result_for(before.id, timeout)
    assert late.status == PushResult.REJECTED and late.world_reset and late.reason, \
        f'stale command after a reset: status {late.status}, {late.reason!r}'

    start, end = probe.free_segment(0.02)
    running = probe.send(start, end, speed=0.01)           # 2 s of pushing
    waiting = probe.send(start, end, speed=0.01)
    future = reset(probe)
    assert probe.spin_until(future.done, timeout), 'the reset did not finish'
    queued = probe.result_for(waiting, timeout)
    assert queued.status == PushResult.REJECTED and queued.world_reset, \
        f'a command queued across a reset: status {queued.status}, {queued.reason!r}'
    first = probe.result_for(running, timeout)
    assert first.world_reset == (first.status == PushResult.REJECTED), first

    start, end = probe.free_segment(0.04)
    fresh = probe.result_for(probe.send(start, end), timeout)
    assert fresh.status == PushResult.EXECUTED and not fresh.world_reset, fresh.reason


class DriverConformance:
    """Every check as a pytest test: subclass it as `TestConformance` in a test module with a
    module-scoped `driver` fixture ((probe, driver process)), and set QUEUE_DEPTH, MAX_AGE and
    `reset(probe)` (a future of a ResetEpisode call) for the driver under test."""
    QUEUE_DEPTH: int
    MAX_AGE: float

    def reset(self, probe):
        raise NotImplementedError

    def test_qos(self, driver):
        check_qos(driver[0])

    def test_latched_camera_pose(self, driver):
        check_latched_camera_pose(driver[0])

    def test_mask_and_camera(self, driver):
        check_mask_and_camera(driver[0])

    def test_joint_states(self, driver):
        check_joint_states(driver[0])

    def test_push_moves_object(self, driver):
        check_push_moves_object(driver[0])

    def test_rejections(self, driver):
        check_rejections(*driver)

    def test_stale_commands(self, driver):
        check_stale_commands(driver[0], self.MAX_AGE)

    def test_queue_overflow(self, driver):
        check_queue_overflow(driver[0], self.QUEUE_DEPTH)

    def test_reset_rules(self, driver):
        check_reset_rules(driver[0], self.reset)

    def test_no_truth_under_push(self, driver):
        check_no_truth_under_push(driver[0])
