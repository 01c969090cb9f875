"""Table calibration from rendered ChArUco boards (PyBullet TinyRenderer, 640x480, fx 615) with
noisy depth: the pose within 0.3 deg and 5 mm, workspace points within 1 mm (median) and 2 mm
(max); the plane fit; every error reason; the calibration file."""
import math

import cv2
import numpy as np
import pybullet as pb
import pytest

from push_perception import calibration_file, charuco_frame
from push_perception.charuco_calibration import (BoardSpec, CalibrationError, average_depth,
                                                 calibrate, depth_to_metres, fit_plane,
                                                 undistort_pixels, workspace_errors)

WIDTH, HEIGHT = 640, 480
K = np.array([[615.0, 0.0, 319.5], [0.0, 615.0, 239.5], [0.0, 0.0, 1.0]])
NEAR, FAR = 0.1, 3.0
TEXTURE_PX_PER_SQUARE = 200
SUPERSAMPLE = 3


def look_down(x, y, z, roll_deg=0.0, pitch_deg=0.0, yaw_deg=0.0) -> np.ndarray:
    """T_table_camera of a camera at (x, y, z) looking down (optical x = table x at yaw 0),
    tilted by roll/pitch about the table's x/y axes."""
    def rot(axis, deg):
        return cv2.Rodrigues(np.asarray(axis, float) * math.radians(deg))[0]
    T = np.eye(4)
    T[:3, :3] = rot([1, 0, 0], roll_deg) @ rot([0, 1, 0], pitch_deg) @ rot([0, 0, 1], yaw_deg) \
        @ np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = (x, y, z)
    return T


def gl_matrices(T_table_camera, K_true, width=WIDTH, height=HEIGHT):
    """OpenGL view and projection matrices whose TinyRenderer image is the pinhole K_true image
    of T_table_camera: pixel (u, v) (centre of the top-left pixel = (0, 0)) sees K^-1 [u, v, 1].
    Measured here: TinyRenderer samples the pixel at its integer corner, not its centre, so an
    OpenGL frustum with edges at -0.5 and W - 0.5 (push_sim.camera) renders the image shifted by
    (+0.5, -0.5) px; the frustum is built for cx - 0.5, cy + 0.5 to cancel that."""
    fx, fy = K_true[0, 0], K_true[1, 1]
    cx, cy = K_true[0, 2] - 0.5, K_true[1, 2] + 0.5
    R_gl = T_table_camera[:3, :3] @ np.diag([1.0, -1.0, -1.0])
    view = np.eye(4)
    view[:3, :3] = R_gl.T
    view[:3, 3] = -R_gl.T @ T_table_camera[:3, 3]
    proj = np.zeros((4, 4))
    proj[0, 0], proj[1, 1] = 2 * fx / width, 2 * fy / height
    proj[0, 2] = (width - 1 - 2 * cx) / width
    proj[1, 2] = -(height - 1 - 2 * cy) / height
    proj[2, 2] = -(FAR + NEAR) / (FAR - NEAR)
    proj[2, 3] = -2 * FAR * NEAR / (FAR - NEAR)
    proj[3, 2] = -1.0
    return view.T.flatten().tolist(), proj.T.flatten().tolist()


