"""The memoised mask analysis (blobs, VCOMs, centred crops) gives exactly what a fresh one gives."""
import numpy as np
import pytest

from perception_synthetic import L_SHAPE, RECT, TRIANGLE, camera, place, polygon_mask
from push_perception import geometry
from push_perception.geometry import mask_state, register_near, relative_pose

CAM = camera()


def _masks():
    """Masks of three shapes at several poses, some touching the crop edges."""
    poses = [(0.0, 0.0, 0.0), (0.05, -0.03, 0.7), (-0.1, 0.12, 2.9), (0.2, 0.2, -1.3)]
    return [polygon_mask(CAM, place(shape, *pose)) for shape in (L_SHAPE, RECT, TRIANGLE)
            for pose in poses]


def _analysis(a, b):
    return mask_state(a, CAM), relative_pose(a, b, CAM), register_near(b, a, CAM, 0.3)


def _pairs(masks):
    return list(zip(masks, masks[1:] + masks[:1]))


def _same(x, y) -> bool:
    if hasattr(x, '__dataclass_fields__'):
        return all(_same(getattr(x, k), getattr(y, k)) for k in x.__dataclass_fields__)
    if isinstance(x, tuple):
        return all(_same(p, q) for p, q in zip(x, y))
    if isinstance(x, np.ndarray):
        return np.array_equal(x, y, equal_nan=True)
    return x == y


def test_memoised_analyses_equal_fresh_ones(monkeypatch):
    masks = _masks()
    [_analysis(a, b) for a, b in _pairs(masks)]
    warm = [_analysis(a, b) for a, b in _pairs(masks)]      # hits the memo throughout
    for (a, b), want in zip(_pairs(masks), warm):
        monkeypatch.setattr(geometry, '_memo', geometry._Memo())
        assert _same(_analysis(a, b), want)
    # A mask changed in place is analysed again: the memo is keyed by content, not identity.
    mask = masks[0].copy()
    before = mask_state(mask, CAM)
    top = np.nonzero(mask)[0].min()
    mask[top:top + 4] = 0                               # the blob loses its top rows
    monkeypatch.setattr(geometry, '_memo', geometry._Memo())
    fresh = mask_state(mask.copy(), CAM)
    monkeypatch.undo()
    assert _same(mask_state(mask, CAM), fresh) and not _same(fresh, before)


def test_memo_keeps_its_values_from_callers():
    mask = _masks()[1]
    state = mask_state(mask, CAM)
    state.vcom[:] = 99.0                                # the caller's copy, not the memo's
    assert np.all(mask_state(mask, CAM).vcom < 1.0)
    blob, _, _ = geometry._single_blob(mask, 20)
    with pytest.raises(ValueError):
        blob[0, 0] = True                               # shared: read-only


def test_memo_forgets_the_oldest_entries():
    memo = geometry._Memo(size=2)
    calls = []
    for key in ('a', 'b', 'a', 'c', 'a', 'b'):
        memo.get(key, lambda key=key: calls.append(key) or key.upper())
    assert calls == ['a', 'b', 'c', 'b']              # 'a' kept by its use, 'b' evicted by 'c'


def test_empty_and_split_masks_are_still_refused():
    empty = mask_state(np.zeros((256, 256), np.uint8), CAM)
    assert not empty.valid and empty.reason == 'empty mask: no blob of at least 20 px (largest 0 px)'
    two = _masks()[0] | polygon_mask(CAM, place(RECT, 0.2, -0.2, 0.0))
    split = mask_state(two, CAM)
    assert not split.valid and split.blob_count == 2
