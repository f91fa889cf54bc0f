// Pick mode: the two keys' fine surfaces side by side; click a point on key A, then its
// partner on key B (a node of the coarse mesh); four nodes make a quad, ordered
// counter-clockwise seen from outside (along the surface normal where key A was clicked).
// Clicking near a node already made reuses it as a corner.
import * as THREE from 'three';
import { FineMesh, PatchMesh, boxOf } from './meshes';
import type { Problem3, Quad, Vec3 } from './problem3';
import type { Mesh3 } from './surface';
import { Viewport } from './viewport';

/** A click that moved less than this (px) picks; more is an orbit drag. */
const CLICK_PX = 5;
/** A click this close (px) to a node reuses it. */
const SNAP_PX = 14;

export type Side = 0 | 1;

interface Hit {
  p: THREE.Vector3;
  n: THREE.Vector3;
}

export class Picker {
  readonly views: [Viewport, Viewport];
  /** Node positions on key A and key B, and key A's outward normal at each. */
  readonly nodes: { a: Vec3; b: Vec3; n: Vec3 }[] = [];
  readonly quads: Quad[] = [];
  /** The corners of the quad being made (node indices). */
  corners: number[] = [];
  /** A point clicked on key A that waits for its partner on key B. */
  pending: Hit | null = null;
  private readonly targets: [THREE.Object3D | null, THREE.Object3D | null] = [null, null];
  private readonly marks: [THREE.Group, THREE.Group] = [new THREE.Group(), new THREE.Group()];
  private readonly labels: [HTMLElement, HTMLElement];
  private patches: [PatchMesh | null, PatchMesh | null] = [null, null];
  private scale = 1;
  onChange: (message: string, bad?: boolean) => void = () => {};

  constructor(hostA: HTMLElement, hostB: HTMLElement) {
    this.views = [new Viewport(hostA), new Viewport(hostB)];
    this.labels = [document.createElement('div'), document.createElement('div')];
    this.views.forEach((v, side) => {
      this.labels[side]!.className = 'pick-labels';
      v.host.appendChild(this.labels[side]!);
      v.root.add(this.marks[side]!);
      v.onRender = () => this.placeLabels(side as Side);
      let down: { x: number; y: number } | null = null;
      v.canvas.addEventListener('pointerdown', (ev) => (down = { x: ev.clientX, y: ev.clientY }));
      v.canvas.addEventListener('pointerup', (ev) => {
        if (!down || Math.hypot(ev.clientX - down.x, ev.clientY - down.y) > CLICK_PX) return;
        down = null;
        this.click(side as Side, ev);
      });
    });
  }

  /** Show the keys: their fine surfaces, or (without) the coarse patches of a problem. */
  setKeys(surfaces: [Mesh3 | null, Mesh3 | null], fallback: Problem3 | null, up: THREE.Vector3): void {
    this.clear();
    this.views.forEach((v, side) => {
      const old = this.targets[side];
      if (old) v.root.remove(old);
      const s = surfaces[side];
      let obj: THREE.Object3D | null = null;
      let box: THREE.Box3 | null = null;
      let pts: ArrayLike<number> | null = null;
      if (s) {
        const m = new FineMesh(s.triangles, s.positions.length / 3, side === 0 ? 0xc98f5e : 0x9bb8a0);
        m.update(s.positions);
        obj = m.mesh;
        box = boxOf(s.positions);
        pts = s.positions;
      } else if (fallback) {
        const q = Uint32Array.from(fallback.quads.flat());
        const x = Float64Array.from(fallback.keys[side]!.flat());
        const pm = new PatchMesh(q, x.length / 3);
        pm.update(x);
        obj = pm.surface;
        box = boxOf(x);
        pts = x;
      }
      this.targets[side] = obj;
      if (obj) v.root.add(obj);
      if (box) {
        v.fit(box, up, pts ? [pts] : undefined);
        this.scale = Math.max(this.scale, box.getSize(new THREE.Vector3()).length());
      }
      v.request();
    });
    this.redraw();
  }

