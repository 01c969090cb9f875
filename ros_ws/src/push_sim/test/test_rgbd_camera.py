"""The D435-like camera (rgbd_camera) and the ChArUco board (charuco_board), without ROS."""
import cv2
import numpy as np
import pybullet as pb
import pytest

from push_perception import charuco_frame
from push_perception.ros_io import depth_to_image, image_to_depth
from push_sim import objects, rgbd_camera
from push_sim.charuco_board import LIFT, CharucoBoardBody
from push_sim.rgbd_camera import DepthNoise, RgbdCamera, camera_pose
from push_sim.world import PushWorld


def _rotation(quaternion) -> np.ndarray:
    return np.asarray(pb.getMatrixFromQuaternion(quaternion)).reshape(3, 3)


@pytest.fixture
def client():
    c = pb.connect(pb.DIRECT)
    yield c
    pb.disconnect(c)


def _flat_box(client, xy, half, top, thickness=None, yaw=0.0) -> int:
    """A visual-only box with its top face at height `top`, standing on the table (or `thickness`
    thick: a thin one hardly shows its sides)."""
    thickness = top if thickness is None else thickness
    vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=(half[0], half[1], thickness / 2),
                               rgbaColor=(0.2, 0.4, 0.9, 1.0), physicsClientId=client)
    return pb.createMultiBody(0.0, -1, vis, (xy[0], xy[1], top - thickness / 2),
                              pb.getQuaternionFromEuler((0, 0, yaw)), physicsClientId=client)


def test_pose_perturbation_is_deterministic_and_bounded():
    nominal_position, nominal = camera_pose(-1)
    assert nominal_position == (0.0, 0.0, rgbd_camera.CAMERA_HEIGHT)
    poses = [camera_pose(seed) for seed in range(50)]
    assert poses == [camera_pose(seed) for seed in range(50)]
    assert len(set(poses)) == 50
    for position, quaternion in poses:
        offset = np.linalg.norm(np.subtract(position, nominal_position))
        assert 0.01 - 1e-9 <= offset <= 0.03 + 1e-9
        rotation = _rotation(quaternion)
        tilt = np.degrees(np.arccos(-rotation[2, 2]))         # optical z vs table down
        assert 2.0 - 1e-4 <= tilt <= 4.0 + 1e-4
        x_axis = rotation[:2, 0] / np.linalg.norm(rotation[:2, 0])
        assert abs(np.degrees(np.arctan2(x_axis[1], x_axis[0]))) < 2.0 + 0.2  # + the tilt's share
        assert abs(np.linalg.norm(quaternion) - 1) < 1e-12


def test_the_object_workspace_and_the_board_are_in_view_from_every_pose():
    a = np.linspace(0, 2 * np.pi, 36, endpoint=False)
    edge = np.linspace(-0.25, 0.25, 11)
    centres = [(x, y) for x in edge for y in edge if max(abs(x), abs(y)) == 0.25]
    points = np.array([(x + 0.09 * np.cos(t), y + 0.09 * np.sin(t), z)
                       for x, y in centres for t in a for z in (0.0, 0.05)])
    board = CharucoBoardBody()
    hx, hy = board.half_size
    corners = np.array([(sx * hx, sy * hy, 0.0) for sx in (-1, 1) for sy in (-1, 1)])
    for seed in range(500):
        camera = RgbdCamera(seed)
        for uv in (camera.project(points), camera.project(corners)):
            assert uv.min() >= 0 and np.all(uv.max(axis=0) <= (639, 479)), seed


def test_projection_matches_the_render_to_a_fraction_of_a_pixel(client):
    """Centroids of flat 10 cm squares in the segmentation buffer vs K and the true pose."""
    half, yaw = 0.05, 0.3
    grid = [(x, y) for x in (-0.45, -0.22, 0.0, 0.22, 0.45) for y in (-0.33, 0.0, 0.33)]
    boxes = {_flat_box(client, xy, (half, half), 0.002, 1e-4, yaw=yaw): xy for xy in grid}
    c, s = np.cos(yaw), np.sin(yaw)
    square = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * half @ np.array([[c, s], [-s, c]])
    for seed in (-1, 0, 3):
        camera = RgbdCamera(seed)
        frame = camera.render(client)
        errors = []
        for body, xy in boxes.items():
            v, u = np.nonzero(frame.segmentation == body)
            assert len(u) > 1000
            image = camera.project(np.c_[square + xy, np.full(4, 0.002)])
            errors.append(np.array([u.mean(), v.mean()]) - _centroid(image))
        # each centroid carries ~0.04 px of sampling noise; a convention error shifts them all
        assert np.abs(errors).max() < 0.15, (seed, errors)
        assert np.linalg.norm(np.mean(errors, axis=0)) < 0.03, (seed, np.mean(errors, axis=0))


