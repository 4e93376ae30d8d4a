// scene.js — the 3-D view: the G1 from our URDF (collision primitives drawn; URDF cylinders are the
// simulator's capsules, drawn as capsules), the terrain of the trial, contact highlighting, camera
// follow. World frame as in the simulator: z up, metres.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import URDFLoader from 'urdf-loader';

const BODY_COLOR = 0x8fa3b8;
const CONTACT_COLOR = 0xff7a1a;

export class Scene {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xeef1f5);
    this.scene.fog = new THREE.Fog(0xeef1f5, 6, 18);  // the ground fades out instead of ending in an edge
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.05, 100);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(1.8, -2.2, 1.6);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 0, 0.5);
    this.controls.addEventListener('change', () => this.render());
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x707880, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(3, -2, 6);
    this.scene.add(sun);
    this.robot = null;
    this.linkMaterials = new Map();  // body name → material
    this.terrain = null;
    this.follow = true;
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth), h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render() { this.renderer.render(this.scene, this.camera); }

  /** Builds the robot from URDF text; throws if the text is not a robot. */
  setRobot(urdfText, bodyNames) {
    const loader = new URDFLoader();
    loader.parseCollision = true;
    loader.parseVisual = true;
    const robot = loader.parse(urdfText);
    if (!robot || !robot.isURDFRobot || Object.keys(robot.joints).length === 0) {
      throw new Error('the robot model is not a URDF robot with joints');
    }
    if (this.robot) this.scene.remove(this.robot);
    this.robot = robot;
    this.linkMaterials.clear();
    for (const name of bodyNames) {
      const link = robot.links[name];
      if (!link) throw new Error(`the robot model has no link "${name}" named by the rollout`);
      const material = new THREE.MeshStandardMaterial({ color: BODY_COLOR, roughness: 0.6, metalness: 0.1 });
      this.linkMaterials.set(name, material);
      this.paintLink(link, material);
    }
    this.scene.add(robot);
    this.render();
  }

  /** Gives every collider of `link` and of its fixed children `material`; cylinders → capsules. */
  paintLink(link, material) {
    const visit = (obj) => {
      for (const child of obj.children) {
        if (child.isURDFJoint && child.jointType !== 'fixed') continue;  // another body
        if (child.isURDFCollider || child.isURDFVisual) {
          child.visible = true;
          child.traverse((m) => {
            if (!m.isMesh) return;
            if (m.geometry && m.geometry.type === 'CylinderGeometry') {
              const r = m.scale.x, len = m.scale.y;
              m.geometry = new THREE.CapsuleGeometry(r, len, 6, 18);
              m.scale.set(1, 1, 1);
            }
            m.material = material;
          });
        } else {
          visit(child);
        }
      }
    };
    visit(link);
  }

  /** Terrain from the rollout header (+ heightfield values for gravel). */
  setTerrain(terrain, heightfield) {
    if (this.terrain) {
      this.scene.remove(this.terrain);
      this.terrain.traverse((o) => { if (o.geometry) o.geometry.dispose(); });
    }
    const group = new THREE.Group();
    const ground = new THREE.MeshStandardMaterial({ color: 0xc9c2b2, roughness: 0.95, side: THREE.DoubleSide });
    const hf = terrain.heightfield;
    if (hf && heightfield) {
      const { nx, ny, x0, y0, cell } = hf;
      const pos = new Float32Array(nx * ny * 3);
      const col = new Float32Array(nx * ny * 3);
      const amp = Math.max(1e-6, ...Array.from(heightfield, Math.abs));
      for (let b = 0; b < ny; ++b) {
        for (let a = 0; a < nx; ++a) {
          const v = b * nx + a, z = heightfield[v];
          pos.set([x0 + a * cell, y0 + b * cell, z], 3 * v);
          const s = 0.72 + 0.18 * (z / amp);
          col.set([s, s * 0.95, s * 0.86], 3 * v);
        }
      }
      // Same split of each cell as the simulator: the diagonal joins (a, b+1) and (a+1, b).
      const index = [];
      for (let b = 0; b + 1 < ny; ++b) {
        for (let a = 0; a + 1 < nx; ++a) {
          const v = b * nx + a;
          index.push(v, v + 1, v + nx, v + 1, v + nx + 1, v + nx);
        }
      }
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
      g.setAttribute('color', new THREE.BufferAttribute(col, 3));
      g.setIndex(index);
      g.computeVertexNormals();
      const field = new THREE.Mesh(g, new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 1,
                                                                       flatShading: true }));
      group.add(field);
      const apron = new THREE.Mesh(new THREE.PlaneGeometry(40, 40), ground);
      apron.position.z = Number.isFinite(hf.outside) ? hf.outside : -0.025;
      group.add(apron);
    } else {
      const plane = new THREE.Mesh(new THREE.PlaneGeometry(40, 40), ground);
      const grid = new THREE.GridHelper(40, 80, 0x9a9384, 0xb3ac9c);
      grid.rotation.x = Math.PI / 2;  // GridHelper lies in x-z; ours lies in x-y
      grid.position.z = 0.001;
      const slope = new THREE.Group();
      slope.add(plane, grid);
      // z = tan(θ) x: the plane's normal (0, 0, 1) turns to (−sin θ, 0, cos θ).
      slope.rotation.y = -THREE.MathUtils.degToRad(terrain.slope_deg || 0);
      group.add(slope);
    }
    this.terrain = group;
    this.scene.add(group);
    this.render();
  }

  /** Poses the robot: base p (x, y, z), q (w, x, y, z), joints {name: angle}, contact bodies. */
  pose(p, q, joints, contactBodies) {
    if (!this.robot) return;
    this.robot.position.set(p[0], p[1], p[2]);
    this.robot.quaternion.set(q[1], q[2], q[3], q[0]);
    for (const [name, angle] of Object.entries(joints)) this.robot.setJointValue(name, angle);
    for (const [name, m] of this.linkMaterials) {
      m.color.setHex(contactBodies.has(name) ? CONTACT_COLOR : BODY_COLOR);
    }
    if (this.follow) {
      const target = new THREE.Vector3(p[0], p[1], Math.max(0.3, p[2]));
      const shift = target.clone().sub(this.controls.target);
      this.controls.target.copy(target);
      this.camera.position.add(shift);
      this.controls.update();
    }
    this.render();
  }

  /** The robot's current joint angles and base pose, read back from the three.js objects. */
  readBack() {
    if (!this.robot) return null;
    const joints = {};
    for (const [name, j] of Object.entries(this.robot.joints)) {
      if (j.jointType !== 'fixed') joints[name] = j.angle;
    }
    const p = this.robot.position, q = this.robot.quaternion;
    return { joints, base: { p: [p.x, p.y, p.z], q: [q.w, q.x, q.y, q.z] } };
  }
}
