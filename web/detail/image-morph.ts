// The image morph: a fine grid over key 0's detailed shape, each grid point located once
// in the mesh or its boundary strips (the core's `locate`), placed in every key (texture
// coordinates into that key's image) and, per frame, in the frame (the core's `place`
// with the frame's coordinates and blended elevations). The GPU warps both key images
// through that correspondence and cross-dissolves them by t: the classic mesh-warp morph,
// on the physics path.
import * as THREE from 'three';
import type { Box } from '../scene/shape';
import type { Anchors, Detail } from './core';

/** Grid points located per core call (≈ 10–40 ms of the page's time). */
const CHUNK_POINTS = 1200;

export interface KeyImage {
  image: TexImageSource;
  /** Where the image lies in its key's world coordinates (y up). */
  rect: Box;
}

export interface GridStats {
  points: number;
  located: number;
  triangles: number;
  ms: number;
}

const VERT = /* glsl */ `
attribute vec2 uvA;
attribute vec2 uvB;
varying vec2 vA;
varying vec2 vB;
void main() {
  vA = uvA;
  vB = uvB;
  gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
}`;

const FRAG = /* glsl */ `
uniform sampler2D texA;
uniform sampler2D texB;
uniform float t;
varying vec2 vA;
varying vec2 vB;
void main() {
  vec4 a = texture2D(texA, vA);
  vec4 b = texture2D(texB, vB);
  // Cross-dissolve with premultiplied alpha (transparent image backgrounds stay clear).
  vec4 c = mix(vec4(a.rgb * a.a, a.a), vec4(b.rgb * b.a, b.a), t);
  if (c.a < 0.004) discard;
  gl_FragColor = vec4(c.rgb / c.a, c.a);
}`;

export class ImageMorph {
  readonly geometry = new THREE.BufferGeometry();
  readonly mesh: THREE.Mesh;
  private readonly material: THREE.ShaderMaterial;
  private chunks: { anchors: Anchors; from: number; n: number }[] = [];
  private gen = 0;
  private uvs: Float32Array[] = [];
  private textures: THREE.Texture[] = [];
  private segment = -1;
  private pos = new Float32Array();
  ready = false;

  constructor() {
    this.material = new THREE.ShaderMaterial({
      vertexShader: VERT,
      fragmentShader: FRAG,
      uniforms: { texA: { value: null }, texB: { value: null }, t: { value: 0 } },
      transparent: true,
      depthTest: false,
      depthWrite: false,
      side: THREE.DoubleSide,
    });
    this.mesh = new THREE.Mesh(this.geometry, this.material);
    this.mesh.frustumCulled = false;
    this.mesh.visible = false;
  }

  clear(): void {
    for (const c of this.chunks) c.anchors.free();
    this.chunks = [];
    this.gen++;
    for (const t of this.textures) t.dispose();
    this.textures = [];
    this.uvs = [];
    this.ready = false;
    this.segment = -1;
    this.mesh.visible = false;
  }

