"""Frames: a mask with its object state, a stamp-matched buffer of them, and the PPE update from two.

The planner node pairs /push/mask with /push/object_state by stamp in a `FrameBuffer`; both the
PPE node and the in-process evaluator feed each executed push to a `PpeTracker` with `update_tracker`.
"""
from __future__ import annotations

import collections
from dataclasses import dataclass

import numpy as np

from push_perception.dataset_schema import CROP_RESOLUTION, CROP_SIZE
from push_perception.geometry import CameraModel, MaskState, first_contacts, table_crop


@dataclass
class Frame:
    """One observation: the mask and what perception says about it."""

    mask: np.ndarray
    state: MaskState
    stamp: int = 0             # nanoseconds (the mask's header stamp in the nodes)


class FrameBuffer:
    """The last `size` masks and object states, paired by stamp (nanoseconds), in arrival order."""

    def __init__(self, size: int = 16):
        self._masks: collections.OrderedDict[int, np.ndarray] = collections.OrderedDict()
        self._states: collections.OrderedDict[int, MaskState] = collections.OrderedDict()
        self._arrival: dict[int, int] = {}
        self._count = 0
        self._size = size

    @property
    def count(self) -> int:
        """How many masks have arrived so far (a position in arrival order)."""
        return self._count

    def _put(self, table, stamp: int, value) -> None:
        table[stamp] = value
        table.move_to_end(stamp)
        while len(table) > self._size:
            table.popitem(last=False)

    def add_mask(self, stamp: int, mask: np.ndarray) -> None:
        if stamp not in self._masks:
            self._count += 1
            self._arrival[stamp] = self._count
        self._put(self._masks, stamp, mask)
        self._arrival = {s: a for s, a in self._arrival.items() if s in self._masks}

    def add_state(self, stamp: int, state: MaskState) -> None:
        self._put(self._states, stamp, state)

    def get(self, stamp: int) -> Frame | None:
        """The frame of that stamp once both its mask and its state have arrived."""
        if stamp in self._masks and stamp in self._states:
            return Frame(self._masks[stamp], self._states[stamp], stamp)
        return None

    def first_from(self, stamp: int) -> Frame | None:
        """The oldest complete frame stamped `stamp` or later (the masks are best effort: the one
        of that stamp may never come)."""
        for s in sorted(self._masks):
            if s >= stamp and s in self._states:
                return self.get(s)
        return None

    def latest(self) -> Frame | None:
        """The newest complete frame."""
        for stamp in reversed(self._masks):
            frame = self.get(stamp)
            if frame is not None:
                return frame
        return None

    def latest_before(self, stamp: int) -> Frame | None:
        """The newest complete frame stamped before `stamp`."""
        for s in sorted(self._masks, reverse=True):
            if s < stamp and s in self._states:
                return self.get(s)
        return None

    def first_after(self, count: int) -> Frame | None:
        """The oldest complete frame whose mask arrived after arrival position `count`."""
        for stamp in self._masks:
            if self._arrival[stamp] > count and stamp in self._states:
                return self.get(stamp)
        return None


def update_tracker(tracker, camera: CameraModel, before: Frame, after: Frame, start, end) -> np.ndarray:
    """Feeds one executed push to a PpeTracker; returns its PCOM estimate after the push.

    Both crops are centred at the VCOM before the push; the contact is the push's first contact
    with the contour before it (the pusher centre's end point when the segment misses).
    """
    vcom = before.state.vcom
    start, end = np.asarray(start, float), np.asarray(end, float)
    c = first_contacts(before.state.contour, before.state.normals, start[None], end[None])
    if c.touch[0]:
        contact, normal = c.point[0], c.normal[0]
    else:
        contact, normal = end, np.zeros(2)
    crop = table_crop(before.mask, camera, vcom, CROP_SIZE, CROP_RESOLUTION) > 0
    crop_next = table_crop(after.mask, camera, vcom, CROP_SIZE, CROP_RESOLUTION) > 0
    return tracker.update(crop, crop_next, np.concatenate([start, end]), vcom, after.state.vcom,
                          contact, normal)
