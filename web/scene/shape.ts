// Bilinear shape functions of the quad element (the paper's Eq. 9) and the per-patch
// sampling grid used to draw each element as its FE interpolation. Drawing only.

/** Corner (ξₐ, ηₐ) of nodes 0..3: (−1,−1), (1,−1), (1,1), (−1,1). */
const XI = [-1, 1, 1, -1];
const ETA = [-1, -1, 1, 1];

/** N_a(ξ, η) = ¼(1 + ξₐξ)(1 + ηₐη), a = 0..3. */
export function shape(xi: number, eta: number, out: Float32Array | number[] = new Float32Array(4)): Float32Array | number[] {
  for (let a = 0; a < 4; a++) out[a] = 0.25 * (1 + XI[a]! * xi) * (1 + ETA[a]! * eta);
  return out;
}

/** Shape-function weights of a (k+1)×(k+1) grid over [−1,1]², row-major in η then ξ: 4 per vertex. */
export function gridWeights(k: number): Float32Array {
  const w = new Float32Array((k + 1) * (k + 1) * 4);
  const n = [0, 0, 0, 0];
  for (let j = 0; j <= k; j++)
    for (let i = 0; i <= k; i++) {
      shape(-1 + (2 * i) / k, -1 + (2 * j) / k, n);
      w.set(n, 4 * (j * (k + 1) + i));
    }
  return w;
}

/** Evaluate Σ Nₐ Xₐ for quad `q` (corner node ids) of a flat coordinate frame. */
export function interpolate(
  frame: ArrayLike<number>,
  off: number,
  q: ArrayLike<number>,
  w: ArrayLike<number>,
  wi: number,
): [number, number] {
  let x = 0;
  let y = 0;
  for (let a = 0; a < 4; a++) {
    const n = q[a]!;
    const wa = w[wi + a]!;
    x += wa * frame[off + 2 * n]!;
    y += wa * frame[off + 2 * n + 1]!;
  }
  return [x, y];
}

/** Edges of the mesh (deduplicated), and the boundary edges (used by one quad). */
export function meshEdges(quads: Uint32Array): { all: number[]; boundary: number[] } {
  const count = new Map<string, [number, number, number]>();
  for (let e = 0; e < quads.length / 4; e++)
    for (let a = 0; a < 4; a++) {
      const i = quads[4 * e + a]!;
      const j = quads[4 * e + ((a + 1) % 4)]!;
      const key = i < j ? `${i},${j}` : `${j},${i}`;
      const c = count.get(key);
      if (c) c[2]++;
      else count.set(key, [i, j, 1]);
    }
  const all: number[] = [];
  const boundary: number[] = [];
  for (const [i, j, c] of count.values()) {
    all.push(i, j);
    if (c === 1) boundary.push(i, j);
  }
  return { all, boundary };
}

export interface Box {
  minX: number;
  minY: number;
  maxX: number;
  maxY: number;
}

/** Bounding box of flat coordinates (all frames). */
export function bounds(coords: ArrayLike<number>, into?: Box): Box {
  const b = into ?? { minX: Infinity, minY: Infinity, maxX: -Infinity, maxY: -Infinity };
  for (let i = 0; i + 1 < coords.length; i += 2) {
    const x = coords[i]!;
    const y = coords[i + 1]!;
    if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
    if (x < b.minX) b.minX = x;
    if (x > b.maxX) b.maxX = x;
    if (y < b.minY) b.minY = y;
    if (y > b.maxY) b.maxY = y;
  }
  return b;
}
