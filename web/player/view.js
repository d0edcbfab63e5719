// The three.js scene: one mesh whose positions and normals are replaced by each frame shown,
// lit, with orbit controls; the camera frames the first frame's bounding box. A frame with
// another level mesh (level of detail) gets new buffers; the camera stays.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

export const BACKGROUND = 0x2a2e37;

export class View {
  constructor(canvas) {
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(BACKGROUND);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(1, 2, 3);
    this.scene.add(sun);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.addEventListener('change', () => { this.dirty = true; });
    this.mesh = null;
    this.dirty = true; // render() draws only after a change
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
  }

  resize() {
    const { clientWidth: w, clientHeight: h } = this.canvas;
    if (!w || !h)
      return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  /** A new mesh for the stream, placed from its first frame. */
  setMesh(frame) {
    this.clear();
    const material = new THREE.MeshStandardMaterial({ color: 0xd9a066, roughness: 0.6,
                                                      metalness: 0.05, side: THREE.DoubleSide });
    this.mesh = new THREE.Mesh(this.geometry(frame.mesh), material);
    this.mesh.frustumCulled = false; // the animation moves beyond the first frame's bounds
    this.scene.add(this.mesh);
    this.update(frame);
    const g = this.mesh.geometry;
    g.computeBoundingSphere();
    const { center, radius } = g.boundingSphere;
    const r = radius > 0 ? radius : 1;
    this.controls.target.copy(center);
    this.camera.position.copy(center).add(new THREE.Vector3(0.9, 0.7, 1.6).normalize()
                                              .multiplyScalar(2.9 * r));
    this.camera.near = r / 100;
    this.camera.far = r * 100;
    this.camera.updateProjectionMatrix();
    this.controls.update();
  }

  // Buffers for a level mesh (frame.mesh: its indices are a copy, kept as the index buffer).
  geometry(levelMesh) {
    const g = new THREE.BufferGeometry();
    g.setIndex(new THREE.BufferAttribute(levelMesh.indices, 1));
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * levelMesh.vertices), 3));
    g.setAttribute('normal', new THREE.BufferAttribute(new Float32Array(3 * levelMesh.vertices), 3));
    g.userData.levelMesh = levelMesh;
    return g;
  }

  /** Shows a decoded frame (copied into the mesh's buffers: the frame's views are valid only
   * until the decoder's next call); a frame of another level mesh first gets its buffers. */
  update(frame) {
    if (this.mesh.geometry.userData.levelMesh !== frame.mesh) {
      this.mesh.geometry.dispose();
      this.mesh.geometry = this.geometry(frame.mesh);
    }
    const g = this.mesh.geometry;
    g.attributes.position.array.set(frame.positions);
    g.attributes.position.needsUpdate = true;
    g.attributes.normal.array.set(frame.normals);
    g.attributes.normal.needsUpdate = true;
    this.dirty = true;
  }

  render() {
    if (!this.dirty)
      return;
    this.dirty = false;
    this.renderer.render(this.scene, this.camera);
  }

  clear() {
    if (this.mesh) {
      this.scene.remove(this.mesh);
      this.mesh.geometry.dispose();
      this.mesh.material.dispose();
      this.mesh = null;
      this.dirty = true;
    }
  }
}
