import { describe, expect, it } from 'vitest';
import { sameQuads, shellWarmStart, warmStart } from '../../web/session/warm';
import type { Problem } from '../../web/solver/problem';

/** Two quads side by side (6 nodes), `nk` keys, key k shifted by k in x. */
function strip(nk: number, move: (k: number, n: number) => [number, number] = () => [0, 0]): Problem {
  const base: [number, number][] = [
    [0, 0],
    [1, 0],
    [2, 0],
    [0, 1],
    [1, 1],
    [2, 1],
  ];
  return {
    quads: [
      [0, 1, 4, 3],
      [1, 2, 5, 4],
    ],
    keys: Array.from({ length: nk }, (_, k) => base.map(([x, y], n) => [x + k + move(k, n)[0], y + move(k, n)[1]] as [number, number])),
    material: { young: 1, poisson: 0.3 },
    steps: 8,
    pins: [],
  };
}

/** A path of `nk` keys at `steps`: frame f's value j is f * 1000 + j. */
function source(problem: Problem, steps: number) {
  const nNodes = problem.keys[0]!.length;
  const nFrames = (problem.keys.length - 1) * steps + 1;
  const frames = new Float64Array(nFrames * nNodes * 2);
  for (let f = 0; f < nFrames; f++) for (let j = 0; j < 2 * nNodes; j++) frames[f * 2 * nNodes + j] = f * 1000 + j;
  return { frames, nFrames, nNodes, problem };
}

describe('warmStart (2D)', () => {
  it('takes every stride-th frame when the inputs are unchanged', () => {
    const p = strip(3);
    const s = source(p, 8);
    const w = warmStart(s, p, 4)!;
    expect(w.length).toBe((2 * 4 + 1) * 12);
    for (let f = 0; f <= 8; f++) expect(w[f * 12 + 5]).toBe(2 * f * 1000 + 5);
  });

  it('leaves a dragged key to the core: the frames are the path’s, key frames included', () => {
    const p0 = strip(3);
    // Node 4 of key 1 (the middle key) moved by (0.4, −0.2): the core blends that in.
    const p1 = strip(3, (k, n) => (k === 1 && n === 4 ? [0.4, -0.2] : [0, 0]));
    const w = warmStart(source(p0, 4), p1, 4)!;
    for (let f = 0; f <= 8; f++) for (const j of [0, 8, 9]) expect(w[f * 12 + j]).toBe(f * 1000 + j);
  });

  it('refuses a path that does not fit', () => {
    const p = strip(2);
    const s = source(p, 8);
    expect(warmStart(s, p, 3)).toBeUndefined(); // 8 is not a multiple of 3
    expect(warmStart(s, strip(3), 4)).toBeUndefined(); // another key count
    const other = { ...p, quads: [p.quads[1]!, p.quads[0]!] };
    expect(warmStart(s, other, 4)).toBeUndefined(); // another mesh
    expect(warmStart({ ...s, nNodes: 5 }, p, 4)).toBeUndefined();
  });

  it('sameQuads compares node by node', () => {
    expect(sameQuads([[0, 1, 2, 3]], [[0, 1, 2, 3]])).toBe(true);
    expect(sameQuads([[0, 1, 2, 3]], [[0, 1, 3, 2]])).toBe(false);
    expect(sameQuads([[0, 1, 2, 3]], [])).toBe(false);
  });
});

describe('shellWarmStart (3D)', () => {
  it('interleaves positions and directors per node, every stride-th frame', () => {
    const nNodes = 2;
    const nFrames = 9; // two keys, 8 steps
    const frames = Float64Array.from({ length: nFrames * nNodes * 3 }, (_, i) => i);
    const directors = Float64Array.from({ length: nFrames * nNodes * 3 }, (_, i) => -i);
    const w = shellWarmStart({ frames, directors, nFrames, nNodes }, 2, 4)!;
    expect(w.length).toBe(5 * nNodes * 6);
    // Start frame 1, node 1 ← path frame 2, node 1.
    const src = (2 * nNodes + 1) * 3;
    expect([...w.subarray((1 * nNodes + 1) * 6, (1 * nNodes + 1) * 6 + 6)]).toEqual([src, src + 1, src + 2, -src, -src - 1, -src - 2]);
  });

  it('refuses another step ladder or missing directors', () => {
    const p = { frames: new Float64Array(54), directors: new Float64Array(54), nFrames: 9, nNodes: 2 };
    expect(shellWarmStart(p, 2, 3)).toBeUndefined();
    expect(shellWarmStart({ ...p, directors: new Float64Array(0) }, 2, 4)).toBeUndefined();
  });
});
