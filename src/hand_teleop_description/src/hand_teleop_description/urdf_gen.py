"""Generates the cell URDFs from the model facts (pure, no ROS, no pybullet).

`cell_urdf()` returns the combined robot (root `world` -> table -> UR5 `base_link` -> ... ->
`tool0` -> Robotiq 3F palm and fingers) loaded by pybullet; `cell_urdf(simulator_parts=False)` is
the same cell without the physics-engine extras (pybullet `<contact>` friction, placeholder masses
of frame-only links), which is what `robot_description` carries, sim or real.
`canister_urdf()` the empty aluminium canister (a simulated object, never in robot_description).
The files in urdf/ are these strings with the default arguments (`python3 -m hand_teleop_description.urdf_gen <dir>`
rewrites them); the node regenerates them from config/scene.yaml so the table height in the scene
file and in the model always agree.

Geometry is simple (cylinders/boxes). UR5 link offsets, masses, cylinder inertias, limits:
ur_description kinetic (see reference ur_controller.md §4). Gripper kinematics: Robotiq
s-model articulated macro (leap_and_robotiq.md §4.5). Frames: base_link is REP-103 aligned;
`base` = base_link rotated pi about z (controller Base); `tool0` = all-zero TCP.
"""

import math
import os
import sys

from hand_teleop_kinematics import ur5_model

PI = math.pi
_D1, _A2, _A3, _D5 = ur5_model.DH_D[0], ur5_model.DH_A[1], ur5_model.DH_A[2], ur5_model.DH_D[4]

# UR5 chain (URD-k) in ur5_model.JOINT_NAMES order: (parent, child, xyz, rpy, axis). The offsets along
# the arm are the DH lengths; the lateral ones (0.13585, -0.1197, 0.093) are not in the DH table.
_UR5_LINKS = (
    ('base_link', 'shoulder_link', (0, 0, _D1), (0, 0, 0), (0, 0, 1)),
    ('shoulder_link', 'upper_arm_link', (0, 0.13585, 0), (0, PI / 2, 0), (0, 1, 0)),
    ('upper_arm_link', 'forearm_link', (0, -0.1197, -_A2), (0, 0, 0), (0, 1, 0)),
    ('forearm_link', 'wrist_1_link', (0, 0, -_A3), (0, PI / 2, 0), (0, 1, 0)),
    ('wrist_1_link', 'wrist_2_link', (0, 0.093, 0), (0, 0, 0), (0, 0, 1)),
    ('wrist_2_link', 'wrist_3_link', (0, 0, _D5), (0, 0, 0), (0, 1, 0)),
)
# (joint, parent, child, xyz, rpy, axis, lower, upper, velocity, effort), limits from ur5_model
UR5_JOINTS = tuple(
    (name,) + link + tuple(limits)
    for name, link, *limits in zip(
        ur5_model.JOINT_NAMES,
        _UR5_LINKS,
        ur5_model.POSITION_LOWER,
        ur5_model.POSITION_UPPER,
        ur5_model.SPEED_LIMIT,
        ur5_model.EFFORT_LIMIT,
    )
)

# Inertial (URD-k cylinder_inertial): link -> (radius m, length m, origin xyz, origin rpy); masses from ur5_model
_UR5_CYLINDERS = {
    'base_link': (0.06, 0.05, (0, 0, 0), (0, 0, 0)),
    'shoulder_link': (0.06, 0.15, (0, 0, 0), (0, 0, 0)),
    'upper_arm_link': (0.06, 0.56, (0, 0, 0.28), (0, 0, 0)),
    'forearm_link': (0.06, 0.39225, (0, 0, 0.196125), (0, 0, 0)),
    'wrist_1_link': (0.06, 0.12, (0, 0.093, 0), (0, 0, 0)),
    'wrist_2_link': (0.06, 0.12, (0, 0, 0.09465), (0, 0, 0)),
    'wrist_3_link': (0.0375, 0.0345, (0, 0.06505, 0), (PI / 2, 0, 0)),
}
# link -> (mass kg, radius m, length m, origin xyz, origin rpy)
UR5_INERTIA = {link: (ur5_model.LINK_MASSES[link],) + c for link, c in _UR5_CYLINDERS.items()}

