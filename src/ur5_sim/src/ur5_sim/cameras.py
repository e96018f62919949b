"""Three fixed cameras around the cell, rendered off the physics thread (pure, no ROS).

`CameraRenderer` keeps its own pybullet DIRECT copy of the cell, poses it from a state snapshot
(arm joints, gripper joints, canister pose) and renders each camera with ER_TINY_RENDERER to JPEG
(pillow). `CameraProcess` runs a renderer in a child process (multiprocessing 'spawn'), so
rendering never takes the physics process's GIL: the simulator hands it a snapshot when the
previous frame set is done (frames are dropped, never queued) and collects JPEG bytes.

Camera poses are in `world` (z up, floor at 0, base_link at (0, 0, table_height)); the image
frame follows the ROS optical convention (z forward, x right, y down).
"""

import io
import math
import multiprocessing as mp
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CameraSpec:
    name: str
    eye: tuple  # m, world
    target: tuple  # m, world
    fov_y: float = 60.0  # deg
    up: tuple = (0.0, 0.0, 1.0)

    def intrinsics(self, width, height):
        """(fx, fy, cx, cy) in pixels of the pinhole model of this camera."""
        fy = (height / 2.0) / math.tan(math.radians(self.fov_y) / 2.0)
        return fy, fy, (width - 1) / 2.0, (height - 1) / 2.0


def default_cameras(table_height=0.75):
    """Like the paper's three webcams: front-right oblique, left side, high overview."""
    h = table_height
    return (
        CameraSpec('camera1', (1.45, -0.75, h + 0.65), (0.45, 0.05, h + 0.1)),
        CameraSpec('camera2', (0.45, 1.25, h + 0.45), (0.45, 0.0, h + 0.1)),
        CameraSpec('camera3', (0.2, -0.05, h + 1.6), (0.5, 0.05, h), fov_y=55.0),
    )


class CameraRenderer:
    """Renders the cameras for a snapshot of the cell state."""

    def __init__(self, cameras, width=320, height=240, jpeg_quality=80, world_kwargs=None, static_background=True):
        import pybullet as pb

        from ur5_sim.world import World

        self.pb = pb
        self.world = World(**(world_kwargs or {}))
        self.width, self.height = int(width), int(height)
        self.quality = int(jpeg_quality)
        self.cameras = tuple(cameras)
        c = self.world.cid
        self._views = [
            pb.computeViewMatrix(list(cam.eye), list(cam.target), list(cam.up), physicsClientId=c)
            for cam in self.cameras
        ]
        self._projs = [
            pb.computeProjectionMatrixFOV(cam.fov_y, self.width / self.height, 0.05, 6.0, physicsClientId=c)
            for cam in self.cameras
        ]
        # The software renderer's cost grows with covered pixels and the table covers many: render
        # the static part (table, robot base = the multibody's base link) once per camera, then
        # only the moving links + canister each frame and composite by depth.
        self._static = None
        if static_background:
            w = self.world
            moving = list(range(pb.getNumJoints(w.robot, physicsClientId=c)))
            colours = {}  # (body, link) -> colours of its visual shapes, in shape order
            for body in (w.robot, w.can):
                for d in pb.getVisualShapeData(body, physicsClientId=c):
                    colours.setdefault((d[0], d[1]), []).append(d[7])
            self._set_alpha([(w.robot, i) for i in moving] + [(w.can, -1)], colours, 0.0)
            self._static = [self._raw(v, p) for v, p in zip(self._views, self._projs)]
            self._set_alpha([(w.robot, i) for i in moving] + [(w.can, -1)], colours, None)
            self._set_alpha([(w.robot, -1)], colours, 0.0)

    def _set_alpha(self, links, colours, alpha):
        for body, link in links:
            for shape, rgba in enumerate(colours.get((body, link), ())):
                rgba = list(rgba) if alpha is None else [rgba[0], rgba[1], rgba[2], alpha]
                self.pb.changeVisualShape(body, link, shapeIndex=shape, rgbaColor=rgba, physicsClientId=self.world.cid)

    def _raw(self, view, proj):
        """(rgb HxWx3 uint8, depth HxW float) of one camera."""
        img = self.pb.getCameraImage(
            self.width,
            self.height,
            view,
            proj,
            shadow=0,
            renderer=self.pb.ER_TINY_RENDERER,
            flags=self.pb.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self.world.cid,
        )
        rgba = np.asarray(img[2], dtype=np.uint8).reshape(self.height, self.width, 4)
        depth = np.asarray(img[3], dtype=np.float32).reshape(self.height, self.width)
        return rgba[:, :, :3], depth

    def pose(self, state):
        """state: dict arm_q (6, rad), gripper_names/gripper_angles, canister_pos, canister_quat."""
        w, pb = self.world, self.pb
        for j, q in zip(w.arm, state['arm_q']):
            pb.resetJointState(w.robot, j, float(q), physicsClientId=w.cid)
        for name, a in zip(state['gripper_names'], state['gripper_angles']):
            pb.resetJointState(w.robot, w.joint_index[name], float(a), physicsClientId=w.cid)
        pb.resetBasePositionAndOrientation(
            w.can, list(state['canister_pos']), list(state['canister_quat']), physicsClientId=w.cid
        )

    def render(self, state):
        """List of JPEG bytes, one per camera."""
        from PIL import Image

        self.pose(state)
        out = []
        for k, (view, proj) in enumerate(zip(self._views, self._projs)):
            rgb, depth = self._raw(view, proj)
            if self._static is not None:
                s_rgb, s_depth = self._static[k]
                rgb = np.where((depth < s_depth)[:, :, None], rgb, s_rgb)
            im = Image.fromarray(np.ascontiguousarray(rgb), 'RGB')
            buf = io.BytesIO()
            im.save(buf, format='JPEG', quality=self.quality)
            out.append(buf.getvalue())
        return out

    def close(self):
        self.world.close()


