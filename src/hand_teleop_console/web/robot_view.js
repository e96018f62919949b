/**
 * The 3-D robot view: the URDF from robot_description (arm, gripper, table; primitive geometry only)
 * parsed with urdf-loader, live /joint_states applied to its joints, the Robotiq finger joints from
 * the gripper's reported positions (/SModelRobotInput, gripper_joints.js), the canister from
 * /sim/canister_pose and the place target from /sim/place_target (both in base_link). ROS is z-up
 * and three.js y-up: the URDF root ("world") is turned -90 deg about x. Renders on demand only.
 */
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import URDFLoader from 'urdf-loader';
import { state, reportError, reportWarning, guard } from './state.js';
import { gripperJointValues } from './gripper_joints.js';

const MIN_RENDER_INTERVAL_MS = 66;                 // <= 15 renders/s
const CANISTER = { radius: 0.033, height: 0.115 };   // hand_teleop_description/config/scene.yaml defaults

function webglAvailable() {
  try {
    const c = document.createElement('canvas');
    return !!(c.getContext('webgl2') || c.getContext('webgl'));
  } catch {
    return false;
  }
}

export class RobotView {
  constructor(container) {
    this.container = container;
    this.msg = container.querySelector('#robot-view-msg');
    this.robot = null;
    this.baseLink = null;
    this.unknownJoints = new Set();
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x0d1014);
    this.root = new THREE.Group();
    this.root.rotation.x = -Math.PI / 2;             // ROS z-up -> three y-up
    this.scene.add(this.root);
    this.scene.add(new THREE.HemisphereLight(0xdde6f0, 0x30302c, 1.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(-2, 4, 3);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(4, 40, 0x3a4450, 0x232a33);
    this.scene.add(grid);                             // the floor (world z = 0)

    this.canister = new THREE.Mesh(
      new THREE.CylinderGeometry(CANISTER.radius, CANISTER.radius, CANISTER.height, 32).rotateX(Math.PI / 2),
      new THREE.MeshPhongMaterial({ color: 0xe03030, emissive: 0x401010, shininess: 60 }));
    this.canister.visible = false;
    this.target = new THREE.Mesh(new THREE.RingGeometry(0.035, 0.045, 32),
      new THREE.MeshBasicMaterial({ color: 0x3ecf6e, side: THREE.DoubleSide }));
    this.target.visible = false;

    this.camera = new THREE.PerspectiveCamera(45, 1.6, 0.05, 20);
    this.camera.position.set(-0.75, 1.55, 0.8);       // behind the robot's right, above the table
    this.home = { position: this.camera.position.clone(), target: new THREE.Vector3(0.35, 0.85, -0.05) };
    this.renderer = null;
    this.lastRender = 0;
    if (!webglAvailable()) {
      this._message('3-D view unavailable: this browser has no WebGL (joint values are still tracked)');
      reportWarning('robot view', 'no WebGL');
      return;
    }
    this.renderer = new THREE.WebGLRenderer({ antialias: false, powerPreference: 'low-power' });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 1.5));
    container.appendChild(this.renderer.domElement);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.copy(this.home.target);
    this.controls.update();
    this.controls.addEventListener('change', () => this.invalidate());
    new ResizeObserver(guard('robot view resize', () => this._resize())).observe(container);
    this._resize();
  }

  /** Build the model from URDF text; true on success. */
  loadUrdf(xml) {
    if (this.robot) return true;
    let robot;
    const t0 = performance.now();
    try {
      const loader = new URDFLoader();
      loader.parseCollision = false;
      robot = loader.parse(xml);
    } catch (e) {
      reportError('robot_description', e);
      return false;
    }
    // URDF rgba values are display (sRGB) colours; three.js takes setRGB() values as linear.
    const seen = new Set();
    robot.traverse((o) => {
      for (const m of [].concat(o.material || [])) {
        if (m.color && !seen.has(m)) { seen.add(m); m.color.convertSRGBToLinear(); }
      }
    });
    this.robot = robot;
    this.root.add(robot);
    this.baseLink = robot.links.base_link || null;
    if (this.baseLink) {
      this.baseLink.add(this.canister);
      this.baseLink.add(this.target);
    } else {
      reportWarning('robot view', 'robot_description has no base_link: canister and target not shown');
    }
    state.robotLoaded = true;
    state.timing.urdfAt = t0;
    state.timing.urdfMs = performance.now() - t0;
    if (state.gripper) this.setGripper(state.gripper);   // arrived before the model
    this._message('');
    this.invalidate();
    return true;
  }

  /** Apply a sensor_msgs/JointState; joints the model lacks are ignored (warned once each). */
  setJoints(msg) {
    state.jointUpdates += 1;
    if (!this.robot) return;
    const names = msg.name || [];
    const pos = msg.position || [];
    for (let i = 0; i < names.length && i < pos.length; i++) {
      const joint = this.robot.joints[names[i]];
      if (!joint) {
        if (!this.unknownJoints.has(names[i])) {
          this.unknownJoints.add(names[i]);
          reportWarning('robot view', `joint ${names[i]} not in robot_description`);
        }
        continue;
      }
      if (typeof pos[i] !== 'number' || !Number.isFinite(pos[i])) continue;
      joint.setJointValue(pos[i]);
      state.renderedJoints[names[i]] = joint.angle;
    }
    this.invalidate();
  }

  /** Finger joints from a hand_teleop_msgs/SModel_robot_input (gPOA/B/C, gPOS); a model without
   * them (another gripper in robot_description) is warned about once. */
  setGripper(msg) {
    state.gripperUpdates += 1;
    if (!this.robot) return;
    let applied = 0;
    for (const [name, rad] of Object.entries(gripperJointValues(msg))) {
      const joint = this.robot.joints[name];
      if (!joint) continue;
      joint.setJointValue(rad);              // clamped to the URDF limits, as the simulator's joints are
      state.renderedJoints[name] = joint.angle;
      applied += 1;
    }
    if (!applied && !this.noFingerJoints) {
      this.noFingerJoints = true;
      reportWarning('robot view', 'robot_description has no Robotiq finger joints: gripper state not shown');
    }
    this.invalidate();
  }

  /** Point the orbit camera at a link from `distance` m away (for a close look, e.g. at the
   * gripper): along `from` (a direction in the URDF root frame, z up) or the current view direction;
   * false when the link is unknown. */
  focusLink(name, distance, from = null) {
    const link = this.robot && this.robot.links[name];
    if (!link || !this.controls) return false;
    const p = link.getWorldPosition(new THREE.Vector3());
    const dir = from ? new THREE.Vector3(...from).applyQuaternion(this.root.quaternion).normalize()
      : this.camera.position.clone().sub(this.controls.target).normalize();
    this.controls.target.copy(p);
    this.camera.position.copy(p).addScaledVector(dir, distance);
    this.controls.update();
    this.invalidate();
    return true;
  }

  /** Back to the initial camera pose. */
  resetView() {
    if (!this.controls) return;
    this.controls.target.copy(this.home.target);
    this.camera.position.copy(this.home.position);
    this.controls.update();
    this.invalidate();
  }

  /** geometry_msgs/PoseStamped of the canister centre in base_link. */
  setCanister(msg) {
    const p = msg.pose.position;
    const q = msg.pose.orientation;
    this.canister.position.set(p.x, p.y, p.z);
    this.canister.quaternion.set(q.x, q.y, q.z, q.w);
    this.canister.visible = true;
    this.invalidate();
  }

  setCanisterSize(radius, height) {
    if (!(radius > 0 && height > 0)) return;
    this.canister.geometry.dispose();
    this.canister.geometry = new THREE.CylinderGeometry(radius, radius, height, 32).rotateX(Math.PI / 2);
    this.invalidate();
  }

  /** geometry_msgs/PointStamped of the place target (canister centre) in base_link: a ring on the table. */
  setPlaceTarget(msg, canisterHeight) {
    const p = msg.point;
    this.target.position.set(p.x, p.y, Math.max(0.001, p.z - canisterHeight / 2 + 0.001));
    this.target.visible = true;
    this.invalidate();
  }

  /** Schedule a render: at most one per MIN_RENDER_INTERVAL_MS (software WebGL is costly and the
   * page's timers, e.g. the virtual hand's, run on the same thread). */
  invalidate() {
    if (!this.renderer || this.pending) return;
    this.pending = true;
    const wait = Math.max(0, this.lastRender + MIN_RENDER_INTERVAL_MS - performance.now());
    setTimeout(() => requestAnimationFrame(guard('robot view render', () => {
      this.pending = false;
      const t0 = performance.now();
      this.renderer.render(this.scene, this.camera);
      this.lastRender = performance.now();
      state.viewRenders += 1;
      if (this.robot && state.timing.firstRenderMs === undefined) {
        state.timing.firstRenderAt = t0;
        state.timing.firstRenderMs = this.lastRender - t0;
      }
      state.timing.maxRenderMs = Math.max(state.timing.maxRenderMs || 0, this.lastRender - t0);
    })), wait);
  }

  _resize() {
    const w = this.container.clientWidth;
    const h = this.container.clientHeight;
    if (!w || !h) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.invalidate();
  }

  _message(text) {
    if (this.msg) this.msg.textContent = text;
  }
}
