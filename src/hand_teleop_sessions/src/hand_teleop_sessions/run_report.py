"""PNG plots and the camera montage/GIF of an analysed run (matplotlib Agg, Pillow; no ROS).

Input is the dict of run_analysis.analyze() plus its RunData; every plot is skipped (with a
note in the returned list) when the run lacks the topics it needs. Positions base_link [m].
"""

import io
import os
from typing import List

import matplotlib
import numpy as np

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

from hand_teleop_common.vocabulary import MANIPULATING, REACHING  # noqa: E402
from hand_teleop_kinematics.ur5_model import JOINT_NAMES  # noqa: E402
from hand_teleop_sessions import run_analysis as ra  # noqa: E402
from hand_teleop_sessions import session_bag  # noqa: E402

MODE_COLORS = {REACHING: '#4c72b0', MANIPULATING: '#dd8452'}


def _save(fig, out_dir, name, written):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    written.append(path)


def plot_paths(o, cfg: ra.RunConfig, out_dir, written, notes):
    ct = o['commanded']
    ee = o['ee_xyz']
    if len(ee) == 0:
        notes.append('paths: no /joint_states')
        return
    fig = plt.figure(figsize=(13, 6))
    ax = fig.add_subplot(1, 2, 1, projection='3d')
    ax2 = fig.add_subplot(1, 2, 2)
    palm = ct.get('palm_raw', np.zeros((0, 3)))
    if len(palm):
        raw = palm - palm[0] + ee[0]
        ax.plot(raw[:, 0], raw[:, 1], raw[:, 2], color='0.7', lw=0.6, label='palm (mapped, from EE start)')
        ax2.plot(raw[:, 0], raw[:, 1], color='0.7', lw=0.6, label='palm (mapped, from EE start)')
    if len(ct['t']):
        tg = ct['target']
        ax.plot(tg[:, 0], tg[:, 1], tg[:, 2], '.', ms=1.5, color='tab:green', label='hand-commanded target')
        ax2.plot(tg[:, 0], tg[:, 1], '.', ms=1.5, color='tab:green', label='hand-commanded target')
    ax.plot(ee[:, 0], ee[:, 1], ee[:, 2], color='tab:blue', lw=1.2, label='EE (tool0, FK of /joint_states)')
    ax2.plot(ee[:, 0], ee[:, 1], color='tab:blue', lw=1.2, label='EE (tool0)')
    if 'canister_xyz' in o:
        c = o['canister_xyz']
        ax2.plot(c[:, 0], c[:, 1], color='tab:gray', lw=2, alpha=0.6, label='canister')
        ax2.plot(c[0, 0], c[0, 1], 'o', color='tab:gray', ms=8)
    if cfg.place_xy is not None:
        ax2.plot(*cfg.place_xy, 'x', color='tab:red', ms=10, mew=2, label='place target')
        ax2.add_patch(plt.Circle(cfg.place_xy, 0.03, fill=False, color='tab:red', ls='--'))
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_zlabel('z [m]')
    ax.set_title('palm path vs EE path (base_link)')
    ax2.set_xlabel('x [m]')
    ax2.set_ylabel('y [m]')
    ax2.set_title('top view (base_link)')
    ax2.set_aspect('equal', adjustable='datalim')
    ax2.legend(fontsize=7, loc='best')
    ax.legend(fontsize=7, loc='upper left')
    fig.tight_layout()
    _save(fig, out_dir, 'paths.png', written)


def plot_joint_speeds(d: ra.RunData, cfg: ra.RunConfig, out_dir, written, notes):
    if not d.cmd and len(d.js_t) == 0:
        notes.append('joint speeds: no /joint_speed or /joint_states')
        return
    fig, axs = plt.subplots(6, 1, figsize=(11, 10), sharex=True)
    t0 = _t0(d)
    for j in range(6):
        ax = axs[j]
        if d.cmd:
            tc = np.array([c[0] for c in d.cmd]) - t0
            v = np.array([c[2][j] for c in d.cmd])
            ax.plot(tc, v, lw=0.8, label='/joint_speed (command)')
        if len(d.js_t) and np.all(np.isfinite(d.js_qd[:, j])):
            ax.plot(d.js_t - t0, d.js_qd[:, j], lw=0.8, alpha=0.8, label='/joint_states velocity')
        for s in (-1, 1):
            ax.axhline(s * cfg.qd_max[j], color='tab:red', ls='--', lw=0.8)
        ax.set_ylabel(f'{JOINT_NAMES[j].replace("_joint", "")}\n[rad/s]', fontsize=8)
    axs[0].legend(fontsize=7, loc='upper right')
    axs[0].set_title('joint speeds (red: control-node limits)')
    axs[-1].set_xlabel('t [s]')
    fig.tight_layout()
    _save(fig, out_dir, 'joint_speeds.png', written)


