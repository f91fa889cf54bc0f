// Drawing the 3D shapes: the coarse shell mesh as bilinear patches (Σ Nₐ xₐ evaluated on a
// grid; shaded, edges, nodes) and a fine triangle surface. Geometry only; no morph math.
import * as THREE from 'three';

export const SURFACE_COLOUR = 0xc98f5e;
export const PATCH_COLOUR = 0x8fb3de;
export const EDGE_COLOUR = 0x1b2a4a;

export function surfaceMaterial(colour = SURFACE_COLOUR): THREE.MeshStandardMaterial {
  // Pushed back a little in depth so that mesh lines lying on the surface stay in front.
  return new THREE.MeshStandardMaterial({
    color: colour,
    roughness: 0.55,
    metalness: 0.04,
    side: THREE.DoubleSide,
    polygonOffset: true,
    polygonOffsetFactor: 1,
    polygonOffsetUnits: 1,
  });
}

/** The coarse mesh: every quad a bilinear patch sampled on a G × G grid. */
export class PatchMesh {
  readonly group = new THREE.Group();
  readonly surface: THREE.Mesh;
  readonly edges: THREE.LineSegments;
  readonly nodes: THREE.Points;
  private readonly geo = new THREE.BufferGeometry();
  private readonly edgeGeo = new THREE.BufferGeometry();
  private readonly nodeGeo = new THREE.BufferGeometry();
  private readonly edgePairs: Uint32Array;

  constructor(
    readonly quads: Uint32Array,
    nNodes: number,
    private readonly g = 6,
    colour = PATCH_COLOUR,
  ) {
    const nq = quads.length / 4;
    const per = (g + 1) * (g + 1);
    this.geo.setAttribute('position', new THREE.BufferAttribute(new Float32Array(nq * per * 3), 3));
    const idx: number[] = [];
    for (let q = 0; q < nq; q++)
      for (let j = 0; j < g; j++)
        for (let i = 0; i < g; i++) {
          const a = q * per + j * (g + 1) + i;
          idx.push(a, a + 1, a + g + 2, a, a + g + 2, a + g + 1);
        }
    this.geo.setIndex(idx);
    this.surface = new THREE.Mesh(this.geo, surfaceMaterial(colour));
    // Unique edges (a bilinear patch's edges are the straight segments between its corners).
    const seen = new Set<string>();
    const pairs: number[] = [];
    for (let q = 0; q < nq; q++)
      for (let e = 0; e < 4; e++) {
        const a = quads[4 * q + e]!;
        const b = quads[4 * q + ((e + 1) % 4)]!;
        const k = a < b ? `${a},${b}` : `${b},${a}`;
        if (!seen.has(k)) {
          seen.add(k);
          pairs.push(a, b);
        }
      }
    this.edgePairs = Uint32Array.from(pairs);
    this.edgeGeo.setAttribute('position', new THREE.BufferAttribute(new Float32Array(pairs.length * 3), 3));
    // Visible edges in front; the hidden ones faint (the shape reads as a solid, the mesh stays whole).
    this.edges = new THREE.LineSegments(this.edgeGeo, new THREE.LineBasicMaterial({ color: EDGE_COLOUR, transparent: true, opacity: 0.9 }));
    this.edges.renderOrder = 2;
    const hidden = new THREE.LineSegments(
      this.edgeGeo,
      new THREE.LineBasicMaterial({ color: EDGE_COLOUR, depthTest: false, depthWrite: false, transparent: true, opacity: 0.16 }),
    );
    hidden.renderOrder = 3;
    this.edges.add(hidden);
    this.nodeGeo.setAttribute('position', new THREE.BufferAttribute(new Float32Array(nNodes * 3), 3));
    this.nodes = new THREE.Points(this.nodeGeo, new THREE.PointsMaterial({ color: EDGE_COLOUR, size: 5, sizeAttenuation: false }));
    this.nodes.renderOrder = 3;
    this.group.add(this.surface, this.edges, this.nodes);
  }

  /** Positions: nNodes × 3 (any offset into a larger frame-major array). */
  update(x: ArrayLike<number>, offset = 0): void {
    const g = this.g;
    const pos = this.geo.getAttribute('position') as THREE.BufferAttribute;
    const out = pos.array as Float32Array;
    const nq = this.quads.length / 4;
    let o = 0;
    for (let q = 0; q < nq; q++) {
      const n = [0, 1, 2, 3].map((c) => offset + 3 * this.quads[4 * q + c]!);
      for (let j = 0; j <= g; j++)
        for (let i = 0; i <= g; i++) {
          // Local (ξ, η) ∈ [0, 1]²; corners 0 (0,0), 1 (1,0), 2 (1,1), 3 (0,1).
          const s = i / g;
          const t = j / g;
          const w = [(1 - s) * (1 - t), s * (1 - t), s * t, (1 - s) * t];
          for (let c = 0; c < 3; c++)
            out[o++] = w[0]! * x[n[0]! + c]! + w[1]! * x[n[1]! + c]! + w[2]! * x[n[2]! + c]! + w[3]! * x[n[3]! + c]!;
        }
    }
    pos.needsUpdate = true;
    this.geo.computeVertexNormals();
    this.geo.computeBoundingSphere();
    const e = this.edgeGeo.getAttribute('position') as THREE.BufferAttribute;
    const ea = e.array as Float32Array;
    for (let k = 0; k < this.edgePairs.length; k++) {
      const a = offset + 3 * this.edgePairs[k]!;
      ea[3 * k] = x[a]!;
      ea[3 * k + 1] = x[a + 1]!;
      ea[3 * k + 2] = x[a + 2]!;
    }
    e.needsUpdate = true;
    this.edgeGeo.computeBoundingSphere();
    const p = this.nodeGeo.getAttribute('position') as THREE.BufferAttribute;
    const pa = p.array as Float32Array;
    for (let k = 0; k < pa.length; k++) pa[k] = x[offset + k]!;
    p.needsUpdate = true;
    this.nodeGeo.computeBoundingSphere();
  }

  setColour(c: number): void {
    (this.surface.material as THREE.MeshStandardMaterial).color.setHex(c);
  }

  dispose(): void {
    this.geo.dispose();
    this.edgeGeo.dispose();
    this.nodeGeo.dispose();
  }
}

/** A fine triangle surface whose vertices move (the detailed surface of a frame, or a key's input). */
export class FineMesh {
  readonly geo = new THREE.BufferGeometry();
  readonly mesh: THREE.Mesh;

  constructor(triangles: Uint32Array, nVertices: number, colour = SURFACE_COLOUR) {
    this.geo.setAttribute('position', new THREE.BufferAttribute(new Float32Array(nVertices * 3), 3));
    this.geo.setIndex(new THREE.BufferAttribute(triangles, 1));
    this.mesh = new THREE.Mesh(this.geo, surfaceMaterial(colour));
  }

  update(positions: ArrayLike<number>): void {
    const a = this.geo.getAttribute('position') as THREE.BufferAttribute;
    (a.array as Float32Array).set(positions);
    a.needsUpdate = true;
    this.geo.computeVertexNormals();
    this.geo.computeBoundingSphere();
    this.geo.computeBoundingBox();
  }

  dispose(): void {
    this.geo.dispose();
  }
}

export function boxOf(x: ArrayLike<number>, box = new THREE.Box3()): THREE.Box3 {
  const v = new THREE.Vector3();
  for (let i = 0; i + 2 < x.length; i += 3) box.expandByPoint(v.set(x[i]!, x[i + 1]!, x[i + 2]!));
  return box;
}