  get hasKeys(): boolean {
    return this.targets[0] !== null && this.targets[1] !== null;
  }

  clear(): void {
    this.nodes.length = 0;
    this.quads.length = 0;
    this.corners = [];
    this.pending = null;
    this.redraw();
  }

  undo(): void {
    if (this.pending) this.pending = null;
    else if (this.corners.length) {
      const c = this.corners.pop()!;
      // A node made for this corner and used by no quad goes too.
      if (c === this.nodes.length - 1 && !this.quads.some((q) => q.includes(c))) this.nodes.pop();
    } else if (this.quads.length) {
      const q = this.quads.pop()!;
      this.corners = q.slice(0, 3);
    }
    this.redraw();
    this.onChange(this.hint());
  }

  /** The problem of the picked mesh (two keys), or null without a quad. */
  problem(steps: number): Problem3 | null {
    if (this.quads.length === 0) return null;
    const used = [...new Set(this.quads.flat())].sort((a, b) => a - b);
    const re = new Map(used.map((n, i) => [n, i]));
    return {
      quads: this.quads.map((q) => q.map((n) => re.get(n)!) as Quad),
      keys: [used.map((n) => this.nodes[n]!.a), used.map((n) => this.nodes[n]!.b)],
      material: { young: 1, poisson: 0.3 },
      steps,
      pins: [],
    };
  }

  hint(): string {
    if (!this.hasKeys) return 'Open two surface files (or a demo) to pick on.';
    if (this.pending) return `Now click the partner point on key B (corner ${this.corners.length + 1} of 4).`;
    if (this.corners.length) return `Corner ${this.corners.length + 1} of 4: click a point on key A (or an existing node).`;
    return this.quads.length
      ? `${this.quads.length} quad${this.quads.length > 1 ? 's' : ''}. Click on key A to start the next quad, or solve.`
      : 'Click a point on key A, then its partner on key B; four pairs make a quad.';
  }

  private raycast(side: Side, ev: { clientX: number; clientY: number }): Hit | null {
    const t = this.targets[side];
    if (!t) return null;
    const v = this.views[side];
    const rc = new THREE.Raycaster();
    rc.setFromCamera(v.ndc(ev), v.camera);
    const hit = rc.intersectObject(t, false)[0];
    if (!hit?.face) return null;
    const n = hit.face.normal.clone().transformDirection(t.matrixWorld);
    return { p: hit.point.clone(), n };
  }

  private nearNode(side: Side, ev: { clientX: number; clientY: number }): number | null {
    let best: number | null = null;
    let bd = SNAP_PX;
    this.nodes.forEach((nd, i) => {
      const [x, y] = this.views[side].toClient(new THREE.Vector3(...(side === 0 ? nd.a : nd.b)));
      const d = Math.hypot(x - ev.clientX, y - ev.clientY);
      if (d < bd) {
        bd = d;
        best = i;
      }
    });
    return best;
  }

  click(side: Side, ev: { clientX: number; clientY: number }): void {
    if (!this.hasKeys) return;
    const near = this.pending ? null : this.nearNode(side, ev);
    if (near !== null) {
      if (this.corners.includes(near)) {
        this.onChange(`Node ${near + 1} is already a corner of this quad.`, true);
        return;
      }
      this.addCorner(near);
      return;
    }
    const hit = this.raycast(side, ev);
    if (!hit) {
      this.onChange(`That click missed key ${side === 0 ? 'A' : 'B'}’s surface.`, true);
      return;
    }
    if (side === 0) {
      this.pending = hit;
      this.redraw();
      this.onChange(this.hint());
      return;
    }
    if (!this.pending) {
      this.onChange('Click on key A first, then its partner on key B.', true);
      return;
    }
    const a = this.pending;
    this.pending = null;
    this.nodes.push({ a: a.p.toArray() as Vec3, b: hit.p.toArray() as Vec3, n: a.n.normalize().toArray() as Vec3 });
    this.addCorner(this.nodes.length - 1);
  }