# Visual/collision cylinders per link: (radius, length, xyz, rpy)
UR5_SHAPES = {
    'base_link': [(0.075, 0.09, (0, 0, 0.045), (0, 0, 0))],
    'shoulder_link': [(0.06, 0.135, (0, 0, 0), (0, 0, 0)), (0.06, 0.12, (0, 0.06, 0), (PI / 2, 0, 0))],
    'upper_arm_link': [(0.054, 0.425, (0, 0, 0.2125), (0, 0, 0)), (0.06, 0.135, (0, 0, 0), (PI / 2, 0, 0))],
    'forearm_link': [(0.04, 0.39225, (0, 0, 0.196), (0, 0, 0)), (0.05, 0.12, (0, 0, 0), (PI / 2, 0, 0))],
    'wrist_1_link': [(0.0375, 0.11, (0, 0.093, 0), (PI / 2, 0, 0))],
    'wrist_2_link': [(0.0375, 0.11, (0, 0, 0.09465), (0, 0, 0))],
    'wrist_3_link': [(0.0375, 0.0345, (0, 0.06505, 0), (PI / 2, 0, 0))],
}

# Robotiq 3F (articulated macro): palm -> finger link_0 mounts and the finger chain.
PALM_MASS = 1.3
PALM_BOX = (0.12, 0.09, 0.11)  # x, y, z size [m]
PALM_BOX_ORIGIN = (0.0, -0.02, 0.0)  # palm spans y in [-0.065, 0.025]; finger bases at y = 0.0214
TOOL0_TO_PALM = ((0, 0, 0.065), (PI / 2, 0, 0))  # palm +y along tool0 +z, palm x = tool0 x
FINGER_MOUNTS = (
    # (prefix, joint, type, xyz, rpy, lower, upper)
    ('finger_1_', 'palm_finger_1_joint', 'revolute', (-0.0455, 0.0214, 0.036), (0, 3.1416, -1.57), -0.1784, 0.192),
    ('finger_2_', 'palm_finger_2_joint', 'revolute', (-0.0455, 0.0214, -0.036), (0, 3.1416, -1.57), -0.192, 0.1784),
    ('finger_middle_', 'palm_finger_middle_joint', 'fixed', (0.0455, 0.0214, 0.0), (0, 0, 1.57), 0, 0),
)
FINGER_JOINTS = (
    # (joint suffix, parent link, child link, xyz, rpy, lower, upper)
    ('joint_1', 'link_0', 'link_1', (0.020, 0, 0), (0, 0, 0), 0.0495, 1.2218),
    ('joint_2', 'link_1', 'link_2', (0.050, -0.028, 0), (0, 0, -0.52), 0.0, 1.5708),
    ('joint_3', 'link_2', 'link_3', (0.039, 0, 0), (0, 0, 0), -1.2217, -0.0523),
)
FINGER_LINK_MASS = {'link_0': 0.05, 'link_1': 0.15, 'link_2': 0.15, 'link_3': 0.05}
FINGER_WIDTH = 0.022  # along the joint axis (link z) [m]
FINGER_THICKNESS = 0.018  # across the phalanx (link y) [m]
FINGER_FRICTION = 1.0  # rubber-like pads


def _phalanx_box(link):
    """(size xyz, origin xyz, origin rpy) of a phalanx collision box in its link frame."""
    if link == 'link_0':
        return (0.02, FINGER_THICKNESS, FINGER_WIDTH), (0.01, 0, 0), (0, 0, 0)
    if link == 'link_1':
        dx, dy = 0.050, -0.028
        return (math.hypot(dx, dy), FINGER_THICKNESS, FINGER_WIDTH), (dx / 2, dy / 2, 0), (0, 0, math.atan2(dy, dx))
    if link == 'link_2':
        return (0.039, FINGER_THICKNESS, FINGER_WIDTH), (0.0195, 0, 0), (0, 0, 0)
    return (0.039, FINGER_THICKNESS, FINGER_WIDTH), (0.0195, 0, 0), (0, 0, 0)


def _f(v):
    return ' '.join(f'{x:.10g}' for x in v)


def _origin(xyz, rpy):
    return f'<origin xyz="{_f(xyz)}" rpy="{_f(rpy)}"/>'


def _cyl_inertia(m, r, L):
    ixx = m * (3 * r * r + L * L) / 12.0
    return ixx, ixx, m * r * r / 2.0


def _box_inertia(m, size):
    x, y, z = size
    return m * (y * y + z * z) / 12.0, m * (x * x + z * z) / 12.0, m * (x * x + y * y) / 12.0


def _inertial(m, diag, xyz=(0, 0, 0), rpy=(0, 0, 0)):
    ixx, iyy, izz = diag
    return (
        f'<inertial>{_origin(xyz, rpy)}<mass value="{m:.6g}"/>'
        f'<inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/></inertial>'
    )


