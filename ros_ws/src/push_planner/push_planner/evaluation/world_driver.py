"""The in-process driver of `episode_loop.run_episode`: pushes in a `push_sim.world.PushWorld`."""
from __future__ import annotations

import numpy as np

from push_perception.geometry import CameraModel, mask_state
from push_planner.planning.causes import CAUSE_REJECTED_PUSH, CAUSE_TIPPED_OVER
from push_planner.planning.episode_loop import PushReport
from push_planner.planning.frames import Frame


class WorldDriver:
    """Executes pushes in `world` and renders the mask after each, stamped by push count."""

    def __init__(self, world, camera: CameraModel):
        self.world, self.camera = world, camera
        self._stamp = 0

    def frame(self) -> Frame:
        """The current mask and its state."""
        mask = self.world.render_mask()
        return Frame(mask, mask_state(mask, self.camera), self._stamp)

    def push(self, start, end) -> PushReport:
        outcome = self.world.push(np.asarray(start, float), np.asarray(end, float))
        if not outcome.ok:
            from push_sim.world import MAX_TILT        # the world is loaded: no import cost
            tipped = self.world.tilt() > MAX_TILT       # the world refuses to push a tipped object
            return PushReport(False, problem=f'push rejected: {outcome.reason}',
                              cause=CAUSE_TIPPED_OVER if tipped else CAUSE_REJECTED_PUSH)
        self._stamp += 1
        return PushReport(True, self.frame(), contact=bool(outcome.contact_made))

    def stop(self) -> None:
        """Nothing to release in process."""


class OraclePcom:
    """The world's true PCOM (the oracle-pcom method)."""

    def __init__(self, world):
        self.world = world

    def reset(self, frame: Frame) -> np.ndarray:
        return np.asarray(self.world.true_pcom(), float)

    def update(self, before: Frame, after: Frame, start, end) -> np.ndarray:
        return np.asarray(self.world.true_pcom(), float)
