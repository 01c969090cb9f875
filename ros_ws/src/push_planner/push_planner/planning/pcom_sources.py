"""In-process PCOM sources for `episode_loop.run_episode`: the PPE's estimate, or the VCOM."""
from __future__ import annotations

import numpy as np

from push_perception.geometry import CameraModel
from push_planner.planning.frames import Frame, update_tracker


class VcomPcom:
    """The planner is told the VCOM (the no-PPE baseline)."""

    def reset(self, frame: Frame) -> np.ndarray:
        return np.asarray(frame.state.vcom, float)

    def update(self, before: Frame, after: Frame, start, end) -> np.ndarray:
        return np.asarray(after.state.vcom, float)


class TrackerPcom:
    """A PpeTracker's estimate, refined after every push; the VCOM before the first push."""

    def __init__(self, tracker, camera: CameraModel):
        self.tracker, self.camera = tracker, camera

    def reset(self, frame: Frame) -> np.ndarray:
        self.tracker.reset()
        return np.asarray(frame.state.vcom, float)

    def update(self, before: Frame, after: Frame, start, end) -> np.ndarray:
        return update_tracker(self.tracker, self.camera, before, after, start, end)