def _material(name, rgba):
    return f'<material name="{name}"><color rgba="{_f(rgba)}"/></material>'


def _vis_col(geom, xyz, rpy, material, collide=True, friction=None):
    """Visual (+ collision) of one shape; `friction` adds pybullet's <contact> extension."""
    out = f'<visual>{_origin(xyz, rpy)}<geometry>{geom}</geometry><material name="{material}"/></visual>'
    if collide:
        out += f'<collision>{_origin(xyz, rpy)}<geometry>{geom}</geometry></collision>'
    if friction is not None:
        out += (
            f'<contact><lateral_friction value="{friction}"/><rolling_friction value="0.0001"/>'
            f'<spinning_friction value="0.001"/></contact>'
        )
    return out


def _link(name, body=None, simulator_parts=True):
    if body is None:
        # Frame-only link: a tiny inertial so pybullet does not default it to 1 kg.
        body = _inertial(1e-4, (1e-8, 1e-8, 1e-8)) if simulator_parts else ''
    return f'  <link name="{name}">{body}</link>\n'


def _fixed(name, parent, child, xyz, rpy):
    return (
        f'  <joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{child}"/>'
        f'{_origin(xyz, rpy)}</joint>\n'
    )


def _revolute(name, parent, child, xyz, rpy, axis, lower, upper, velocity, effort):
    return (
        f'  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'{_origin(xyz, rpy)}<axis xyz="{_f(axis)}"/>'
        f'<limit lower="{lower:.6g}" upper="{upper:.6g}" velocity="{velocity:.6g}" effort="{effort:.6g}"/>'
        f'<dynamics damping="0.0" friction="0.0"/></joint>\n'
    )


