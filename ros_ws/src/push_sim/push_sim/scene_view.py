"""An RGB picture of the whole scene (UR10, pusher, object, table) from a 3/4 angle, for people:
the sim's `/sim/scene_image`. The perception camera (camera.py) stays the only input of the nodes.
"""
import numpy as np
import pybullet as pb

WIDTH, HEIGHT = 320, 240
EYE = (0.75, -1.25, 1.15)          # in front of the table, to the right of the robot, above
TARGET = (-0.25, 0.0, 0.40)        # between the robot base (-0.70, 0, 0) and the workspace
FOV_DEG = 45.0
TABLE_RGBA = (0.62, 0.52, 0.42, 1.0)
OBJECT_RGBA = (0.95, 0.55, 0.1, 1.0)


def render_scene(client: int, table: int, body: int | None, width: int = WIDTH,
                 height: int = HEIGHT) -> np.ndarray:
    """(height, width, 3) uint8 RGB image of the scene (PyBullet's CPU renderer). The table top,
    invisible to the perception camera, and the object get colours for this picture only."""
    hidden = pb.getVisualShapeData(table, physicsClientId=client)[0][7]
    pb.changeVisualShape(table, -1, rgbaColor=TABLE_RGBA, physicsClientId=client)
    if body is not None:
        pb.changeVisualShape(body, -1, rgbaColor=OBJECT_RGBA, physicsClientId=client)
    try:
        return _render(client, width, height)
    finally:
        pb.changeVisualShape(table, -1, rgbaColor=hidden, physicsClientId=client)


def _render(client: int, width: int, height: int) -> np.ndarray:
    view = pb.computeViewMatrix(EYE, TARGET, (0.0, 0.0, 1.0))
    projection = pb.computeProjectionMatrixFOV(FOV_DEG, width / height, 0.1, 5.0)
    _, _, rgba, _, _ = pb.getCameraImage(width, height, view, projection, shadow=1,
                                         lightDirection=(0.5, -0.8, 1.5),
                                         renderer=pb.ER_TINY_RENDERER, physicsClientId=client)
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()