def _centroid(polygon: np.ndarray) -> np.ndarray:
    """Area centroid of a simple polygon (N, 2)."""
    x, y = polygon.T
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    return np.array([((x + np.roll(x, -1)) * cross).sum(),
                     ((y + np.roll(y, -1)) * cross).sum()]) / (3 * cross.sum())


def test_true_depth_is_the_depth_along_the_optical_axis(client):
    """Back-projected depth lands on the table (drawn analytically) and on a platform drawn by the
    renderer, within 0.5 mm."""
    platform = _flat_box(client, (0.05, -0.03), (0.3, 0.25), 0.03, yaw=0.2)
    camera = RgbdCamera(2)
    frame = camera.render(client)
    points = _back_project(camera, frame.depth)
    on_platform = frame.segmentation == platform
    assert on_platform.sum() > 50000 and (~on_platform).sum() > 50000
    assert np.abs(points[on_platform][:, 2] - 0.03).max() < 5e-4
    assert np.abs(points[~on_platform][:, 2]).max() < 5e-4


def _back_project(camera: RgbdCamera, depth: np.ndarray) -> np.ndarray:
    """(h, w, 3) table points of a depth image (m along the optical axis)."""
    v, u = np.mgrid[0:480, 0:640]
    rays = np.stack([u, v, np.ones_like(u)], -1) @ np.linalg.inv(camera.K).T
    return (rays * depth[:, :, None]) @ camera.camera.rotation().T + camera.camera.position


def test_depth_noise_has_its_sigma_and_millimetre_steps(client):
    camera = RgbdCamera(1, noise_seed=4)
    depth = camera.render(client).depth
    exact = RgbdCamera(1, noise=False).depth_mm(depth)
    assert exact.dtype == np.uint16
    assert np.abs(exact / 1000.0 - depth).max() <= 0.0005 + 1e-9
    noisy = camera.depth_mm(depth)
    valid = noisy > 0
    assert 0.001 < 1 - valid.mean() < 0.004           # random dropouts only: no depth edges
    error = noisy[valid] / 1000.0 - depth[valid]
    sigma = np.sqrt(np.mean(camera.noise.sigma(depth[valid]) ** 2) + 1e-6 / 12)
    assert abs(error.mean()) < 2e-5
    assert error.std() == pytest.approx(sigma, rel=0.02)
    assert DepthNoise().sigma(1.25) == pytest.approx(0.0031, abs=5e-5)
    again = RgbdCamera(1, noise_seed=4)
    assert np.array_equal(again.depth_mm(depth), noisy)
    assert not np.array_equal(again.depth_mm(depth), noisy)   # a new draw per frame


def test_depth_edges_lose_readings(client):
    body = _flat_box(client, (0.1, 0.05), (0.05, 0.03), 0.04)
    camera = RgbdCamera(0)
    frame = camera.render(client, body)
    edges = rgbd_camera.edge_pixels(frame.depth, camera.noise.edge_jump)
    assert edges.sum() > 200
    missing = camera.depth_mm(frame.depth) == 0
    assert missing[edges].mean() == pytest.approx(0.5, abs=0.08)
    assert missing[~edges].mean() < 0.004


def test_depth_image_round_trip():
    depth = np.random.default_rng(0).integers(0, 3000, (48, 64)).astype(np.uint16)
    msg = depth_to_image(depth, None, 'camera_color_optical_frame')
    assert (msg.encoding, msg.step, msg.width, msg.height) == ('16UC1', 128, 64, 48)
    assert np.array_equal(image_to_depth(msg), depth)
    with pytest.raises(ValueError, match='uint16'):
        depth_to_image(depth.astype(float), None, 'x')


