"""Hypothesis strategies for every message type the nodes subscribe to, biased toward trouble.

Numbers: NaN, +-inf, +-1e308, denormals, and plausible table values. Stamps: zero, now, hours or
years in the past or future, extreme int32 seconds and nanoseconds >= 1e9. Frames: `table`, other
known frames, empty and random text. Arrays: empty, short, mismatched and huge. Images: wrong
encodings, steps and data sizes. Bulk content (pixels, contour points) is built by numpy from a
drawn seed, so drawing stays fast.
"""
import math
import time

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, PointStamped, PoseStamped, Vector3
from hypothesis import strategies as st
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Header

from push_msgs.msg import ObjectState, PlannerStatus, PushCommand, PushResult

UINT32, UINT64 = 2 ** 32 - 1, 2 ** 64 - 1
FUZZ_TAG = 'fuzz:'   # starts the reason of fuzzed results and statuses, which the fuzzer also hears
SPECIAL = [math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, -0.0, 0.0]
numbers = st.one_of(st.floats(-0.4, 0.4), st.sampled_from(SPECIAL),
                    st.floats(allow_nan=True, allow_infinity=True))
texts = st.text(st.characters(blacklist_categories=('Cs',), blacklist_characters='\x00'), max_size=24)
frames = st.one_of(st.sampled_from(['table', 'table', '', 'map', 'camera_optical', 'world']), texts)
seeds = st.integers(0, UINT32)
sizes = st.one_of(st.integers(0, 300), st.sampled_from([0, 1, 256, 2048]))


@st.composite
def stamps(draw) -> Time:
    kind = draw(st.sampled_from(['zero', 'now', 'offset', 'extreme']))
    if kind == 'zero':
        return Time()
    if kind == 'extreme':
        return Time(sec=draw(st.integers(-2 ** 31, 2 ** 31 - 1)), nanosec=draw(st.integers(0, UINT32)))
    offset = 0.0 if kind == 'now' else draw(st.sampled_from([-1, 1])) * draw(
        st.sampled_from([0.5, 5.0, 60.0, 3600.0, 86400.0 * 365 * 20]))
    t = time.time() + offset
    return Time(sec=int(t), nanosec=int((t % 1) * 1e9))


@st.composite
def headers(draw) -> Header:
    return Header(stamp=draw(stamps()), frame_id=draw(frames))


@st.composite
def points(draw) -> Point:
    return Point(x=draw(numbers), y=draw(numbers), z=draw(numbers))


