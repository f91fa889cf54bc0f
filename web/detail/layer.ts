// Drawing of a detailed shape over the morph view (three.js): per frame the frame's
// detailed outline (the core's outlineAt: the solved mesh frame + elevations blended
// between its two keys) as a filled shape and a line, the coarse mesh over it, and the
// image morph (image-morph.ts). Geometry comes from the core; this file only draws.
import * as THREE from 'three';
import type { MorphView } from '../scene/view';
import { meshEdges } from '../scene/shape';
import { rings, type Detail, type Rings } from './core';
import { ImageMorph } from './image-morph';

const FILL = 0xd9a441;
/** Outline width on screen (CSS px). */
const LINE_PX = 2;
const INK = 0x1d2430;

export interface LayerStyle {
  outline: boolean;
  fill: boolean;
  image: boolean;
  mesh: boolean;
}

/** Which key segment and blend weight frame f is at (last frame: last segment, t = 1). */
export function frameBlend(nKeys: number, nFrames: number, f: number): { segment: number; t: number } | null {
  if (nKeys < 2) return { segment: 0, t: 0 };
  const steps = (nFrames - 1) / (nKeys - 1);
  if (!Number.isInteger(steps) || steps < 1) return null;
  const segment = Math.min(Math.floor(f / steps), nKeys - 2);
  return { segment, t: (f - segment * steps) / steps };
}

/** Signed area of a ring (x, y pairs). */
function area(r: Float64Array): number {
  let a = 0;
  for (let i = 0, n = r.length / 2; i < n; i++) {
    const j = (i + 1) % n;
    a += r[2 * i]! * r[2 * j + 1]! - r[2 * j]! * r[2 * i + 1]!;
  }
  return a / 2;
}

function inside(r: Float64Array, x: number, y: number): boolean {
  let c = false;
  for (let i = 0, n = r.length / 2, j = n - 1; i < n; j = i++) {
    const [xi, yi, xj, yj] = [r[2 * i]!, r[2 * i + 1]!, r[2 * j]!, r[2 * j + 1]!];
    if (yi > y !== yj > y && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) c = !c;
  }
  return c;
}

const toV2 = (r: Float64Array): THREE.Vector2[] =>
  Array.from({ length: r.length / 2 }, (_, i) => new THREE.Vector2(r[2 * i], r[2 * i + 1]));

/** Triangles (flat x, y, z positions) filling rings by the even-odd rule (holes in outer rings). */
export function fillTriangles(rs: Rings, z: number): Float32Array {
  const depth = rs.map((r, i) => rs.reduce((d, o, j) => (j !== i && r.length > 0 && inside(o, r[0]!, r[1]!) ? d + 1 : d), 0));
  const out: number[] = [];
  rs.forEach((r, i) => {
    if (depth[i]! % 2 === 1 || r.length < 6) return;
    const holes = rs.filter((h, j) => depth[j] === depth[i]! + 1 && h.length >= 6 && inside(r, h[0]!, h[1]!));
    const contour = toV2(r);
    const hv = holes.map(toV2);
    if (area(r) < 0) contour.reverse();
    for (const h of hv) if (THREE.ShapeUtils.isClockWise(h) === false) h.reverse();
    const tris = THREE.ShapeUtils.triangulateShape(contour, hv);
    const all = contour.concat(...hv);
    for (const t of tris) for (const k of t) out.push(all[k]!.x, all[k]!.y, z);
  });
  return new Float32Array(out);
}

export class DetailLayer {
  readonly group = new THREE.Group();
  private detail: Detail | null = null;
  private nKeys = 0;
  private quads: Uint32Array = new Uint32Array();
  private readonly fill: THREE.Mesh;
  private readonly fillGeometry = new THREE.BufferGeometry();
  private readonly line: THREE.Mesh;
  private readonly lineGeometry = new THREE.BufferGeometry();
  private readonly wire: THREE.LineSegments;
  private wireEdges: number[] = [];
  private lineCapacity = -1;
  private linePos = new Float32Array();
  private drawn: { result: unknown; frame: number; style: string } = { result: null, frame: -1, style: '' };
  private style: LayerStyle = { outline: true, fill: true, image: true, mesh: true };
  readonly image: ImageMorph;
  /** The last frame's outline (world units), for tests and export. */
  lastOutline: Rings = [];
  /** Per update: ms spent on the frame's geometry (outline, fill, image placement). */
  lastUpdateMs = 0;
  onUpdate: ((frame: number, ms: number) => void) | null = null;

  constructor(private readonly view: MorphView) {
    this.fill = new THREE.Mesh(
      this.fillGeometry,
      new THREE.MeshBasicMaterial({ color: FILL, depthTest: false, depthWrite: false, side: THREE.DoubleSide }),
    );
    this.fill.renderOrder = 5;
    this.fill.frustumCulled = false;
    this.line = new THREE.Mesh(
      this.lineGeometry,
      new THREE.MeshBasicMaterial({ color: INK, depthTest: false, depthWrite: false, side: THREE.DoubleSide }),
    );
    this.line.renderOrder = 8;
    this.line.frustumCulled = false;
    this.wire = new THREE.LineSegments(
      new THREE.BufferGeometry(),
      new THREE.LineBasicMaterial({ color: 0x1d3f7a, transparent: true, opacity: 0.55, depthTest: false, depthWrite: false }),
    );
    this.wire.renderOrder = 7;
    this.wire.frustumCulled = false;
    this.image = new ImageMorph();
    this.image.mesh.renderOrder = 6;
    this.group.add(this.fill, this.image.mesh, this.wire, this.line);
    this.group.visible = false;
  }