def _t0(d: ra.RunData):
    cands = [
        x
        for x in ([d.hands[0]['t']] if d.hands else [])
        + ([d.js_t[0]] if len(d.js_t) else [])
        + ([d.cmd[0][0]] if d.cmd else [])
    ]
    return min(cands) if cands else 0.0


def plot_modes(d: ra.RunData, o, cfg: ra.RunConfig, out_dir, written, notes):
    if not d.hands and not d.modes:
        notes.append('mode timeline: no hand or mode data')
        return
    t0 = _t0(d)
    t_end = max([d.hands[-1]['t'] if d.hands else t0] + ([d.js_t[-1]] if len(d.js_t) else []))
    fig, ax = plt.subplots(figsize=(11, 3))
    modes = sorted(d.modes) + [(t_end, '')]
    for (ta, m), (tb, _) in zip(modes, modes[1:]):
        ax.axvspan(ta - t0, tb - t0, ymin=0.66, ymax=1.0, color=MODE_COLORS.get(m, '0.8'), alpha=0.8)
        ax.text((ta + tb) / 2 - t0, 2.5, m, ha='center', va='center', fontsize=8)
    ct = o['commanded']
    if len(ct.get('engaged_t', [])):
        ax.fill_between(ct['engaged_t'] - t0, 1.1, 1.9, where=ct['engaged'], step='post', color='tab:green', alpha=0.7)
    ax.text(0, 1.5, ' hand drives arm', va='center', fontsize=8)
    if d.hands:
        th = np.array([f['t'] for f in d.hands]) - t0
        pres = np.array([f[cfg.arm_hand]['is_present'] for f in d.hands])
        ax.fill_between(th, 0.1, 0.9, where=pres, step='post', color='tab:purple', alpha=0.5)
        ax.fill_between(th, 0.1, 0.9, where=~pres, step='post', color='tab:red', alpha=0.8)
    ax.text(0, 0.5, f' {cfg.arm_hand} hand tracked (red: not present)', va='center', fontsize=8)
    ax.set_ylim(0, 3)
    ax.set_yticks([])
    ax.set_xlabel('t [s]')
    ax.set_title('/system_mode timeline, clutch and tracking')
    fig.tight_layout()
    _save(fig, out_dir, 'mode_timeline.png', written)


def plot_grab_gripper(d: ra.RunData, cfg: ra.RunConfig, out_dir, written, notes):
    if not d.hands:
        notes.append('grab vs gripper: no hand data')
        return
    t0 = _t0(d)
    fig, ax = plt.subplots(figsize=(11, 3.5))
    th = np.array([f['t'] for f in d.hands]) - t0
    g = np.array([f[cfg.arm_hand]['grab_strength'] if f[cfg.arm_hand]['is_present'] else np.nan for f in d.hands])
    ax.plot(th, g, lw=0.8, label=f'{cfg.arm_hand} grab strength')
    if d.grip_out:
        ax.step(
            [x[0] - t0 for x in d.grip_out],
            [x[1] / 255 for x in d.grip_out],
            where='post',
            lw=1,
            label='rPRA / 255 (command)',
        )
    if d.grip_in:
        ax.plot(
            [x[0] - t0 for x in d.grip_in],
            [x[1] / 255 for x in d.grip_in],
            lw=1,
            label='gPOA / 255 (finger A position)',
        )
    ax.axhline(0.9, color='0.5', ls=':', lw=0.8)
    ax.axhline(0.1, color='0.5', ls=':', lw=0.8)
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel('t [s]')
    ax.legend(fontsize=7, loc='upper left')
    ax.set_title('grab strength vs gripper (dotted: c1 = 0.9 clutch, c2 = 0.1 gripper)')
    fig.tight_layout()
    _save(fig, out_dir, 'grab_vs_gripper.png', written)


def plot_latency(o, out_dir, written, notes):
    lat = o.get('latency_samples', np.zeros(0))
    if len(lat) == 0:
        notes.append('latency histogram: no matched commands')
        return
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.hist(lat * 1e3, bins=60, color='tab:blue')
    y = o['latency']
    for k, c in (('p50_ms', 'tab:green'), ('p99_ms', 'tab:red')):
        ax.axvline(y[k], color=c, ls='--', label=f"{k[:3]} {y[k]:.2f} ms")
    ax.set_xlabel('hand -> command latency [ms]')
    ax.set_ylabel('count')
    ax.set_title(y['method'], fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, out_dir, 'latency_hist.png', written)


