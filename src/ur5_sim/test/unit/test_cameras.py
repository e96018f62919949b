"""Cameras: the renderer produces one 320x240 JPEG per camera from a world snapshot, the image
changes when the arm moves, and the renderer child process round-trips frames."""

import io

import numpy as np
import pytest
from PIL import Image

from ur5_sim.cameras import CameraProcess, CameraRenderer, default_cameras, snapshot
from ur5_sim.world import World


@pytest.fixture(scope='module')
def world():
    w = World()
    yield w
    w.close()


def test_renderer_jpegs_and_motion_changes_image(world):
    r = CameraRenderer(default_cameras(), 320, 240, 80)
    try:
        state = snapshot(world)
        imgs = r.render(state)
        assert len(imgs) == 3
        arrays = []
        for data in imgs:
            im = Image.open(io.BytesIO(data))
            assert im.format == 'JPEG' and im.size == (320, 240)
            arrays.append(np.asarray(im, dtype=float))
        # not a blank frame: the cell is visible (table colour somewhere, background elsewhere)
        assert all(a.std() > 10 for a in arrays)
        moved = dict(state, arm_q=[q + 0.5 for q in state['arm_q']])
        after = np.asarray(Image.open(io.BytesIO(r.render(moved)[0])), dtype=float)
        assert np.abs(after - arrays[0]).mean() > 0.5
    finally:
        r.close()


def test_intrinsics_from_fov():
    cam = default_cameras()[0]
    fx, fy, cx, cy = cam.intrinsics(320, 240)
    assert fx == fy and cx == pytest.approx(159.5) and cy == pytest.approx(119.5)
    assert 240 / 2 / fy == pytest.approx(np.tan(np.radians(cam.fov_y) / 2))


def test_camera_process_round_trip(world):
    proc = CameraProcess(default_cameras(), 160, 120, 70)
    try:
        assert proc.submit(1.5, snapshot(world))
        assert not proc.submit(2.0, snapshot(world))  # busy: frame dropped, not queued
        res = proc.receive(timeout=60.0)
        assert res is not None
        stamp, imgs = res
        assert stamp == 1.5 and len(imgs) == 3 and all(i[:2] == b'\xff\xd8' for i in imgs)
        assert proc.dropped == 1
    finally:
        proc.close()
    assert not proc.proc.is_alive()


def test_static_background_composite_equals_full_render(world):
    full = CameraRenderer(default_cameras(), 320, 240, 90, static_background=False)
    fast = CameraRenderer(default_cameras(), 320, 240, 90, static_background=True)
    try:
        state = snapshot(world)
        state = dict(state, arm_q=[q + 0.3 for q in state['arm_q']])  # arm in front of other parts
        for a, b in zip(full.render(state), fast.render(state)):
            ia = np.asarray(Image.open(io.BytesIO(a)), dtype=float)
            ib = np.asarray(Image.open(io.BytesIO(b)), dtype=float)
            assert np.abs(ia - ib).mean() < 0.05
    finally:
        full.close()
        fast.close()