def cell_urdf(
    table_height=0.75,
    table_size=(1.2, 1.0, 0.04),
    table_center_xy=(0.35, 0.0),
    robot_xy=(0.0, 0.0),
    simulator_parts=True,
):
    """Combined cell URDF string: world -> table, world -> base_link (on the table top) -> arm ->
    tool0 -> gripper. `table_height` [m] is the top surface height above the floor; the robot is
    bolted to the table top at `robot_xy` [m] (world frame). `simulator_parts=False` leaves out
    what only pybullet reads (<contact> friction blocks, frame-link placeholder masses); links,
    joints, visuals, collisions and real inertials are identical, so TF is the same either way."""
    tx, ty, tz = table_size
    sp = simulator_parts
    parts = [
        '<?xml version="1.0"?>\n<!-- generated by hand_teleop_description.urdf_gen; do not edit -->\n'
        '<robot name="ur5_robotiq_cell">\n',
        '  ' + _material('ur_blue', (0.35, 0.55, 0.8, 1)) + '\n',
        '  ' + _material('ur_grey', (0.75, 0.75, 0.78, 1)) + '\n',
        '  ' + _material('dark', (0.15, 0.15, 0.17, 1)) + '\n',
        '  ' + _material('wood', (0.72, 0.58, 0.4, 1)) + '\n',
        '  <link name="world"/>\n',
    ]
    # Table: top slab + four slim legs (visual only; slim so the software renderer, whose cost
    # grows with covered pixels, stays cheap).
    table = _vis_col(
        f'<box size="{_f(table_size)}"/>', (0, 0, -tz / 2), (0, 0, 0), 'wood', friction=0.8 if sp else None
    )
    leg_h = table_height - tz
    for sx in (-1, 1):
        for sy in (-1, 1):
            table += _vis_col(
                f'<box size="{_f((0.05, 0.05, leg_h))}"/>',
                (sx * (tx / 2 - 0.05), sy * (ty / 2 - 0.05), -tz - leg_h / 2),
                (0, 0, 0),
                'dark',
                collide=False,
            )
    parts.append(_link('table', _inertial(50.0, (1, 1, 1)) + table))
    parts.append(
        _fixed('world_table_joint', 'world', 'table', (table_center_xy[0], table_center_xy[1], table_height), (0, 0, 0))
    )
    # UR5 arm.
    parts.append(
        _fixed('world_base_link_joint', 'world', 'base_link', (robot_xy[0], robot_xy[1], table_height), (0, 0, 0))
    )
    for link, (m, r, L, xyz, rpy) in UR5_INERTIA.items():
        body = _inertial(m, _cyl_inertia(m, r, L), xyz, rpy)
        for sr, sl, sxyz, srpy in UR5_SHAPES[link]:
            mat = 'ur_grey' if link in ('base_link', 'wrist_3_link') else 'ur_blue'
            body += _vis_col(f'<cylinder radius="{sr}" length="{sl}"/>', sxyz, srpy, mat)
        parts.append(_link(link, body))
    for j in UR5_JOINTS:
        parts.append(_revolute(*j))
    parts.append(_link('base', simulator_parts=sp))
    parts.append(_fixed('base_link-base_fixed_joint', 'base_link', 'base', (0, 0, 0), (0, 0, -PI)))
    parts.append(_link('ee_link', simulator_parts=sp))
    parts.append(_fixed('ee_fixed_joint', 'wrist_3_link', 'ee_link', (0, 0.0823, 0), (0, 0, PI / 2)))
    parts.append(_link('tool0', simulator_parts=sp))
    parts.append(_fixed('wrist_3_link-tool0_fixed_joint', 'wrist_3_link', 'tool0', (0, 0.0823, 0), (-PI / 2, 0, 0)))
    # Robotiq 3F gripper.
    palm = _inertial(PALM_MASS, _box_inertia(PALM_MASS, PALM_BOX), PALM_BOX_ORIGIN)
    palm += _vis_col(f'<box size="{_f(PALM_BOX)}"/>', PALM_BOX_ORIGIN, (0, 0, 0), 'dark')
    palm += _vis_col('<cylinder radius="0.04" length="0.01"/>', (0, -0.07, 0), (PI / 2, 0, 0), 'ur_grey', collide=False)
    parts.append(_link('palm', palm))
    parts.append(_fixed('tool0_palm_joint', 'tool0', 'palm', *TOOL0_TO_PALM))
    parts.append(_link('gripper_tcp', simulator_parts=sp))
    parts.append(_fixed('palm_gripper_tcp_joint', 'palm', 'gripper_tcp', (0, 0.0875, 0), (0, 0, 1.5707)))
    for prefix, jname, jtype, xyz, rpy, lo, hi in FINGER_MOUNTS:
        for link in ('link_0', 'link_1', 'link_2', 'link_3'):
            m = FINGER_LINK_MASS[link]
            size, bxyz, brpy = _phalanx_box(link)
            body = _inertial(m, _box_inertia(m, size), bxyz, brpy)
            body += _vis_col(
                f'<box size="{_f(size)}"/>', bxyz, brpy, 'ur_grey', friction=FINGER_FRICTION if sp else None
            )
            parts.append(_link(prefix + link, body))
        if jtype == 'fixed':
            parts.append(_fixed(jname, 'palm', prefix + 'link_0', xyz, rpy))
        else:
            parts.append(_revolute(jname, 'palm', prefix + 'link_0', xyz, rpy, (0, 1, 0), lo, hi, 2.0, 10.0))
        for suffix, parent, child, jxyz, jrpy, jlo, jhi in FINGER_JOINTS:
            parts.append(
                _revolute(prefix + suffix, prefix + parent, prefix + child, jxyz, jrpy, (0, 0, 1), jlo, jhi, 2.0, 10.0)
            )
    parts.append('</robot>\n')
    return ''.join(parts)


def canister_urdf(radius=0.033, height=0.115, mass=0.02, friction=0.8):
    """Empty aluminium can as a thin-walled cylinder: radius, height [m], mass [kg]; origin at its
    centre."""
    ixx = mass * (radius * radius / 2.0 + height * height / 12.0)
    izz = mass * radius * radius
    geom = f'<cylinder radius="{radius:.6g}" length="{height:.6g}"/>'
    return (
        '<?xml version="1.0"?>\n<!-- generated by hand_teleop_description.urdf_gen; do not edit -->\n'
        '<robot name="canister">\n'
        f'  {_material("aluminium", (0.82, 0.84, 0.86, 1))}\n'
        f'  <link name="canister">{_inertial(mass, (ixx, ixx, izz))}'
        f'{_vis_col(geom, (0, 0, 0), (0, 0, 0), "aluminium", friction=friction)}</link>\n'
        '</robot>\n'
    )


def write_default_files(directory):
    """Write urdf/ur5_robotiq_cell.urdf and urdf/canister.urdf with the default arguments."""
    with open(os.path.join(directory, 'ur5_robotiq_cell.urdf'), 'w') as f:
        f.write(cell_urdf())
    with open(os.path.join(directory, 'canister.urdf'), 'w') as f:
        f.write(canister_urdf())


if __name__ == '__main__':
    write_default_files(sys.argv[1] if len(sys.argv) > 1 else '.')