  /**
   * Build the grid: `cells` cells along the longer side of `box` (key 0's shape), located in
   * key 0; texture coordinates in every key's image. `keys[k]` = key k's node coordinates.
   * Locating costs the core 10–50 µs a point, so it runs in chunks of rows between which
   * the page keeps drawing; `live()` false (a newer build) abandons it.
   */
  async prepare(
    detail: Detail,
    quads: Uint32Array,
    keys: Float64Array[],
    images: KeyImage[],
    box: Box,
    cells: number,
    live: () => boolean,
    progress?: (fraction: number) => void,
  ): Promise<GridStats | null> {
    const t0 = performance.now();
    this.clear();
    const gen = this.gen;
    const w = box.maxX - box.minX;
    const h = box.maxY - box.minY;
    const step = Math.max(w, h) / cells;
    const nx = Math.max(1, Math.ceil(w / step));
    const ny = Math.max(1, Math.ceil(h / step));
    const elevations = keys.map((_, k) => detail.elevations(k));
    // The boundary ribbon: rows of points at elevations (min(e, 0) − c, min(e, 0), e) on
    // every boundary sample (the core's outline of key 0 at those elevations): from one and
    // a half grid cells inside, past the mesh edge, to the outline itself, so the image
    // reaches the outline exactly where the grid's cells are cut off along it.
    const key0 = keys[0]!;
    const e0 = elevations[0]!;
    const c = 1.5 * step;
    const rowsE = [e0.map((e) => Math.min(e, 0) - c), e0.map((e) => Math.min(e, 0)), e0];
    const rowPts = rowsE.map((e) => {
      const o = detail.outline(key0, e);
      const p = o.points();
      o.free();
      return p;
    });
    const ringOutline = detail.outline(key0, e0);
    const ringSizes = ringOutline.ringSizes();
    ringOutline.free();
    const nr = rowPts[0]!.length / 2;
    const ng = (nx + 1) * (ny + 1);
    const np = ng + nr * rowPts.length;
    const pts = new Float64Array(2 * np);
    for (let j = 0, p = 0; j <= ny; j++)
      for (let i = 0; i <= nx; i++) {
        pts[p++] = box.minX + (i * w) / nx;
        pts[p++] = box.minY + (j * h) / ny;
      }
    rowPts.forEach((rp, r) => {
      pts.set(rp, 2 * (ng + r * nr));
    });
    const kinds = new Uint8Array(np);
    const index = new Uint32Array(np);
    const chunks: { anchors: Anchors; from: number; n: number }[] = [];
    const uvs = keys.map(() => new Float32Array(2 * np));
    const abandon = () => {
      for (const c of chunks) c.anchors.free();
      return null;
    };
    for (let from = 0; from < np; from += CHUNK_POINTS) {
      const n = Math.min(CHUNK_POINTS, np - from);
      const anchors = detail.locate(0, pts.subarray(2 * from, 2 * (from + n)));
      kinds.set(anchors.kinds(), from);
      index.set(anchors.index(), from);
      // Texture coordinates: each point placed in key k with key k's elevations, in image k's rect.
      keys.forEach((coords, k) => {
        const q = detail.place(anchors, coords, elevations[k]!);
        const r = images[k]!.rect;
        const uv = uvs[k]!;
        for (let p = 0; p < n; p++) {
          uv[2 * (from + p)] = (q[2 * p]! - r.minX) / (r.maxX - r.minX || 1);
          uv[2 * (from + p) + 1] = (q[2 * p + 1]! - r.minY) / (r.maxY - r.minY || 1);
        }
      });
      chunks.push({ anchors, from, n });
      progress?.(Math.min(1, (from + n) / np));
      await new Promise((r) => setTimeout(r, 0));
      if (!live() || gen !== this.gen) {
        anchors.free();
        return abandon();
      }
    }
    // The element each point belongs to (strip and corner points: their edge's element).
    const edges = detail.boundaryEdges();
    const nq = quads.length / 4;
    const edgeQuad = new Int32Array(edges.length / 2).fill(-1);
    {
      const byPair = new Map<string, number>();
      for (let e = 0; e < nq; e++)
        for (let a = 0; a < 4; a++) {
          const [u, v] = [quads[4 * e + a]!, quads[4 * e + ((a + 1) % 4)]!];
          byPair.set(u < v ? `${u},${v}` : `${v},${u}`, e);
        }
      for (let k = 0; k < edgeQuad.length; k++) {
        const [u, v] = [edges[2 * k]!, edges[2 * k + 1]!];
        edgeQuad[k] = byPair.get(u < v ? `${u},${v}` : `${v},${u}`) ?? -1;
      }
    }
    const elem = new Int32Array(np);
    let located = 0;
    for (let p = 0; p < np; p++) {
      const k = kinds[p]!;
      elem[p] = k === 0 ? -1 : k === 1 ? index[p]! : edgeQuad[index[p]!]!;
      if (elem[p]! >= 0) located++;
    }
    // Elements are neighbours when they share a node (a grid cell spanning a gap between
    // two limbs would otherwise be stretched across it).
    const near = (a: number, b: number): boolean => {
      if (a === b) return true;
      for (let i = 0; i < 4; i++) for (let j = 0; j < 4; j++) if (quads[4 * a + i] === quads[4 * b + j]) return true;
      return false;
    };
    const tri: number[] = [];
    const ok = (a: number, b: number, c: number): boolean => {
      const [ea, eb, ec] = [elem[a]!, elem[b]!, elem[c]!];
      return ea >= 0 && eb >= 0 && ec >= 0 && near(ea, eb) && near(eb, ec) && near(ea, ec);
    };
    for (let j = 0; j < ny; j++)
      for (let i = 0; i < nx; i++) {
        const a = j * (nx + 1) + i;
        const b = a + 1;
        const c = a + nx + 1;
        const d = c + 1;
        if (ok(a, b, d)) tri.push(a, b, d);
        if (ok(a, d, c)) tri.push(a, d, c);
      }
    // Ribbon quads between consecutive samples of each ring and consecutive rows.
    for (let r = 0; r + 1 < rowPts.length; r++)
      for (let ring = 0, at = 0; ring < ringSizes.length; at += ringSizes[ring]!, ring++) {
        const m = ringSizes[ring]!;
        for (let i = 0; i < m; i++) {
          const a = ng + r * nr + at + i;
          const b = ng + r * nr + at + ((i + 1) % m);
          const [c, d] = [a + nr, b + nr];
          // Rows that coincide (the outline inside the mesh: min(e, 0) = e) make no triangles
          // (each one costs, even empty, in software WebGL).
          const same = (u: number, v: number) => pts[2 * u] === pts[2 * v] && pts[2 * u + 1] === pts[2 * v + 1];
          if (same(a, c) && same(b, d)) continue;
          if (kinds[a] && kinds[b] && kinds[c] && kinds[d]) tri.push(a, b, d, a, d, c);
        }
      }
    this.uvs = uvs;
    this.textures = images.map((im) => {
      const t = new THREE.Texture(im.image);
      t.colorSpace = THREE.NoColorSpace;
      t.wrapS = t.wrapT = THREE.ClampToEdgeWrapping;
      // No mipmaps: the images are drawn near their own size, and trilinear sampling of
      // two textures is the costly part of a frame in software WebGL.
      t.minFilter = THREE.LinearFilter;
      t.generateMipmaps = false;
      t.needsUpdate = true;
      return t;
    });
    this.pos = new Float32Array(3 * np);
    this.geometry.dispose();
    this.geometry.setIndex(tri);
    this.geometry.setAttribute('position', new THREE.BufferAttribute(this.pos, 3));
    this.geometry.setAttribute('uvA', new THREE.BufferAttribute(this.uvs[0]!, 2));
    this.geometry.setAttribute('uvB', new THREE.BufferAttribute(this.uvs[Math.min(1, this.uvs.length - 1)]!, 2));
    this.chunks = chunks;
    this.ready = tri.length > 0;
    return { points: np, located, triangles: tri.length / 3, ms: performance.now() - t0 };
  }

  /** Place the grid in a frame (coordinates, key segment, t) and set the dissolve. */
  update(detail: Detail, coords: Float64Array, segment: number, t: number): void {
    if (!this.ready) return;
    const v = detail.blend(segment, t);
    const p = this.pos;
    for (const c of this.chunks) {
      const q = detail.place(c.anchors, coords, v);
      for (let i = 0, o = 3 * c.from; i < c.n; i++, o += 3) {
        p[o] = q[2 * i]!;
        p[o + 1] = q[2 * i + 1]!;
      }
    }
    this.geometry.attributes.position!.needsUpdate = true;
    if (segment !== this.segment) {
      const k = Math.min(segment + 1, this.uvs.length - 1);
      this.geometry.setAttribute('uvA', new THREE.BufferAttribute(this.uvs[segment]!, 2));
      this.geometry.setAttribute('uvB', new THREE.BufferAttribute(this.uvs[k]!, 2));
      this.material.uniforms.texA!.value = this.textures[segment];
      this.material.uniforms.texB!.value = this.textures[k];
      this.segment = segment;
    }
    this.material.uniforms.t!.value = t;
  }
}