class BoardScene:
    """A PyBullet world with the default board lying on the table (a textured quad mesh whose
    texture coordinates span the whole board) and a grey table plane around it."""

    def __init__(self, texture_dir, board: BoardSpec = BoardSpec()):
        self.board = board
        nx, ny = board.squares
        L = board.square_length
        image = board.make().generateImage((nx * TEXTURE_PX_PER_SQUARE, ny * TEXTURE_PX_PER_SQUARE),
                                           marginSize=0)
        path = str(texture_dir / 'board.png')
        cv2.imwrite(path, image)
        self.client = pb.connect(pb.DIRECT)
        T = board.to_table()
        corners = np.array([[0, 0, 0], [nx * L, 0, 0], [nx * L, ny * L, 0], [0, ny * L, 0]], float)
        verts = (corners @ T[:3, :3].T + T[:3, 3]).tolist()
        uvs = [[0, 1], [1, 1], [1, 0], [0, 0]]      # texture v = 1 is the image's top row
        shape = pb.createVisualShape(pb.GEOM_MESH, vertices=verts, indices=[0, 2, 1, 0, 3, 2],
                                     uvs=uvs, normals=[[0, 0, 1]] * 4, physicsClientId=self.client)
        self.board_body = pb.createMultiBody(0, -1, shape, physicsClientId=self.client)
        texture = pb.loadTexture(path, physicsClientId=self.client)
        pb.changeVisualShape(self.board_body, -1, textureUniqueId=texture, rgbaColor=[1, 1, 1, 1],
                             physicsClientId=self.client)
        table = pb.createVisualShape(pb.GEOM_BOX, halfExtents=[0.6, 0.6, 0.01],
                                     rgbaColor=[0.55, 0.5, 0.45, 1], physicsClientId=self.client)
        pb.createMultiBody(0, -1, table, basePosition=[0, 0, -0.0101], physicsClientId=self.client)

    def render(self, T_table_camera, supersample=SUPERSAMPLE):
        """(rgb (h, w, 3) uint8, depth (h, w) metres, NaN where nothing is seen).
        The colour is rendered `supersample` times larger and area-averaged down, as a lens
        blurs: TinyRenderer does not anti-alias, and its stair-stepped edges would move
        axis-aligned corners by up to half a pixel."""
        s = supersample
        K_big = np.diag([s, s, 1.0]) @ K
        K_big[:2, 2] += (s - 1) / 2.0        # pixel u is the centre of the block s u .. s u + s - 1
        view, proj = gl_matrices(T_table_camera, K_big, s * WIDTH, s * HEIGHT)
        _, _, rgba, _, _ = pb.getCameraImage(s * WIDTH, s * HEIGHT, view, proj, shadow=0,
                                             renderer=pb.ER_TINY_RENDERER,
                                             physicsClientId=self.client)
        rgba = np.asarray(rgba, np.uint8).reshape(s * HEIGHT, s * WIDTH, 4)
        rgb = cv2.resize(rgba[:, :, :3], (WIDTH, HEIGHT), interpolation=cv2.INTER_AREA)
        view, proj = gl_matrices(T_table_camera, K)
        _, _, _, zbuf, _ = pb.getCameraImage(WIDTH, HEIGHT, view, proj, shadow=0,
                                             renderer=pb.ER_TINY_RENDERER,
                                             physicsClientId=self.client)
        zbuf = np.asarray(zbuf, float).reshape(HEIGHT, WIDTH)
        depth = FAR * NEAR / (FAR - (FAR - NEAR) * zbuf)
        depth[zbuf >= 1.0] = np.nan
        return rgb, depth

    def close(self):
        pb.disconnect(self.client)


def depth_frame(depth: np.ndarray, rng) -> np.ndarray:
    """A 16UC1 millimetre frame of a metre depth image with D435-like Gaussian noise
    (sigma = 0.8 mm + 1.5e-3 z^2: 3 mm at 1.25 m; 0 = no depth)."""
    mm = np.round((depth + rng.standard_normal(depth.shape) * (0.0008 + 0.0015 * depth ** 2)) * 1000.0)
    return np.where(np.isfinite(mm), mm, 0).astype(np.uint16)


@pytest.fixture(scope='module')
def scene(tmp_path_factory):
    s = BoardScene(tmp_path_factory.mktemp('charuco'))
    yield s
    s.close()


def angle_deg(R_a, R_b) -> float:
    return math.degrees(np.linalg.norm(cv2.Rodrigues(R_a @ R_b.T)[0]))


def true_corners(board: BoardSpec, T_table_camera):
    """Pinhole pixels of the board's chessboard corners, by id."""
    T_camera_board = np.linalg.inv(T_table_camera) @ board.to_table()
    p = board.make().getChessboardCorners() @ T_camera_board[:3, :3].T + T_camera_board[:3, 3]
    uv = p @ K.T
    return uv[:, :2] / uv[:, 2:]


def test_the_rendering_is_the_pinhole_image_of_K(scene):
    """The test's own truth: detected corners sit on the pinhole projection (no half-pixel shift)."""
    T = look_down(0.01, -0.02, 1.1, 2.0, -3.0, 10.0)
    rgb, _ = scene.render(T)
    corners, ids, _, _ = cv2.aruco.CharucoDetector(scene.board.make()).detectBoard(
        cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY))
    err = corners.reshape(-1, 2) - true_corners(scene.board, T)[ids.ravel()]
    assert len(ids) >= 40
    assert np.all(np.abs(err.mean(axis=0)) < 0.1), err.mean(axis=0)
    assert np.max(np.abs(err)) < 0.6


POSES = [                       # x, y, z (m), roll, pitch, yaw (deg) of the camera in table
    (0.0, 0.0, 1.25, 0.0, 0.0, 0.0),
    (0.03, -0.02, 1.22, 3.0, -2.0, 15.0),
    (-0.04, 0.05, 1.0, -4.0, 3.5, -30.0),
    (0.02, 0.03, 1.28, 2.5, 4.0, 95.0),
]


