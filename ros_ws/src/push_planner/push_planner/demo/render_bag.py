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

from push_perception.cli import parse_strict
from push_perception.geometry import mask_state
from push_perception.ros_io import camera_model_from_msgs, image_to_mask, image_to_rgb
from push_perception.transforms import yaw_from_quaternion
from push_planner.demo.episode_render import EpisodeTrace, write_gif, write_plot
from push_planner.planning.goal import Goal, goal_mask
from push_planner.recording.bag import read_messages
from push_planner.recording.msgdefs import message_class

NAN2 = (math.nan, math.nan)


@dataclass
class BagEpisode:
    """What a recording's topics said about its last goal: an EpisodeTrace and the camera."""

    trace: EpisodeTrace = field(default_factory=EpisodeTrace)
    info: object = None
    camera_pose: object = None
    goal_mask: np.ndarray | None = None

    def camera(self):
        return camera_model_from_msgs(self.info, self.camera_pose)

    def on(self, topic: str, msg) -> None:
        trace = self.trace
        if topic == '/push/mask':
            trace.mask = image_to_mask(msg)
        elif topic == '/push/camera_info':
            self.info = msg
        elif topic == '/push/camera_pose':
            self.camera_pose = msg
        elif topic == '/push/status':
            trace.status = msg
        elif topic == '/push/pcom':
            trace.pcom = np.array([msg.point.x, msg.point.y])
        elif topic == '/sim/scene_image':
            trace.on_scene(image_to_rgb(msg))
        elif topic == '/push/command':
            trace.on_command((msg.start.x, msg.start.y), (msg.end.x, msg.end.y))
        elif topic == '/push/result':
            trace.on_result()
        elif topic == '/push/goal' and trace.mask is not None and self.info and self.camera_pose:
            q = msg.pose.orientation
            goal = Goal(msg.pose.position.x, msg.pose.position.y,
                        yaw_from_quaternion(q.x, q.y, q.z, q.w))
            camera = self.camera()
            self.goal_mask = goal_mask(trace.mask, mask_state(trace.mask, camera), camera, goal)
            trace.steps = []                   # a new goal: the episode starts again


def episode_from_bag(bag) -> BagEpisode:
    """The bag's messages, in order, fed into a BagEpisode."""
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
    args = parse_strict(parser, argv)
    bag = pathlib.Path(args.bag)
    try:
        ep = episode_from_bag(bag)
    except FileNotFoundError as error:
        print(f'render_bag: {error}', file=sys.stderr)
        return 1
    if ep.goal_mask is None:
        print(f'render_bag: {bag} holds no goal with a mask and camera before it', file=sys.stderr)
        return 1
    out = pathlib.Path(args.out or f'out/{bag.name}')
    out.parent.mkdir(parents=True, exist_ok=True)
    trace = ep.trace
    final = (trace.status.position_error, trace.status.orientation_error) if trace.status else NAN2
    frames = write_gif(out.with_suffix('.gif'), trace.steps, trace.mask, ep.goal_mask, ep.camera(),
                       final_scene=trace.scene)
    write_plot(out.with_suffix('.png'), trace.steps, final)
    print(f'render_bag: {len(trace.steps)} pushes -> {out.with_suffix(".gif")} ({frames} frames), '
          f'{out.with_suffix(".png")}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