def snapshot(world):
    """State dict of a World for CameraRenderer.pose()."""
    q, _, _ = world.arm_state()
    names, angles = world.gripper_joint_angles()
    pos, quat = world.canister_pose()
    return {
        'arm_q': [float(x) for x in q],
        'gripper_names': names,
        'gripper_angles': [float(a) for a in angles],
        'canister_pos': pos,
        'canister_quat': quat,
    }


def _worker(conn, cameras, width, height, quality, world_kwargs):
    renderer = CameraRenderer(cameras, width, height, quality, world_kwargs)
    try:
        while True:
            msg = conn.recv()
            if msg[0] == 'stop':
                break
            _, stamp, state = msg
            try:
                conn.send(('images', stamp, renderer.render(state)))
            except Exception as e:  # keep rendering the next snapshots
                conn.send(('error', stamp, repr(e)))
    except (EOFError, KeyboardInterrupt, BrokenPipeError):
        pass
    finally:
        renderer.close()


class CameraProcess:
    """Child process rendering the cameras. submit() never blocks; results() is read by a
    consumer thread (blocking recv)."""

    def __init__(self, cameras, width=320, height=240, jpeg_quality=80, world_kwargs=None):
        ctx = mp.get_context('spawn')
        self._conn, child = ctx.Pipe()
        self.cameras = tuple(cameras)
        self.proc = ctx.Process(
            target=_worker,
            name='ur5_sim_cameras',
            daemon=True,
            args=(child, self.cameras, width, height, jpeg_quality, world_kwargs),
        )
        self.proc.start()
        child.close()
        self.busy = False
        self.dropped = 0

    def submit(self, stamp, state):
        """Hand over a snapshot unless the previous one is still being rendered."""
        if self.busy:
            self.dropped += 1
            return False
        self.busy = True
        self._conn.send(('render', stamp, state))
        return True

    def receive(self, timeout=None):
        """(stamp, [jpeg bytes]) of the next finished frame set, None on timeout; raises
        RuntimeError if the renderer reported an error, EOFError if it died."""
        if not self._conn.poll(timeout):
            return None
        kind, stamp, payload = self._conn.recv()
        self.busy = False
        if kind == 'error':
            raise RuntimeError('camera renderer failed: %s' % payload)
        return stamp, payload

    def close(self):
        try:
            self._conn.send(('stop',))
        except (OSError, BrokenPipeError):
            pass
        self.proc.join(3.0)
        if self.proc.is_alive():
            self.proc.terminate()
            self.proc.join(1.0)
        self._conn.close()


__all__ = ['CameraSpec', 'default_cameras', 'CameraRenderer', 'CameraProcess', 'snapshot']