@pytest.mark.parametrize('pose', POSES, ids=[f'pose{i}' for i in range(len(POSES))])
def test_calibration_recovers_the_camera_pose(scene, pose):
    T_true = look_down(*pose)
    rng = np.random.default_rng(POSES.index(pose))
    rgb, depth = scene.render(T_true)
    result = calibrate(rgb, average_depth([depth_frame(depth, rng) for _ in range(3)]), K)
    T = result.T_table_camera
    assert angle_deg(T[:3, :3], T_true[:3, :3]) < 0.3
    assert np.linalg.norm(T[:3, 3] - T_true[:3, 3]) < 0.005
    err = workspace_errors(K, T_true, T)
    assert np.median(err) < 0.001 and np.max(err) < 0.002, (np.median(err), np.max(err))
    q = result.quality
    assert q['corners'] >= 30 and q['reprojection_rms_px'] < 0.5
    assert 0.0 < q['plane_rms_m'] < 0.003
    assert max(q['position_std_mm']) < 2.0 and max(q['rotation_std_deg']) < 0.1
    # the plane in the camera frame: n towards the camera, d = its distance to the table
    n_true = T_true[:3, :3].T @ np.array([0.0, 0.0, 1.0])
    assert math.degrees(math.acos(min(1.0, result.plane.normal @ n_true))) < 0.1
    assert result.plane.offset == pytest.approx(T_true[2, 3], abs=0.002)


def test_32fc1_depth_in_metres_is_taken(scene):
    T_true = look_down(0.02, 0.01, 1.2, 1.0, 2.0, 5.0)
    rgb, depth = scene.render(T_true)
    noisy = depth + np.random.default_rng(2).normal(0.0, 0.003, depth.shape)
    T = calibrate(rgb, noisy.astype(np.float32), K).T_table_camera
    assert np.linalg.norm(T[:3, 3] - T_true[:3, 3]) < 0.005


def test_the_plane_constraint_beats_the_free_pnp_on_noisy_corners(scene):
    """With a blurred, noisy image the free PnP's tilt and height trade off; the depth plane
    fixes them."""
    T_true = look_down(0.02, -0.01, 1.25, 2.0, -2.0, 20.0)
    rgb, depth = scene.render(T_true)
    rng = np.random.default_rng(3)
    depth = depth_frame(depth, rng)
    noisy = np.clip(cv2.GaussianBlur(rgb, (5, 5), 1.2) + rng.normal(0, 12, rgb.shape), 0, 255)
    result = calibrate(noisy.astype(np.uint8), depth, K)
    q = result.quality
    assert max(q['rotation_std_deg'][:2]) < max(q['pnp_rotation_std_deg'][:2]) / 3
    assert q['position_std_mm'][2] < q['pnp_position_std_mm'][2]
    assert angle_deg(result.T_table_camera[:3, :3], T_true[:3, :3]) < 0.3


def test_fit_plane_on_noisy_points_with_outliers():
    rng = np.random.default_rng(5)
    normal = np.array([0.05, -0.08, -1.0])
    normal /= np.linalg.norm(normal)            # towards the camera at the origin
    offset = 0.7
    e1 = np.cross(normal, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(normal, e1)
    ab = rng.uniform(-0.2, 0.2, (5000, 2))
    pts = -offset * normal + ab[:, :1] * e1 + ab[:, 1:] * e2 + rng.normal(0, 0.002, (5000, 1)) * normal
    pts[:1000] += rng.uniform(-0.1, 0.1, (1000, 3))       # 20 % outliers
    plane = fit_plane(pts)
    assert math.degrees(math.acos(min(1.0, plane.normal @ normal))) < 0.05
    assert plane.offset == pytest.approx(offset, abs=0.0003)
    assert plane.rms == pytest.approx(0.002, rel=0.2)
    assert 3800 < plane.inliers < 4300
    expected_tilt_std = 0.002 / (math.sqrt(4000) * 0.4 / math.sqrt(12))     # sigma / (sqrt(N) std_a)
    assert math.sqrt(plane.tilt_cov[0, 0]) == pytest.approx(expected_tilt_std, rel=0.3)
    assert plane.offset_std == pytest.approx(0.002 / math.sqrt(4000), rel=0.3)


def test_depth_conversion_and_averaging():
    mm = np.array([[0, 1000], [700, 0]], np.uint16)
    metres = depth_to_metres(mm)
    assert np.isnan(metres[0, 0]) and metres[0, 1] == 1.0 and metres[1, 0] == 0.7
    f32 = np.array([[np.nan, 1.0], [0.0, 2.0]], np.float32)
    assert np.isnan(depth_to_metres(f32)[1, 0])
    mean = average_depth([mm, np.array([[0, 1002], [0, 0]], np.uint16)])
    assert np.isnan(mean[0, 0]) and np.isnan(mean[1, 1])
    assert mean[0, 1] == pytest.approx(1.001) and mean[1, 0] == pytest.approx(0.7)
    with pytest.raises(CalibrationError, match='uint16 millimetres or float metres'):
        depth_to_metres(np.zeros((2, 2), np.int32))


def test_undistortion_maps_distorted_pixels_onto_the_pinhole():
    D = np.array([0.1, -0.05, 0.001, -0.002, 0.0])
    pts = np.array([[0.1, 0.05, 0.7], [-0.2, 0.1, 0.7], [0.15, -0.12, 0.75]])
    ideal = (pts @ K.T)[:, :2] / pts[:, 2:]
    distorted = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), K, D)[0].reshape(-1, 2)
    assert np.abs(distorted - ideal).max() > 1.0
    assert np.abs(undistort_pixels(distorted, K, D) - ideal).max() < 0.01
    assert np.array_equal(undistort_pixels(ideal, K, np.zeros(5)), ideal)


