// One three.js viewport: renderer, camera, orbit controls, lights; draws on demand.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

export class Viewport {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera = new THREE.PerspectiveCamera(35, 1, 0.01, 1000);
  readonly controls: OrbitControls;
  readonly root = new THREE.Group();
  readonly canvas: HTMLCanvasElement;
  private raf = 0;
  private readonly key: THREE.DirectionalLight;
  private readonly hemi: THREE.HemisphereLight;
  /** Called after every draw. */
  onRender: () => void = () => {};
  /** Called when the user moves the camera. */
  onCamera: () => void = () => {};
  renders = 0;
  /** The last framing, redone on a resize until the user moves the camera. */
  private framing: { box: THREE.Box3; up: THREE.Vector3; points?: ArrayLike<number>[]; viewDir?: THREE.Vector3 } | null = null;

  constructor(readonly host: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, alpha: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
    this.renderer.setClearColor(0x000000, 0);
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    this.canvas = this.renderer.domElement;
    this.canvas.classList.add('view-canvas');
    host.appendChild(this.canvas);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.enableDamping = false;
    this.controls.addEventListener('start', () => (this.framing = null));
    this.controls.addEventListener('change', () => {
      this.request();
      this.onCamera();
    });
    this.hemi = new THREE.HemisphereLight(0xf3f6ff, 0x6b5a48, 1.6);
    this.key = new THREE.DirectionalLight(0xffffff, 2.2);
    const fill = new THREE.DirectionalLight(0xdfe8ff, 0.6);
    fill.position.set(-1, -0.3, -1);
    // The key light rides with the camera (upper left of the viewer), so the lit side faces the room.
    this.camera.add(this.key);
    this.key.position.set(-2, 3, 2);
    this.key.target.position.set(0, 0, -4);
    this.camera.add(this.key.target);
    this.scene.add(this.camera, this.hemi, fill, this.root);
    this.resizeObserver.observe(host);
    this.resize();
  }

  private readonly resizeObserver = new ResizeObserver(() => this.resize());

  /** Stop observing, free the renderer and its WebGL context now (browsers cap live contexts). */
  dispose(): void {
    if (this.raf) cancelAnimationFrame(this.raf);
    this.raf = 0;
    this.resizeObserver.disconnect();
    this.controls.dispose();
    const gl = this.renderer.getContext();
    this.renderer.dispose();
    gl.getExtension('WEBGL_lose_context')?.loseContext();
    this.canvas.remove();
  }

  setUp(up: THREE.Vector3): void {
    this.camera.up.copy(up);
    this.hemi.position.copy(up);
    this.controls.update();
  }

  /** Frame a box: seen from the front, a little from above, at a distance that fits it. */
  fit(box: THREE.Box3, up: THREE.Vector3, points?: ArrayLike<number>[], viewDir?: THREE.Vector3): void {
    this.framing = { box, up, ...(points ? { points } : {}), ...(viewDir ? { viewDir } : {}) };
    this.setUp(up);
    const c = box.getCenter(new THREE.Vector3());
    const r = Math.max(1e-6, box.getBoundingSphere(new THREE.Sphere()).radius);
    const dir = (viewDir ?? defaultViewDir(up)).clone().normalize();
    const fov = (this.camera.fov * Math.PI) / 180;
    const fit = Math.min(fov, 2 * Math.atan(Math.tan(fov / 2) * Math.max(0.3, this.camera.aspect)));
    let d = (r / Math.sin(fit / 2)) * 1.02;
    this.camera.near = d / 100;
    this.camera.far = d * 100;
    this.controls.target.copy(c);
    // The sphere is conservative; move in until the shape (a sample of its points, else the
    // box's corners) fills ~85 % of the view.
    const corners: THREE.Vector3[] = [];
    const total = (points ?? []).reduce((n, a) => n + a.length / 3, 0);
    const every = Math.max(1, Math.ceil(total / 4000));
    for (const a of points ?? [])
      for (let i = 0; 3 * i + 2 < a.length; i += every) corners.push(new THREE.Vector3(a[3 * i]!, a[3 * i + 1]!, a[3 * i + 2]!));
    if (corners.length === 0)
      for (let i = 0; i < 8; i++)
        corners.push(new THREE.Vector3(i & 1 ? box.max.x : box.min.x, i & 2 ? box.max.y : box.min.y, i & 4 ? box.max.z : box.min.z));
    for (let it = 0; it < 6; it++) {
      this.camera.position.copy(c).addScaledVector(dir, d);
      this.camera.lookAt(c);
      this.camera.updateMatrixWorld();
      this.camera.updateProjectionMatrix();
      let m = 0;
      for (const p of corners) {
        const v = p.clone().project(this.camera);
        m = Math.max(m, Math.abs(v.x), Math.abs(v.y));
      }
      if (!(m > 0) || !Number.isFinite(m)) break;
      d *= Math.min(1.5, Math.max(0.5, 0.5 + (0.5 * m) / 0.85));
    }
    this.camera.position.copy(c).addScaledVector(dir, d);
    this.camera.updateProjectionMatrix();
    this.controls.update();
    this.request();
  }

