// Building a detailed shape's elevation maps from per-key outlines: place each outline (as
// drawn, or fitted onto its key's mesh, retrying the scale of a key the mesh does not cover)
// and call the core's buildDetail. Shared by the app's panel (index.ts) and the widget.
import type { Box } from '../scene/shape';
import type { Problem } from '../solver/problem';
import { type Core, type Detail, detailError, type Rings } from './core';
import { areaCentroid, fitRings } from './svg';

export interface Outline {
  rings: Rings;
  /** Where the key's image lies (the SVG's viewBox, world units). */
  rect: Box;
  /** In mesh units already (drawn over the view): never fitted. */
  exact?: boolean;
}

export interface Built {
  detail: Detail;
  /** Per key, the outline as used and its image rect. */
  placed: { rings: Rings; rect: Box }[];
  /** Per key, the fit's scale adjustment (1 as drawn). */
  scale: number[];
}

/** Fit mode's scale tries for a key whose outline the mesh does not cover (±9 %). */
const SCALES = [1, 0.97, 1.03, 0.94, 1.06, 0.91, 1.09];

/** Key k's outline placed as drawn, or fitted onto the key's mesh (area and centroid) × `scale`. */
export function placeOutline(problem: Problem, k: number, o: Outline, placement: 'drawn' | 'fit', scale = 1): { rings: Rings; rect: Box } {
  if (placement === 'drawn' || o.exact) return { rings: o.rings, rect: o.rect };
  const key = problem.keys[k]!;
  const quads = problem.quads.map((q) => new Float64Array(q.flatMap((n) => key[n]!)));
  const target = areaCentroid(quads);
  const map = fitRings(o.rings, { ...target, area: target.area * scale ** 2 });
  const r = map(new Float64Array([o.rect.minX, o.rect.minY, o.rect.maxX, o.rect.maxY]));
  return { rings: o.rings.map(map), rect: { minX: r[0]!, minY: r[1]!, maxX: r[2]!, maxY: r[3]! } };
}

/** The elevation maps of `outlines` (one per key) on `problem`; throws the core's DetailError. */
export function buildMaps(core: Core, problem: Problem, outlines: Outline[], placement: 'drawn' | 'fit', resolution: number): Built {
  const scale = outlines.map(() => 1);
  const tries = outlines.map(() => 0);
  for (;;) {
    const placed = outlines.map((o, k) => placeOutline(problem, k, o, placement, scale[k]));
    const pts: number[] = [];
    const sizes: number[] = [];
    for (const o of placed)
      for (const r of o.rings) {
        pts.push(...r);
        sizes.push(r.length / 2);
      }
    try {
      const detail = core.buildDetail(
        new Uint32Array(problem.quads.flat()),
        new Float64Array(problem.keys.flat(2)),
        problem.keys.length,
        new Float64Array(pts),
        new Uint32Array(sizes),
        new Uint32Array(placed.map((o) => o.rings.length)),
        JSON.stringify({ resolution }),
      );
      return { detail, placed, scale };
    } catch (e) {
      const de = detailError(e);
      const k = de.key;
      if (placement !== 'fit' || de.code !== 'outline-not-covered' || k === undefined || ++tries[k]! >= SCALES.length) throw de;
      scale[k] = SCALES[tries[k]!]!;
    }
  }
}