def test_a_distorted_image_is_calibrated_with_its_d(scene):
    """The rendered image and depth warped through a radial distortion: with the CameraInfo's D
    the pose is found as before; without it, it is not."""
    T_true = look_down(0.02, -0.01, 1.1, 2.0, 1.0, 12.0)
    rgb, depth = scene.render(T_true)
    D = np.array([0.12, -0.25, 0.0005, -0.0005, 0.1])
    v, u = np.mgrid[0:HEIGHT, 0:WIDTH].astype(np.float32)
    ideal = undistort_pixels(np.column_stack([u.ravel(), v.ravel()]), K, D).astype(np.float32)
    map_u, map_v = ideal[:, 0].reshape(HEIGHT, WIDTH), ideal[:, 1].reshape(HEIGHT, WIDTH)
    rgb_d = cv2.remap(rgb, map_u, map_v, cv2.INTER_LINEAR, borderValue=(255, 255, 255))
    depth_d = cv2.remap(depth_frame(depth, np.random.default_rng(6)), map_u, map_v, cv2.INTER_NEAREST)
    result = calibrate(rgb_d, depth_d, K, D)
    T = result.T_table_camera
    assert angle_deg(T[:3, :3], T_true[:3, :3]) < 0.3
    assert np.linalg.norm(T[:3, 3] - T_true[:3, 3]) < 0.005
    assert np.max(workspace_errors(K, T_true, T)) < 0.002
    ignored = calibrate(rgb_d, depth_d, K)
    assert ignored.quality['reprojection_rms_px'] > 5 * result.quality['reprojection_rms_px']
    assert (np.max(workspace_errors(K, T_true, ignored.T_table_camera))
            > 5 * np.max(workspace_errors(K, T_true, T)))


@pytest.fixture(scope='module')
def view(scene):
    T_true = look_down(0.01, 0.0, 1.2, 1.0, -1.0, 5.0)
    rgb, depth = scene.render(T_true)
    return T_true, rgb, depth_frame(depth, np.random.default_rng(4))


def test_error_no_board(view):
    _, rgb, depth = view
    with pytest.raises(CalibrationError, match='no ChArUco board found'):
        calibrate(np.full_like(rgb, 128), depth, K)


def test_error_too_few_corners(view):
    _, rgb, depth = view
    with pytest.raises(CalibrationError, match='too few board corners: .* at least 100 needed'):
        calibrate(rgb, depth, K, min_corners=100)
    covered = rgb.copy()
    covered[:, 200:] = 255                          # only a strip of the board in view
    with pytest.raises(CalibrationError, match='too few board corners'):
        calibrate(covered, depth, K, min_corners=20)


def test_error_depth_missing(view):
    _, rgb, depth = view
    with pytest.raises(CalibrationError, match='depth missing: 0 valid depth points'):
        calibrate(rgb, np.zeros_like(depth), K)
    with pytest.raises(CalibrationError, match='not aligned to the colour image'):
        calibrate(rgb, depth[:240], K)


def test_error_degenerate_plane(view):
    _, rgb, depth = view
    rng = np.random.default_rng(1)
    scattered = rng.uniform(300, 1500, depth.shape).astype(np.uint16)
    with pytest.raises(CalibrationError, match='degenerate plane'):
        calibrate(rgb, scattered, K)


