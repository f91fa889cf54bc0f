import { describe, expect, it } from 'vitest';
import {
  ProblemFormatError,
  cloneProblem,
  flatten,
  parseProblem,
  problemFromJson,
  problemText,
  problemToJson,
} from '../../web/solver/problem';
import { Problem3Error, keyFlat, parseProblem3, problem3ToJson, toProblemText } from '../../web/view3d/problem3';
import { readFileSync } from 'node:fs';

const file = (name: string) => readFileSync(new URL(`../../cases/${name}`, import.meta.url), 'utf8');

describe('2D problem files', () => {
  it('a reference case parses and round-trips through problemToJson', () => {
    const p = parseProblem(file('bar-rot90.json'));
    expect(p.quads.length).toBeGreaterThan(0);
    expect(p.keys).toHaveLength(2);
    const again = problemFromJson(JSON.parse(JSON.stringify(problemToJson(p))));
    expect(again).toEqual(p);
    expect(cloneProblem(p)).toEqual(p);
    expect(cloneProblem(p).keys[0]).not.toBe(p.keys[0]);
  });

  it('flatten: quads and keys as typed arrays, key-major; options with the overrides', () => {
    const p = {
      quads: [[0, 1, 2, 3] as [number, number, number, number]],
      keys: [
        [
          [0, 0],
          [1, 0],
          [1, 1],
          [0, 1],
        ] as [number, number][],
        [
          [0, 0],
          [2, 0],
          [2, 1],
          [0, 1],
        ] as [number, number][],
      ],
      material: { young: 2, poisson: 0.25 },
      steps: 8,
      pins: [0],
      energy: 'symmetric' as const,
    };
    const f = flatten(p, { method: 'newton', init: 'arap', steps: 4 });
    expect([...f.quads]).toEqual([0, 1, 2, 3]);
    expect([...f.keys]).toEqual([0, 0, 1, 0, 1, 1, 0, 1, 0, 0, 2, 0, 2, 1, 0, 1]);
    expect(f.nKeys).toBe(2);
    expect(JSON.parse(f.optionsJson)).toEqual({
      young: 2,
      poisson: 0.25,
      steps: 4,
      method: 'newton',
      init: 'arap',
      pins: [0],
      energy: 'symmetric',
    });
    // The options' energy overrides the problem's.
    expect(JSON.parse(flatten(p, { method: 'lbfgs', init: 'linear', energy: 'paper' }).optionsJson)).toMatchObject({
      steps: 8,
      energy: 'paper',
    });
    const t = problemText(p, { method: 'newton', init: 'linear', steps: 2 });
    expect(JSON.parse(t.text)).toMatchObject({ format: 'actual-morph/problem', version: 1, energy: 'symmetric', pins: [0] });
    expect(JSON.parse(t.optionsJson)).toEqual({ steps: 2, method: 'newton', init: 'linear', energy: 'symmetric' });
  });

  it('structural errors are named', () => {
    expect(() => parseProblem('{')).toThrow(ProblemFormatError);
    expect(() => parseProblem('{"format":"other"}')).toThrow(/not an actual-morph\/problem/);
    const base = { format: 'actual-morph/problem', version: 1, quads: [[0, 1, 2, 3]], keys: [[[0, 0]], [[0, 0]]] };
    expect(() => problemFromJson({ ...base, version: 2 })).toThrow(/unsupported version 2/);
    expect(() => problemFromJson({ ...base, quads: [[0, 1, 2]] })).toThrow(/quad 0 is not four node indices/);
    expect(() => problemFromJson({ ...base, keys: [[[0, 0]], [[0, 'x']]] })).toThrow(/key 1, node 0/);
    expect(() => problemFromJson({ ...base, energy: 'wrong' })).toThrow(/"energy" must be/);
    expect(problemFromJson(base).material).toEqual({ young: 1, poisson: 0.3 });
  });
});

describe('3D problem files', () => {
  const shell = {
    format: 'actual-morph/problem',
    version: 1,
    dim: 3,
    quads: [[0, 1, 2, 3]],
    keys: [
      [
        [0, 0, 0],
        [1, 0, 0],
        [1, 1, 0],
        [0, 1, 0],
      ],
      [
        [0, 0, 1],
        [1, 0, 1],
        [1, 1, 1],
        [0, 1, 1],
      ],
    ],
    thickness: 0.1,
    steps: 16,
  };

  it('parse, write back and the solve text with steps overridden', () => {
    const p = parseProblem3(JSON.stringify(shell));
    expect(p.thickness).toBe(0.1);
    expect(problem3ToJson(p)).toMatchObject({ dim: 3, thickness: 0.1, steps: 16 });
    const t = toProblemText(p, { steps: 4, energy: 'symmetric' });
    expect(JSON.parse(t.optionsJson)).toEqual({ steps: 4, method: 'newton', init: 'linear', energy: 'symmetric' });
    expect(JSON.parse(toProblemText(p).optionsJson).steps).toBe(16);
    expect([...keyFlat(p, 1)]).toEqual([0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1]);
  });

  it('errors name the key and node', () => {
    expect(() => parseProblem3(JSON.stringify({ ...shell, dim: 2 }))).toThrow(Problem3Error);
    expect(() => parseProblem3(JSON.stringify({ ...shell, quads: [[0, 1, 2, 9]] }))).toThrow(/refers to node 9/);
    expect(() => parseProblem3(JSON.stringify({ ...shell, keys: [shell.keys[0], shell.keys[1]!.slice(0, 3)] }))).toThrow(
      /key 1 has 3 nodes/,
    );
  });
});