  get active(): boolean {
    return this.detail !== null;
  }

  setStyle(s: Partial<LayerStyle>): void {
    this.style = { ...this.style, ...s };
    this.invalidate();
  }

  getStyle(): LayerStyle {
    return { ...this.style };
  }

  /** Show a built detail (or none) for a mesh with these quads. */
  setDetail(detail: Detail | null, quads: Uint32Array, nKeys: number): void {
    this.detail = detail;
    this.nKeys = nKeys;
    if (quads !== this.quads) {
      this.quads = quads;
      this.wireEdges = meshEdges(quads).all;
      this.wire.geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(this.wireEdges.length * 3), 3));
    }
    this.group.visible = detail !== null;
    this.invalidate();
  }

  invalidate(): void {
    this.drawn = { result: null, frame: -1, style: '' };
    this.view.requestRender();
  }

  /** Bring the geometry to frame f of the view's path (called before each render). */
  update(f: number): void {
    const r = this.view.result;
    const d = this.detail;
    if (!d || !r) return;
    // The line's width is set in world units from the zoom: a new zoom is a new drawing.
    const zoom = this.view.toScreen(1, 0)[0] - this.view.toScreen(0, 0)[0];
    const styleKey = `${JSON.stringify(this.style)} ${zoom.toFixed(3)}`;
    if (this.drawn.result === r && this.drawn.frame === f && this.drawn.style === styleKey) return;
    const t0 = performance.now();
    this.drawn = { result: r, frame: f, style: styleKey };
    const b = frameBlend(this.nKeys, r.nFrames, f);
    const nn = r.nNodes;
    if (!b || nn * 2 * this.nKeys === 0) return;
    const coords = r.frames.subarray(f * nn * 2, (f + 1) * nn * 2);
    let rs: Rings;
    try {
      rs = rings(d.outlineAt(coords, b.segment, b.t));
    } catch {
      // A frame the core cannot rebuild (e.g. a path of another mesh for one render): skip.
      return;
    }
    this.lastOutline = rs;
    // Fill: a flat colour, unless the image morph fills the shape.
    const imageOn = this.style.image && this.image.ready;
    this.fill.visible = this.style.fill && !imageOn;
    if (this.fill.visible) this.fillGeometry.setAttribute('position', new THREE.BufferAttribute(fillTriangles(rs, 0), 3));
    // Outline.
    this.line.visible = this.style.outline;
    if (this.style.outline) {
      this.updateLine(rs);
    }
    // The coarse mesh.
    this.wire.visible = this.style.mesh;
    if (this.style.mesh) {
      const a = this.wire.geometry.attributes.position as THREE.BufferAttribute;
      const w = a.array as Float32Array;
      this.wireEdges.forEach((n, i) => {
        w[3 * i] = coords[2 * n]!;
        w[3 * i + 1] = coords[2 * n + 1]!;
        w[3 * i + 2] = 0;
      });
      a.needsUpdate = true;
    }
    // The image morph.
    this.image.mesh.visible = this.style.image && this.image.ready;
    if (this.image.mesh.visible) {
      try {
        this.image.update(d, coords, b.segment, b.t);
      } catch {
        this.image.mesh.visible = false; // the grid belongs to another mesh until it is rebuilt
      }
    }
    this.lastUpdateMs = performance.now() - t0;
    this.onUpdate?.(f, this.lastUpdateMs);
  }

  /**
   * The outline as a ribbon of triangles LINE_PX wide on screen (each point offset both
   * ways along the bisecting normal), one buffer updated in place: cheaper than fat-line
   * instancing in software WebGL.
   */
  private updateLine(rs: Rings): void {
    let n = 0;
    for (const ring of rs) n += ring.length / 2;
    if (n !== this.lineCapacity) {
      this.lineCapacity = n;
      this.linePos = new Float32Array(n * 2 * 3);
      const index: number[] = [];
      let at = 0;
      for (const ring of rs) {
        const m = ring.length / 2;
        for (let i = 0; i < m; i++) {
          const [a, b] = [2 * (at + i), 2 * (at + ((i + 1) % m))];
          index.push(a, b, b + 1, a, b + 1, a + 1);
        }
        at += m;
      }
      this.lineGeometry.dispose();
      this.lineGeometry.setIndex(index);
      this.lineGeometry.setAttribute('position', new THREE.BufferAttribute(this.linePos, 3));
    }
    // World units per CSS pixel, from the view's projection.
    const [x0] = this.view.toScreen(0, 0);
    const [x1] = this.view.toScreen(1, 0);
    const hw = (0.5 * LINE_PX) / Math.max(1e-9, Math.abs(x1 - x0));
    const p = this.linePos;
    let o = 0;
    for (const ring of rs) {
      const m = ring.length / 2;
      for (let i = 0; i < m; i++) {
        const [px, py] = [ring[2 * ((i + m - 1) % m)]!, ring[2 * ((i + m - 1) % m) + 1]!];
        const [nx, ny] = [ring[2 * ((i + 1) % m)]!, ring[2 * ((i + 1) % m) + 1]!];
        let [dx, dy] = [nx - px, ny - py];
        const L = Math.hypot(dx, dy) || 1;
        [dx, dy] = [dx / L, dy / L];
        const [x, y] = [ring[2 * i]!, ring[2 * i + 1]!];
        p[o++] = x - dy * hw;
        p[o++] = y + dx * hw;
        p[o++] = 0;
        p[o++] = x + dy * hw;
        p[o++] = y - dx * hw;
        p[o++] = 0;
      }
    }
    this.lineGeometry.attributes.position!.needsUpdate = true;
  }
}