def test_error_plane_disagrees_with_the_board(view):
    """A depth image of another plane (tilted 10 deg): not aligned, or the board is not flat."""
    _, rgb, _ = view
    v, u = np.mgrid[0:HEIGHT, 0:WIDTH]
    tilted = 1.2 / (1.0 + math.tan(math.radians(10.0)) * (u - K[0, 2]) / K[0, 0])
    with pytest.raises(CalibrationError, match='deg off the board pose'):
        calibrate(rgb, (tilted * 1000).astype(np.uint16), K)


def test_error_bad_board_spec(view):
    _, rgb, depth = view
    with pytest.raises(ValueError, match="unknown ArUco dictionary 'DICT_9X9_1'"):
        calibrate(rgb, depth, K, board=BoardSpec(dictionary='DICT_9X9_1'))
    with pytest.raises(ValueError, match='marker length'):
        calibrate(rgb, depth, K, board=BoardSpec(marker_length=0.06))


def test_another_board_is_not_taken_for_the_default(view):
    _, rgb, depth = view
    with pytest.raises(CalibrationError, match='no ChArUco board found'):
        calibrate(rgb, depth, K, board=BoardSpec(dictionary='DICT_4X4_50'))


def test_calibration_file_round_trip(tmp_path, view):
    T_true, rgb, depth = view
    result = calibrate(rgb, depth, K)
    base = np.eye(4)
    base[:3, :3] = np.diag([-1.0, -1.0, 1.0])
    base[:3, 3] = (-0.7, 0.0, 0.0)
    path = tmp_path / 'calibration.yaml'
    calibration_file.save_calibration(path, result.T_table_camera,
                                      (result.plane.normal, result.plane.offset),
                                      quality=result.quality, board=BoardSpec().as_dict(),
                                      robot_base=base, robot_base_fit={'rms_m': 0.001})
    data = calibration_file.load_calibration(path)
    T = calibration_file.pose_matrix(data['camera_pose']['position'], data['camera_pose']['orientation'])
    assert np.allclose(T, result.T_table_camera, atol=1e-9)
    B = calibration_file.pose_matrix(data['robot_base']['position'], data['robot_base']['orientation'])
    assert np.allclose(B, base, atol=1e-9) and data['robot_base']['rms_m'] == 0.001
    assert np.allclose(data['table_plane']['normal'], result.plane.normal)
    assert data['quality']['corners'] == result.quality['corners']
    assert data['board'] == {'squares': list(charuco_frame.SQUARES),
                             'square_length': charuco_frame.SQUARE_LENGTH,
                             'marker_length': charuco_frame.MARKER_LENGTH,
                             'dictionary': charuco_frame.DICTIONARY}


POSE_OK = 'camera_pose: {position: [0, 0, 1], orientation: [1, 0, 0, 0]}\n'
PLANE_OK = 'table_plane: {normal: [0, 0, 1], offset: 1}\n'


@pytest.mark.parametrize('text, reason', [
    ('[1, 2]', 'must be a YAML mapping'),
    ('camera_pose: {position: [0, 0, 1]}\n' + PLANE_OK, "camera_pose: missing 'orientation'"),
    ('camera_pose: {position: [0, 0], orientation: [1, 0, 0, 0]}\n' + PLANE_OK,
     "'position' must be a list of 3 finite numbers"),
    ('camera_pose: {position: [0, 0, 1], orientation: [1, 1, 0, 0]}\n' + PLANE_OK, 'not a unit quaternion'),
    (POSE_OK, "'table_plane' must be a mapping"),
    (POSE_OK + 'table_plane: {normal: [0, 0, 1], offset: x}', "'offset' must be a finite number"),
    (POSE_OK + 'table_plane: {normal: [0, 0, 2], offset: 1}', 'not a unit vector'),
    (POSE_OK + PLANE_OK + 'robot_base: {position: [0, 0, 0]}', "robot_base: missing 'orientation'"),
    (POSE_OK + PLANE_OK + 'board: {squares: [9], square_length: 0.05, marker_length: 0.037, '
     'dictionary: DICT_5X5_100}', "'squares' must be two integers"),
    ('camera_pose: [', 'not valid YAML'),
])
def test_a_malformed_calibration_file_is_refused_with_the_reason(tmp_path, text, reason):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ValueError, match=reason):
        calibration_file.load_calibration(path)


def test_a_missing_calibration_file_is_refused(tmp_path):
    with pytest.raises(ValueError, match='cannot read the calibration file'):
        calibration_file.load_calibration(tmp_path / 'none.yaml')