  /** Take another viewport's camera (compare: both views move together). */
  copyCamera(o: Viewport): void {
    this.framing = null;
    this.camera.position.copy(o.camera.position);
    this.camera.up.copy(o.camera.up);
    this.camera.near = o.camera.near;
    this.camera.far = o.camera.far;
    this.controls.target.copy(o.controls.target);
    this.camera.lookAt(this.controls.target);
    this.camera.updateProjectionMatrix();
    this.request();
  }

  request(): void {
    if (this.raf) return;
    this.raf = requestAnimationFrame(() => {
      this.raf = 0;
      this.render();
    });
  }

  render(): void {
    if (this.raf) cancelAnimationFrame(this.raf);
    this.raf = 0;
    if (this.canvas.width === 0 || this.canvas.height === 0) return;
    this.renderer.render(this.scene, this.camera);
    this.renders++;
    this.onRender();
  }

  /** Client (CSS px) position of a world point. */
  toClient(p: THREE.Vector3): [number, number] {
    const v = p.clone().project(this.camera);
    const r = this.canvas.getBoundingClientRect();
    return [r.left + ((v.x + 1) / 2) * r.width, r.top + ((1 - v.y) / 2) * r.height];
  }

  /** Normalised device coordinates of a pointer event. */
  ndc(ev: { clientX: number; clientY: number }): THREE.Vector2 {
    const r = this.canvas.getBoundingClientRect();
    return new THREE.Vector2(((ev.clientX - r.left) / r.width) * 2 - 1, -((ev.clientY - r.top) / r.height) * 2 + 1);
  }

  private resize(): void {
    const w = Math.max(1, this.host.clientWidth);
    const h = Math.max(1, this.host.clientHeight);
    if (this.host.clientWidth === 0 || this.host.clientHeight === 0) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    const f = this.framing;
    if (f) this.fit(f.box, f.up, f.points, f.viewDir);
    this.render();
  }
}

/** A view direction in front of the object, 25° above the horizon, for a given up axis. */
export function defaultViewDir(up: THREE.Vector3): THREE.Vector3 {
  const u = up.clone().normalize();
  // "front": the axis least aligned with up, after z then x.
  const cand = [new THREE.Vector3(0, 0, 1), new THREE.Vector3(0, -1, 0), new THREE.Vector3(1, 0, 0)];
  const front = cand.find((c) => Math.abs(c.dot(u)) < 0.5)!.clone();
  front.addScaledVector(u, -front.dot(u)).normalize();
  const side = new THREE.Vector3().crossVectors(u, front).normalize();
  const a = (25 * Math.PI) / 180;
  return front.multiplyScalar(Math.cos(a)).addScaledVector(u, Math.sin(a)).addScaledVector(side, 0.35).normalize();
}
