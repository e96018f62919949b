/**
 * Robotiq 3F finger joint angles of the robot_description model from the gripper's reported
 * register positions (hand_teleop_msgs/SModel_robot_input gPOA/gPOB/gPOC, scissor gPOS; counts
 * 0 open .. 255 closed). The same map the simulator drives its finger joints with
 * (ur5_sim/src/ur5_sim/world.py finger_angles and scissor_angle; test/unit checks they agree), so
 * the 3-D view shows what the simulator does. No imports: plain functions.
 */
const DEG = Math.PI / 180;
const J1_LOWER = 0.0495;
const J1_UPPER = 1.2218;
const J2_UPPER = 1.5708;
const J3_LOWER = -1.2217;
const J3_UPPER = -0.0523;

// Register finger -> URDF joint prefix (A is the "thumb" opposite the scissor pair B/C).
export const FINGER_PREFIX = { A: 'finger_middle_', B: 'finger_1_', C: 'finger_2_' };

const clamp = (v, lo, hi) => Math.max(lo, Math.min(hi, v));

/** Register position (counts) -> [joint_1, joint_2, joint_3] in rad: joint_1 closes over the
 * first 140 counts while joint_3 counter-rotates, then joint_2 curls the finger. */
export function fingerAngles(counts) {
  const p = clamp(Number(counts), 0, 255);
  const a = Math.min(p, 140);
  const j1 = J1_LOWER + (J1_UPPER - J1_LOWER) * a / 140;
  let j2 = 0;
  let j3 = -0.5 * DEG * a;
  if (p > 140) {
    j2 = Math.min(J2_UPPER, 0.9 * DEG * (p - 140));
    j3 = -70 * DEG + 15 * DEG * Math.min(p - 140, 100) / 100;
  }
  return [j1, j2, clamp(j3, J3_LOWER, J3_UPPER)];
}

/** Scissor register position (counts) -> palm_finger_1_joint angle in rad (finger_2 = minus it). */
export function scissorAngle(counts) {
  const s = Number(counts);
  let deg;
  if (s <= 15) deg = 11;
  else if (s <= 240) deg = 11 - 22 * (s - 15) / 225;
  else deg = -11;
  return deg * DEG;
}

/** {joint name: rad} for every finger joint, from an SModel_robot_input-like object; fingers
 * whose register is missing or not a number are left out. */
export function gripperJointValues(msg) {
  const out = {};
  for (const [f, prefix] of Object.entries(FINGER_PREFIX)) {
    const v = msg[`gPO${f}`];
    if (typeof v !== 'number' || !Number.isFinite(v)) continue;
    fingerAngles(v).forEach((rad, k) => { out[`${prefix}joint_${k + 1}`] = rad; });
  }
  if (typeof msg.gPOS === 'number' && Number.isFinite(msg.gPOS)) {
    const a = scissorAngle(msg.gPOS);
    out.palm_finger_1_joint = a;
    out.palm_finger_2_joint = -a;
  }
  return out;
}
