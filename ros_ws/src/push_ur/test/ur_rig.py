"""What push_ur's tests on the sim share: the nodes' environment and waiting for a driver."""
import os
import pathlib
import sys
import time

SRC = pathlib.Path(__file__).resolve().parents[2]
REPO = SRC.parents[1]
sys.path.insert(0, str(SRC / 'push_sim' / 'test'))
sys.path.insert(0, str(REPO / 'tests'))
import driver_conformance as dc  # noqa: E402
from ros_helpers import sim_env  # noqa: E402
from support.processes import ros_env  # noqa: E402


def env(domain_id: int) -> dict:
    """The environment of the sim and push_ur processes on `domain_id`."""
    paths = [str(SRC / 'push_ur'), sim_env()['PYTHONPATH']]
    return {**ros_env(domain_id), 'PYTHONPATH': os.pathsep.join(paths)}


def wait_ready(probe, topic: str = '/push/command', timeout: float = 150.0) -> None:
    """Until the driver on `topic` has compiled its kinematics and heard the robot and the
    camera: a command starting at the object's centroid is then REJECTED as on or too close to
    the object (nothing moves)."""
    from push_msgs.msg import PushCommand
    pub = probe.create_publisher(PushCommand, topic, dc.RELIABLE)
    end = time.monotonic() + timeout
    try:
        while time.monotonic() < end:
            if probe.masks and probe.info and probe.camera_pose:
                xy = probe.object_xy(probe.masks[-1])
                msg = probe.command(xy, (xy[0] + 0.05, xy[1]))
                pub.publish(msg)
                if probe.spin_until(lambda: any(r.id == msg.id and 'the pusher needs' in r.reason
                                                for r in probe.results), 2.0):
                    return
            else:
                probe.spin_until(lambda: False, 0.5)
        raise AssertionError(f'the driver on {topic} never got ready')
    finally:
        probe.destroy_publisher(pub)
