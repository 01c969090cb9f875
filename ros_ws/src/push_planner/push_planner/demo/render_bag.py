"""`ros2 run push_planner render_bag BAG`: the demo's GIF and plot from a recording.

    ros2 run push_planner render_bag bags/episode --out out/episode    # episode.gif, episode.png

It reads the bag as the demo reads the live topics: the mask before each /push/command, the
planner's /push/status, the PPE's /push/pcom, the goal of /push/goal and, when recorded, the
sim's RGB view /sim/scene_image beside the masks. The true PCOM is not on a topic (the demo asks
/sim/ground_truth), so a bag's GIF shows the estimate only.
"""
from __future__ import annotations

import argparse
import math
import pathlib
import sys
from dataclasses import dataclass, field

import numpy as np
from rclpy.serialization import deserialize_message

from push_perception.geometry import mask_state
from push_perception.ros_io import camera_model_from_msgs, image_to_mask, image_to_rgb
from push_planner.demo.episode_render import DemoStep, write_gif, write_plot
from push_planner.planning.goal import Goal, goal_mask
from push_planner.recording.bag import read_messages
from push_planner.recording.msgdefs import message_class
from push_perception.transforms import yaw_from_quaternion

NAN2 = (math.nan, math.nan)


@dataclass
class BagEpisode:
    """What the topics of a recording said about its (last) goal."""

    steps: list = field(default_factory=list)
    mask: np.ndarray | None = None
    info: object = None
    camera_pose: object = None
    status: object = None
    pcom: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    scene: np.ndarray | None = None
    goal: Goal | None = None
    goal_mask: np.ndarray | None = None

    def camera(self):
        return camera_model_from_msgs(self.info, self.camera_pose)

    def on(self, topic: str, msg) -> None:
        if topic == '/push/mask':
            self.mask = image_to_mask(msg)
        elif topic == '/push/camera_info':
            self.info = msg
        elif topic == '/push/camera_pose':
            self.camera_pose = msg
        elif topic == '/push/status':
            self.status = msg
        elif topic == '/push/pcom':
            self.pcom = np.array([msg.point.x, msg.point.y])
        elif topic == '/sim/scene_image':
            self.scene = image_to_rgb(msg)
        elif topic == '/push/goal' and self.mask is not None and self.info and self.camera_pose:
            q = msg.pose.orientation
            self.goal = Goal(msg.pose.position.x, msg.pose.position.y,
                             yaw_from_quaternion(q.x, q.y, q.z, q.w))
            camera = self.camera()
            self.goal_mask = goal_mask(self.mask, mask_state(self.mask, camera), camera, self.goal)
            self.steps = []
        elif topic == '/push/command' and self.mask is not None:
            s = self.status
            self.steps.append(DemoStep(
                self.mask.copy(), np.array([msg.start.x, msg.start.y]), np.array([msg.end.x, msg.end.y]),
                s.stage if s else 0, s.position_error if s else math.nan,
                s.orientation_error if s else math.nan, self.pcom.copy(), np.array(NAN2),
                None if self.scene is None else self.scene.copy()))


def episode_from_bag(bag) -> BagEpisode:
    """Replays the bag's messages, in order, into a BagEpisode."""
    episode, classes = BagEpisode(), {}
    for m in read_messages(bag):
        cls = classes.setdefault(m.type, message_class(m.type))
        try:
            episode.on(m.topic, deserialize_message(m.data, cls))
        except ValueError as error:          # a malformed image: skip it, say so
            print(f'render_bag: {m.topic} at {m.log_time_ns}: {error}', file=sys.stderr)
    return episode


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='render_bag', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('bag', help='bag directory (or its .mcap file)')
    parser.add_argument('--out', default=None, help='output stem (default out/<bag name>)')
    args = parser.parse_args(argv)
    bag = pathlib.Path(args.bag)
    try:
        ep = episode_from_bag(bag)
    except FileNotFoundError as error:
        print(f'render_bag: {error}', file=sys.stderr)
        return 1
    if ep.goal_mask is None or ep.mask is None:
        print(f'render_bag: {bag} holds no goal with a mask and camera before it', file=sys.stderr)
        return 1
    out = pathlib.Path(args.out or f'out/{bag.name}')
    out.parent.mkdir(parents=True, exist_ok=True)
    final = (ep.status.position_error, ep.status.orientation_error) if ep.status else NAN2
    frames = write_gif(out.with_suffix('.gif'), ep.steps, ep.mask, ep.goal_mask, ep.camera(),
                       final_scene=ep.scene)
    write_plot(out.with_suffix('.png'), ep.steps, final)
    print(f'render_bag: {len(ep.steps)} pushes -> {out.with_suffix(".gif")} ({frames} frames), '
          f'{out.with_suffix(".png")}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
