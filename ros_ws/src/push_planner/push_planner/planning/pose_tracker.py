"""The object's pose in `table` tracked from mask to mask: the VCOM and a continuous yaw.

Yaw 0 is the object's orientation in the first mask of a *track* (the reference). Every later
mask is compared with the reference (`relative_pose`, drift-free); of the rotations that fit
(two for a near-symmetric shape) the one nearest the last tracked yaw is kept, unwrapped, so a
turn of 200 deg reads 200 deg. A new track (yaw 0 again) starts when the object changed: a
different shape (area or best overlap with the reference), or a jump between two masks that no
push makes (the driver reset or replaced the object).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from push_perception.geometry import CameraModel, MaskState, relative_pose
from push_perception.transforms import wrap_angle


@dataclass(frozen=True)
class TrackerConfig:
    max_step: float = 0.12             # m: a larger VCOM jump between two masks is a reset
    max_turn_deg: float = 60.0         # a larger turn between two masks is a reset
    max_area_change: float = 0.15      # relative change of the area against the reference
    min_overlap: float = 0.75          # IoU with the reference at the best rotation


@dataclass(frozen=True)
class TrackedPose:
    x: float                           # VCOM (m, `table`)
    y: float
    yaw: float                         # rad since the track began (continuous, not wrapped)
    track: int                         # counts tracks: a new one after a reset or a new object
    ambiguous: bool                    # another rotation fits the reference nearly as well
    reason: str = ''                   # why this mask started a new track ('' if it did not)


class PoseTracker:
    """Feed every valid mask with `update`; `pose` is the latest tracked pose (None before any)."""

    def __init__(self, config: TrackerConfig | None = None):
        self.config = config or TrackerConfig()
        self.pose: TrackedPose | None = None
        self._reference: tuple[np.ndarray, float] | None = None    # (mask, area)
        self._last_mask: np.ndarray | None = None

    def update(self, mask: np.ndarray, state: MaskState, camera: CameraModel) -> TrackedPose | None:
        """The pose in this mask; None (and the track kept) when the mask shows no single object."""
        if not state.valid:
            return None
        if self.pose is not None and self._last_mask is not None and np.array_equal(mask, self._last_mask):
            self.pose = TrackedPose(float(state.vcom[0]), float(state.vcom[1]), self.pose.yaw,
                                    self.pose.track, self.pose.ambiguous)
            return self.pose
        self._last_mask = mask
        reason = self._why_new_track(state)
        rel = None
        if not reason:
            try:
                rel = relative_pose(self._reference[0], mask, camera)
            except ValueError as err:
                reason = f'cannot compare with the reference mask: {err}'
        if not reason and rel.overlap < self.config.min_overlap:
            reason = f'another shape (overlap {rel.overlap:.2f} with the reference)'
        if not reason:
            yaw, ambiguous = self._nearest_yaw(rel)
            if abs(yaw - self.pose.yaw) > math.radians(self.config.max_turn_deg):
                reason = f'turned {math.degrees(yaw - self.pose.yaw):.0f} deg between two masks'
        if reason:
            return self._start(mask, state, reason)
        self.pose = TrackedPose(float(state.vcom[0]), float(state.vcom[1]), yaw, self.pose.track, ambiguous)
        return self.pose

    def _why_new_track(self, state: MaskState) -> str:
        if self.pose is None:
            return 'first mask'
        step = math.hypot(state.vcom[0] - self.pose.x, state.vcom[1] - self.pose.y)
        if step > self.config.max_step:
            return f'the object jumped {step * 100:.1f} cm between two masks'
        change = abs(state.area - self._reference[1]) / self._reference[1]
        if change > self.config.max_area_change:
            return f'the area changed by {change * 100:.0f} %'
        return ''

    def _nearest_yaw(self, rel) -> tuple[float, bool]:
        """Of the rotations that fit, the one nearest the last yaw, unwrapped next to it."""
        last = self.pose.yaw
        options = [rel.dyaw, rel.second_dyaw] if rel.ambiguous else [rel.dyaw]
        steps = [wrap_angle(a - last) for a in options]
        return last + min(steps, key=abs), bool(rel.ambiguous)

    def _start(self, mask: np.ndarray, state: MaskState, reason: str) -> TrackedPose:
        self._reference = (mask, float(state.area))
        track = 1 if self.pose is None else self.pose.track + 1
        self.pose = TrackedPose(float(state.vcom[0]), float(state.vcom[1]), 0.0, track, False, reason)
        return self.pose