@st.composite
def images(draw) -> Image:
    height, width = draw(sizes), draw(sizes)
    if height * width > 1 << 22:
        height = (1 << 22) // max(width, 1)
    step = draw(st.sampled_from(['width', 'larger', 'smaller', 'zero', 'huge']))
    step = {'width': width, 'larger': width + 7, 'smaller': max(width - 1, 0), 'zero': 0,
            'huge': UINT32}[step]
    rng = np.random.default_rng(draw(seeds))
    content = draw(st.sampled_from(['blob', 'noise', 'gray', 'empty', 'full']))
    n = min(step * height, 1 << 22)
    length = draw(st.sampled_from(['exact', 'exact', 'short', 'long', 'none']))
    n = {'exact': n, 'short': n // 2, 'long': n + 100, 'none': 0}[length]
    if content == 'blob':
        data = np.zeros(n, np.uint8)
        lo = int(rng.integers(0, max(n, 1)))
        data[lo:lo + int(rng.integers(0, max(n // 4, 1)))] = 255
    elif content == 'noise':
        data = (rng.random(n) < 0.5).astype(np.uint8) * 255
    elif content == 'gray':
        data = rng.integers(0, 256, n, dtype=np.uint8)
    else:
        data = np.full(n, 255 if content == 'full' else 0, np.uint8)
    encoding = draw(st.one_of(st.sampled_from(['mono8', 'mono8', '8UC1', 'rgb8', 'mono16', '32FC1', '']),
                              texts))
    return Image(header=draw(headers()), height=height, width=width, encoding=encoding,
                 is_bigendian=draw(st.integers(0, 255)), step=step, data=data.tobytes())


@st.composite
def camera_infos(draw) -> CameraInfo:
    plausible = [500.0, 0.0, 127.5, 0.0, 500.0, 127.5, 0.0, 0.0, 1.0]
    k = draw(st.one_of(st.just(plausible), st.lists(numbers, min_size=9, max_size=9)))
    return CameraInfo(header=draw(headers()), height=draw(st.one_of(sizes, st.just(UINT32))),
                      width=draw(st.one_of(sizes, st.just(UINT32))),
                      distortion_model=draw(st.one_of(st.sampled_from(['plumb_bob', '']), texts)),
                      d=draw(st.lists(numbers, max_size=16)), k=k,
                      r=draw(st.lists(numbers, min_size=9, max_size=9)),
                      p=draw(st.lists(numbers, min_size=12, max_size=12)))


@st.composite
def poses(draw) -> PoseStamped:
    msg = PoseStamped(header=draw(headers()))
    msg.pose.position = draw(points())
    if draw(st.booleans()):
        yaw = draw(st.floats(-7.0, 7.0))
        msg.pose.orientation.z, msg.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    else:
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = (draw(numbers) for _ in range(4))
    return msg


@st.composite
def object_states(draw) -> ObjectState:
    n = draw(st.sampled_from([0, 1, 2, 3, 40, 400, 5000]))
    rng = np.random.default_rng(draw(seeds))
    angle = np.linspace(0, 2 * np.pi, n, endpoint=False)
    contour = np.c_[0.05 * np.cos(angle), 0.05 * np.sin(angle)] + rng.normal(0, 0.01, (n, 2))
    if draw(st.booleans()):
        contour[rng.random(n) < 0.1] = draw(st.sampled_from(SPECIAL))
    normals = n + draw(st.sampled_from([0, 0, -1, 3]))
    return ObjectState(header=draw(headers()), valid=draw(st.booleans()), reason=draw(texts),
                       blob_count=draw(st.integers(0, UINT32)), vcom=draw(points()),
                       vcom_u=draw(numbers), vcom_v=draw(numbers), area=draw(numbers),
                       contour=[Point(x=x, y=y) for x, y in contour.tolist()],
                       normals=[Vector3(x=1.0, y=0.0)] * max(normals, 0))    # one message, n times


@st.composite
def push_results(draw) -> PushResult:
    return PushResult(header=draw(headers()), id=draw(st.integers(0, UINT64)),
                      goal_id=draw(st.integers(0, UINT32)), command_stamp=draw(stamps()),
                      world_reset=draw(st.booleans()), status=draw(st.integers(0, 255)),
                      reason=FUZZ_TAG + draw(texts), start=draw(points()), end=draw(points()),
                      mask_stamp=draw(stamps()), duration=draw(numbers))


@st.composite
def push_commands(draw) -> PushCommand:
    return PushCommand(header=draw(headers()), id=draw(st.integers(0, UINT64)),
                       goal_id=draw(st.integers(0, UINT32)), start=draw(points()),
                       end=draw(points()), speed=draw(numbers))


@st.composite
def pcoms(draw) -> PointStamped:
    return PointStamped(header=draw(headers()), point=draw(points()))


@st.composite
def statuses(draw) -> PlannerStatus:
    msg = PlannerStatus(header=draw(headers()), goal_id=draw(st.integers(0, UINT32)),
                        stage=draw(st.integers(0, 255)), outcome=draw(st.integers(0, 255)),
                        reason=FUZZ_TAG + draw(texts), step=draw(st.integers(0, UINT32)),
                        total_steps=draw(st.integers(0, UINT32)), position_error=draw(numbers),
                        orientation_error=draw(numbers), orientation_ambiguous=draw(st.booleans()))
    msg.goal.x, msg.goal.y, msg.goal.theta = draw(numbers), draw(numbers), draw(numbers)
    return msg


# topic -> (message type, strategy); camera_pose is latched (TRANSIENT_LOCAL) on every node.
TOPICS = {'/push/command': (PushCommand, push_commands()),
          '/push/mask': (Image, images()),
          '/push/camera_info': (CameraInfo, camera_infos()),
          '/push/camera_pose': (PoseStamped, poses()),
          '/push/object_state': (ObjectState, object_states()),
          '/push/result': (PushResult, push_results()),
          '/push/pcom': (PointStamped, pcoms()),
          '/push/goal': (PoseStamped, poses()),
          '/push/status': (PlannerStatus, statuses())}
