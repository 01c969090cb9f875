"""The object's pose in `table` tracked from mask to mask: the VCOM and a continuous yaw.

Yaw 0 is the object's orientation in the first mask of a *track* (the reference). The yaw comes
from the episode's own tracker, `orientation.YawTracker`, on the track's reference: every mask
registered against the reference (drift-free) near the last yaw, unwrapped, so a turn of 200 deg
reads 200 deg, and the planner's /push/object_pose and an episode's orientation are the same
computation. A new track (yaw 0 again) starts when the object changed: a different shape (area or
best overlap with the reference), or a jump between two masks that no push makes (the driver
reset or replaced the object).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from push_perception.geometry import CameraModel, MaskState, register_near
from push_planner.planning.orientation import CONTINUOUS, YawTracker, symmetry_order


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
    ambiguous: bool                    # the shape is rotationally symmetric: its yaw is modulo that
    reason: str = ''                   # why this mask started a new track ('' if it did not)


class PoseTracker:
    """Feed every valid mask with `update`; `pose` is the latest tracked pose (None before any)."""

    def __init__(self, config: TrackerConfig | None = None):
        self.config = config or TrackerConfig()
        self.pose: TrackedPose | None = None
        self._yaw: YawTracker | None = None
        self._area = 0.0                   # the reference's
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
        if not reason:
            last = self._yaw.yaw
            try:
                yaw, overlap = self._register(mask, camera)
            except ValueError as err:
                reason = f'cannot compare with the reference mask: {err}'
            else:
                if overlap < self.config.min_overlap:
                    reason = f'another shape (overlap {overlap:.2f} with the reference)'
                elif abs(yaw - last) > math.radians(self.config.max_turn_deg):
                    reason = f'turned {math.degrees(yaw - last):.0f} deg between two masks'
        if reason:
            return self._start(mask, state, camera, reason)
        self.pose = TrackedPose(float(state.vcom[0]), float(state.vcom[1]), self._yaw.yaw, self.pose.track,
                                self._yaw.order != 1)
        return self.pose

    def _register(self, mask: np.ndarray, camera: CameraModel) -> tuple[float, float]:
        """(yaw, overlap with the reference) of this mask; a continuous shape keeps yaw 0."""
        if self._yaw.order == CONTINUOUS:
            return 0.0, register_near(self._yaw.reference, mask, camera, 0.0, 0.0)[1]
        return self._yaw.update(mask), self._yaw.overlap

    def _why_new_track(self, state: MaskState) -> str:
        if self.pose is None:
            return 'first mask'
        step = math.hypot(state.vcom[0] - self.pose.x, state.vcom[1] - self.pose.y)
        if step > self.config.max_step:
            return f'the object jumped {step * 100:.1f} cm between two masks'
        change = abs(state.area - self._area) / self._area
        if change > self.config.max_area_change:
            return f'the area changed by {change * 100:.0f} %'
        return ''

    def _start(self, mask: np.ndarray, state: MaskState, camera: CameraModel, reason: str) -> TrackedPose:
        self._yaw = YawTracker(camera, mask, symmetry_order(state, camera))
        self._area = float(state.area)
        track = 1 if self.pose is None else self.pose.track + 1
        self.pose = TrackedPose(float(state.vcom[0]), float(state.vcom[1]), 0.0, track, self._yaw.order != 1,
                                reason)
        return self.pose