def plot_canister(d, o, out_dir, written, notes, crit=ra.Criteria()):
    if 'canister_t' not in o:
        notes.append('canister height: no /sim/canister_pose')
        return
    t0 = _t0(d)
    fig, ax = plt.subplots(figsize=(11, 3))
    ax.plot(o['canister_t'] - t0, o['canister_h'] * 100, lw=1)
    ax.axhline(crit.lift_height * 100, color='tab:red', ls='--', lw=0.8)
    ax.set_ylabel('height above start [cm]')
    ax.set_xlabel('t [s]')
    ax.set_title('canister height (simulator ground truth)')
    fig.tight_layout()
    _save(fig, out_dir, 'canister_height.png', written)


def camera_frames(path, d: ra.RunData, per_camera=6, gif_frames=40, typestore=None):
    """{topic: [(t, PIL.Image)]} for the montage and [(t, Image)] of the GIF camera (camera1 or
    the first present), decoding only the chosen frames."""
    from PIL import Image
    from rosbags.rosbag1 import Reader

    ts = typestore or session_bag.make_typestore()
    picks = {}
    for topic, times in d.cameras.items():
        n = len(times)
        idx = set(np.linspace(0, n - 1, min(per_camera, n)).round().astype(int).tolist())
        picks[topic] = idx
    gif_topic = next((t for t in ra.CAMERA_TOPICS if t in d.cameras), None)
    gif_idx = set()
    if gif_topic:
        n = len(d.cameras[gif_topic])
        gif_idx = set(np.linspace(0, n - 1, min(gif_frames, n)).round().astype(int).tolist())
    montage = {t: [] for t in d.cameras}
    gif = []
    counters = {t: -1 for t in d.cameras}
    with Reader(str(path)) as r:
        conns = [c for c in r.connections if c.topic in d.cameras]
        for c, t_ns, raw in r.messages(connections=conns):
            counters[c.topic] += 1
            i = counters[c.topic]
            want_m = i in picks[c.topic]
            want_g = c.topic == gif_topic and i in gif_idx
            if not (want_m or want_g):
                continue
            try:
                msg = ts.deserialize_ros1(raw, c.msgtype)
                img = Image.open(io.BytesIO(bytes(msg.data))).convert('RGB')
            except Exception:
                continue
            if want_m:
                montage[c.topic].append((t_ns * 1e-9, img))
            if want_g:
                g = img.copy()
                g.thumbnail((320, 240))
                gif.append((t_ns * 1e-9, g))
    return montage, gif


def write_cameras(path, d, out_dir, written, notes):
    if not d.cameras:
        notes.append('cameras: no /cameraN/image/compressed in the bag')
        return
    from PIL import Image

    montage, gif = camera_frames(path, d)
    rows = [t for t in ra.CAMERA_TOPICS if montage.get(t)]
    if rows:
        tw, th = 240, 180
        cols = max(len(montage[t]) for t in rows)
        sheet = Image.new('RGB', (cols * tw, len(rows) * th), 'white')
        for r, topic in enumerate(rows):
            for c, (_, img) in enumerate(montage[topic]):
                im = img.copy()
                im.thumbnail((tw, th))
                sheet.paste(im, (c * tw, r * th))
        p = os.path.join(out_dir, 'camera_montage.png')
        sheet.save(p)
        written.append(p)
    if len(gif) >= 2:
        p = os.path.join(out_dir, 'camera1.gif')
        frames = [g for _, g in gif]
        frames[0].save(p, save_all=True, append_images=frames[1:], duration=150, loop=0)
        written.append(p)


def write_report(bag_path, d: ra.RunData, o: dict, cfg: ra.RunConfig, out_dir, cameras=True) -> List[str]:
    """Write every plot into out_dir; returns the list of notes about skipped plots."""
    os.makedirs(out_dir, exist_ok=True)
    written, notes = [], []
    plot_paths(o, cfg, out_dir, written, notes)
    plot_joint_speeds(d, cfg, out_dir, written, notes)
    plot_modes(d, o, cfg, out_dir, written, notes)
    plot_grab_gripper(d, cfg, out_dir, written, notes)
    plot_latency(o, out_dir, written, notes)
    plot_canister(d, o, out_dir, written, notes)
    if cameras:
        write_cameras(bag_path, d, out_dir, written, notes)
    o['report_files'] = written
    return notes