  private addCorner(i: number): void {
    this.corners.push(i);
    if (this.corners.length < 4) {
      this.redraw();
      this.onChange(this.hint());
      return;
    }
    const q = this.ordered(this.corners);
    this.corners = [];
    if (!q) {
      this.redraw();
      this.onChange('Those four points do not make a quad (three lie on a line?); pick them again.', true);
      return;
    }
    this.quads.push(q);
    this.redraw();
    this.onChange(this.hint());
  }

  /** Counter-clockwise about key A's mean outward normal; null when degenerate. */
  private ordered(c: number[]): Quad | null {
    const P = c.map((i) => new THREE.Vector3(...this.nodes[i]!.a));
    const n = new THREE.Vector3();
    for (const i of c) n.add(new THREE.Vector3(...this.nodes[i]!.n));
    const m = P.reduce((s, p) => s.add(p), new THREE.Vector3()).multiplyScalar(1 / 4);
    if (n.lengthSq() < 1e-20) return null;
    n.normalize();
    const u = P[0]!.clone().sub(m);
    u.addScaledVector(n, -u.dot(n));
    if (u.lengthSq() < 1e-20) return null;
    u.normalize();
    const w = new THREE.Vector3().crossVectors(n, u);
    const ang = c.map((idx, k) => ({ idx, a: Math.atan2(P[k]!.clone().sub(m).dot(w), P[k]!.clone().sub(m).dot(u)) }));
    ang.sort((x, y) => x.a - y.a);
    for (let k = 0; k < 4; k++) if (Math.abs(ang[(k + 1) % 4]!.a - ang[k]!.a) < 1e-6) return null;
    return ang.map((x) => x.idx) as Quad;
  }

  private redraw(): void {
    this.views.forEach((v, side) => {
      const g = this.marks[side]!;
      g.clear();
      this.patches[side]?.dispose();
      this.patches[side] = null;
      const pts = this.nodes.map((nd) => (side === 0 ? nd.a : nd.b));
      if (this.quads.length) {
        const pm = new PatchMesh(Uint32Array.from(this.quads.flat()), pts.length, 4, 0x2f6fd6);
        pm.update(pts.flat());
        const mat = pm.surface.material as THREE.MeshStandardMaterial;
        mat.transparent = true;
        mat.opacity = 0.55;
        mat.depthTest = false;
        pm.surface.renderOrder = 1;
        (pm.edges.material as THREE.LineBasicMaterial).color.setHex(0x0b3d91);
        g.add(pm.group);
        this.patches[side] = pm;
      }
      const dot = (p: Vec3 | THREE.Vector3, colour: number, size: number) => {
        const geo = new THREE.BufferGeometry();
        const a = p instanceof THREE.Vector3 ? p.toArray() : p;
        geo.setAttribute('position', new THREE.Float32BufferAttribute(a, 3));
        const pt = new THREE.Points(
          geo,
          new THREE.PointsMaterial({ color: colour, size, sizeAttenuation: false, depthTest: false, transparent: true }),
        );
        pt.renderOrder = 4;
        g.add(pt);
      };
      pts.forEach((p, i) => {
        dot(p, this.corners.includes(i) ? 0xf0a202 : 0x16191f, this.corners.includes(i) ? 13 : 10);
      });
      if (this.pending && side === 0) dot(this.pending.p, 0xe0452b, 13);
      v.request();
    });
  }

  private placeLabels(side: Side): void {
    const host = this.labels[side]!;
    const v = this.views[side];
    const r = v.canvas.getBoundingClientRect();
    const items: HTMLElement[] = this.nodes.map((nd, i) => {
      const [x, y] = v.toClient(new THREE.Vector3(...(side === 0 ? nd.a : nd.b)));
      const el = document.createElement('span');
      el.textContent = String(i + 1);
      el.style.left = `${x - r.left + 7}px`;
      el.style.top = `${y - r.top - 22}px`;
      return el;
    });
    host.replaceChildren(...items);
  }

  /** Client position of a world point in one of the views (tests). */
  client(side: Side, p: Vec3): [number, number] {
    return this.views[side].toClient(new THREE.Vector3(...p));
  }

  get sceneScale(): number {
    return this.scale;
  }
}