def test_the_mask_is_the_object_silhouette():
    world = PushWorld('fast')
    try:
        spec = objects.load_objects(objects.library_path('novel'))[0]
        world.reset(spec, (0.12, -0.08, 0.7))
        camera = RgbdCamera(3, noise=False)
        frame = camera.render(world.client, world.body)
        silhouette = np.zeros((480, 640), np.uint8)
        footprint = world.footprint()
        for part in _faces(footprint, spec.height):
            uv = camera.project(part)
            cv2.fillPoly(silhouette, [np.rint(uv * 256).astype(np.int32)], 255, shift=8)
        mask = frame.mask > 0
        assert set(np.unique(frame.mask)) == {0, 255}
        iou = (mask & (silhouette > 0)).sum() / (mask | (silhouette > 0)).sum()
        assert iou > 0.95
        colour = frame.colour[mask].mean(axis=0)
        table = frame.colour[~mask].mean(axis=0)
        assert np.abs(colour - table).max() > 60          # the object stands out in colour
        # the body rests on Bullet's collision margin, about 1 mm above the table
        bottom = pb.getBasePositionAndOrientation(world.body, physicsClientId=world.client)[0][2] \
            - spec.height / 2
        heights = _back_project(camera, frame.depth)[mask][:, 2] - bottom
        assert heights.min() > -5e-4 and heights.max() < spec.height + 5e-4
        assert np.median(heights) == pytest.approx(spec.height, abs=5e-4)   # mostly its top
    finally:
        world.close()


def _faces(footprint: np.ndarray, height: float):
    """The prism's faces as (N, 3) table polygons (top, bottom, sides)."""
    n = len(footprint)
    low, high = np.c_[footprint, np.zeros(n)], np.c_[footprint, np.full(n, height)]
    yield high
    yield low
    for i in range(n):
        j = (i + 1) % n
        yield np.array([low[i], low[j], high[j], high[i]])


def test_windowed_render_equals_a_full_render_with_the_arm_in_view():
    world = PushWorld('arm')
    try:
        world.reset(objects.load_objects(objects.library_path('novel'))[1], (-0.2, 0.2, 0.0))
        camera = RgbdCamera(2)
        frame = camera.render(world.client, world.body)
        assert (frame.segmentation == world.arm.body).sum() > 1000    # the shoulder, at the left
        _, _, _, _, seg = pb.getCameraImage(
            640, 480, camera.camera.view_matrix(),
            rgbd_camera.tiny_projection_matrix(camera.K, 640, 480), shadow=0,
            renderer=pb.ER_TINY_RENDERER, physicsClientId=world.client)
        assert np.array_equal(np.asarray(seg).reshape(480, 640), frame.segmentation)
    finally:
        world.close()


def test_the_board_is_detected_with_every_corner_where_the_pose_projects_it(client):
    board = CharucoBoardBody()
    board.add(client)
    detector = cv2.aruco.CharucoDetector(board.board)
    table_corners = board.corners_in_table()
    assert np.allclose(table_corners[:, :2].mean(axis=0), 0.0, atol=1e-6)
    T = charuco_frame.board_to_table()
    assert np.allclose(T[:3, :3] @ [0, 0, 1], [0, 0, -1])           # board z into the table
    for seed in (0, 4):
        camera = RgbdCamera(seed)
        frame = camera.render(client, board=board)
        corners, ids, _, _ = detector.detectBoard(cv2.cvtColor(frame.colour, cv2.COLOR_RGB2GRAY))
        assert ids is not None and len(ids) == len(table_corners), seed
        error = np.linalg.norm(corners.reshape(-1, 2) - camera.project(table_corners)[ids.ravel()],
                               axis=1)
        assert error.mean() < 0.15 and error.max() < 0.4, (seed, error.mean(), error.max())
        inside = np.abs(frame.depth - camera.plane_depth(LIFT)) < 1e-9
        assert inside.sum() > 80000                        # the board's depth: 0.3 mm up
    # the PyBullet body shows the same board where the camera draws it
    camera = RgbdCamera(0)
    _, _, rgba, _, _ = pb.getCameraImage(
        640, 480, camera.camera.view_matrix(),
        rgbd_camera.tiny_projection_matrix(camera.K, 640, 480), shadow=0,
        renderer=pb.ER_TINY_RENDERER, physicsClientId=client)
    grey = cv2.cvtColor(np.asarray(rgba, np.uint8).reshape(480, 640, 4)[:, :, :3],
                        cv2.COLOR_RGB2GRAY)
    corners, ids, _, _ = detector.detectBoard(grey)
    assert len(ids) == len(table_corners)
    offset = corners.reshape(-1, 2) - camera.project(table_corners)[ids.ravel()]
    assert np.linalg.norm(offset.mean(axis=0)) < 0.1 and np.abs(offset).max() < 1.0
    board.show(False)
    frame = camera.render(client, board=board)
    assert detector.detectBoard(cv2.cvtColor(frame.colour, cv2.COLOR_RGB2GRAY))[1] is None
    board.close()
