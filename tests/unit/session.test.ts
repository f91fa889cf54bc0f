import { describe, expect, it } from 'vitest';
import { MorphSession, ladderFrames, signature, stepsOf, withSteps, type SessionEvents } from '../../web/session/session';
import { SolverError } from '../../web/session/errors';
import type { Problem } from '../../web/solver/problem';
import type { SolveInput } from '../../web/solver/protocol';
import { FakeSolver, flush, path2d, square } from './fake-solver';

function input(p: Problem = square(), init: 'linear' | 'arap' = 'linear'): Extract<SolveInput, { kind: 'plane' }> {
  return { kind: 'plane', problem: p, options: { method: 'newton', init } };
}

/** Every event of the session, in order. */
function record(s: MorphSession) {
  const log: { type: keyof SessionEvents; value: unknown }[] = [];
  for (const t of ['start', 'progress', 'level', 'path', 'error', 'cancelled', 'state'] as const)
    s.on(t, (v) => log.push({ type: t, value: v }));
  return log;
}

describe('MorphSession', () => {
  it('latest wins: an older solve that answers last is dropped', async () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const log = record(s);
    const first = s.solve({ input: input(square(1)) });
    const second = s.solve({ input: input(square(2)) });
    const [a, b] = f.of('run');
    const rb = path2d(4, 5);
    b!.resolve(rb as never);
    a!.resolve(path2d(4, 5) as never);
    expect(await second).toBe(rb);
    expect(await first).toBeNull();
    const paths = log.filter((e) => e.type === 'path');
    expect(paths).toHaveLength(1);
    expect((paths[0]!.value as { result: unknown }).result).toBe(rb);
    expect(s.shown?.result).toBe(rb);
    expect(s.solving).toBe(false);
  });

  it('emits start with the ladder, progress, and state on and off', async () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const log = record(s);
    const p = s.solve({ input: input() });
    expect(log.map((e) => e.type)).toEqual(['state', 'start']);
    expect((log[1]!.value as { ladder: number[] }).ladder).toEqual(ladderFrames(4, 2));
    f.of('run')[0]!.opts!.onProgress!({ level: 1, nLevels: 2, steps: 4, frames: 5, iteration: 3, energy: 0.5 });
    f.of('run')[0]!.resolve(path2d(4, 5) as never);
    await p;
    expect(log.map((e) => e.type)).toEqual(['state', 'start', 'progress', 'path', 'state']);
    expect((log[2]!.value as { ladder: number[] }).ladder).toEqual([3, 5]);
    expect(log[4]!.value).toEqual({ solving: false });
  });

  it('an ARAP start solves one level: the ladder is the final frame count', () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const log = record(s);
    void s.solve({ input: input(square(), 'arap') });
    expect((log.find((e) => e.type === 'start')!.value as { ladder: number[] }).ladder).toEqual([5]);
  });

  it('level previews: numbered, with the ladder length from progress; kept and marked after cancel', async () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const log = record(s);
    const p = s.solve({ input: input(), levels: true });
    const run = f.of('run')[0]!;
    expect(run.opts!.onLevel).toBeTypeOf('function');
    run.opts!.onProgress!({ level: 0, nLevels: 2, steps: 2, frames: 3, iteration: 1, energy: 1 });
    run.opts!.onLevel!({ steps: 2, nFrames: 3, frames: new Float64Array(24), directors: new Float64Array(0), energy: 0.7 });
    const level = log.find((e) => e.type === 'level')!.value as { level: number; nLevels: number; energy: number };
    expect([level.level, level.nLevels, level.energy]).toEqual([1, 2, 0.7]);
    expect(s.cancel()).toBe(true);
    expect(await p).toBeNull();
    const c = log.find((e) => e.type === 'cancelled')!.value as { preview: { cancelled: boolean; level: number } };
    expect(c.preview.cancelled).toBe(true);
    expect(c.preview.level).toBe(1);
    expect(f.cancels).toBe(1);
    expect(log.some((e) => e.type === 'error')).toBe(false);
    expect(s.cancel()).toBe(false); // nothing in flight any more
  });

  it('a core error is normalised once: code and location kept, no path', async () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const log = record(s);
    const p = s.solve({ input: input() });
    f.of('run')[0]!.reject(Object.assign(new Error('quad 2 is clockwise'), { code: 'clockwise-quad', quad: 2 }));
    expect(await p).toBeNull();
    const e = log.find((x) => x.type === 'error')!.value as { error: SolverError; live: boolean };
    expect(e.error).toBeInstanceOf(SolverError);
    expect([e.error.code, e.error.quad, e.live]).toEqual(['clockwise-quad', 2, false]);
    expect(s.error?.code).toBe('clockwise-quad');
    expect(log.some((x) => x.type === 'path')).toBe(false);
  });

  it('a superseded reply is not an error', async () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const log = record(s);
    const p = s.solve({ input: input() });
    f.of('run')[0]!.reject(new SolverError('replaced', 'superseded'));
    expect(await p).toBeNull();
    expect(log.some((x) => x.type === 'error')).toBe(false);
  });

  it('all keys equal: the linear blend, with a note, instead of a solve', async () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const p = s.solve({ input: input(square(0)) });
    expect(f.of('run')).toHaveLength(0);
    const b = f.of('baseline')[0]!;
    expect(b.which).toBe('linear');
    b.resolve(path2d(4, 5, undefined, 'linear') as never);
    const r = await p;
    expect(r!.report.notes.join(' ')).toContain('stands still');
  });

  it('the ARAP preview shows first, and never over the solved path', async () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const log = record(s);
    void s.solve({ input: input(), arapPreview: true });
    const arap = f.of('baseline')[0]!;
    expect(arap.which).toBe('arap');
    arap.resolve(path2d(4, 5, undefined, 'arap') as never);
    await flush();
    expect((log.find((e) => e.type === 'path')!.value as { preview: boolean }).preview).toBe(true);
    f.of('run')[0]!.resolve(path2d(4, 5) as never);
    await flush();
    expect(s.shown?.preview).toBe(false);
    // A second solve's late preview does not replace the solved path.
    void s.solve({ input: input(square(2)), arapPreview: true });
    f.of('baseline')[1]!.resolve(path2d(4, 5, undefined, 'arap') as never);
    await flush();
    expect(s.shown?.preview).toBe(false);
  });

  it('baselines: computed once per input and kept; a new input computes again', async () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const p = s.solve({ input: input() });
    f.of('run')[0]!.resolve(path2d(4, 5) as never);
    await p;
    const a = s.path('linear');
    const b = s.path('linear');
    expect(f.of('baseline')).toHaveLength(1);
    // At the shown path's steps: (5 − 1) / (2 − 1) = 4.
    expect(stepsOf(f.of('baseline')[0]!.input!)).toBe(4);
    const lin = path2d(4, 5, undefined, 'linear');
    f.of('baseline')[0]!.resolve(lin as never);
    expect(await a).toBe(lin);
    expect(await b).toBe(lin);
    expect(await s.path('linear')).toBe(lin);
    expect(f.of('baseline')).toHaveLength(1);
    void s.path('linear', input(square(3)));
    expect(f.of('baseline')).toHaveLength(2);
  });

  it('the other-energy path waits while a full solve runs, then solves under the other energy', async () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const p = s.solve({ input: input() });
    expect(await s.path('other')).toBeNull();
    f.of('run')[0]!.resolve(path2d(4, 5) as never);
    await p;
    const o = s.path('other');
    const run = f.of('run')[1]!;
    expect(run.input!.kind === 'plane' && run.input!.options.energy).toBe('symmetric');
    run.resolve(path2d(4, 5) as never);
    expect(await o).not.toBeNull();
  });

  it('live solves: warm-started from the path on screen, one in flight, the latest waiting one wins', async () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const log = record(s);
    // The path on screen: 32 steps of a 4-node mesh.
    const solved = s.solve({ input: input() });
    f.of('run')[0]!.resolve(path2d(4, 33) as never);
    await solved;
    const l1 = s.solveLive(input(square(1.1)), 16);
    void s.solveLive(input(square(1.2)), 16);
    void s.solveLive(input(square(1.3)), 16);
    expect(f.of('run')).toHaveLength(2); // only the first live one was sent
    const first = f.of('run')[1]!;
    expect(first.input!.kind === 'plane' && first.input!.options).toMatchObject({ steps: 16, init: 'arap' });
    const start = first.opts!.start!;
    expect(start.length).toBe(17 * 8);
    // Every other frame of the 32-step path (frame 2 → frame 1); the drag is the core's to blend in.
    expect(start[8]).toBe(200); // frame 1 ← frame 2
    expect(start[8 * 8 + 2]).toBe(1602); // frame 8 ← frame 16
    expect(start[16 * 8 + 2]).toBe(3202); // key frames as they were: the core sets them
    first.resolve(path2d(4, 17) as never);
    await l1;
    await flush();
    const runs = f.of('run');
    expect(runs).toHaveLength(3); // the last waiting one, not the middle one
    const last = runs[2]!.input!;
    expect(last.kind === 'plane' && last.problem.keys[1]![1]![0]).toBeCloseTo(2.3, 12);
    runs[2]!.resolve(path2d(4, 17) as never);
    await flush();
    const live = log.filter((e) => e.type === 'path' && (e.value as { live: boolean }).live);
    expect(live).toHaveLength(2);
  });

  it('live solves: an ARAP start with an inverted element falls back to the options’ start', async () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    s.liveWarm = false;
    const l = s.solveLive(input(), 16);
    f.of('run')[0]!.reject(Object.assign(new Error('no valid start'), { code: 'no-valid-start' }));
    await flush();
    const retry = f.of('run')[1]!;
    expect(retry.input!.kind === 'plane' && retry.input!.options.init).toBe('linear');
    expect(retry.opts?.start).toBeUndefined();
    retry.resolve(path2d(4, 17) as never);
    await l;
    expect(s.shown?.live).toBe(true);
  });

  it('a full solve supersedes a live one in flight', async () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const log = record(s);
    const l = s.solveLive(input(), 16);
    const full = s.solve({ input: input() });
    f.of('run')[1]!.resolve(path2d(4, 5) as never);
    f.of('run')[0]!.resolve(path2d(4, 17) as never);
    await Promise.all([l, full]);
    const paths = log.filter((e) => e.type === 'path');
    expect(paths).toHaveLength(1);
    expect((paths[0]!.value as { live: boolean }).live).toBe(false);
  });

  it('export: made by the worker on request; solved again after a worker restart', async () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const p = s.solve({ input: input() });
    f.of('run')[0]!.resolve(path2d(4, 5) as never);
    await p;
    const e1 = s.exportPath();
    f.of('export')[0]!.resolve('{"format":"actual-morph/path"}' as never);
    expect(await e1).toContain('actual-morph/path');
    // A second export of the same path reuses it; after a restart the worker has lost it.
    s.shown!.result.pathJson = undefined;
    const e2 = s.exportPath();
    f.of('export')[1]!.reject(new SolverError('gone', 'export-unavailable'));
    await flush();
    const again = f.of('run')[1]!;
    expect(again.opts?.onLevel).toBeUndefined();
    again.resolve(path2d(4, 5) as never);
    await flush();
    f.of('export')[2]!.resolve('{"again":true}' as never);
    expect(await e2).toBe('{"again":true}');
  });

  it('restore shows a kept path without a solve and drops its old worker reference', () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const log = record(s);
    const r = { ...path2d(4, 5), ref: { worker: 1, id: 7 } };
    s.restore(r, input());
    expect(f.calls).toHaveLength(0);
    expect(r.ref).toBeUndefined();
    expect((log[0]!.value as { restored: boolean }).restored).toBe(true);
  });

  it('helpers: steps, signatures and withSteps', () => {
    const i = input();
    expect(stepsOf(i)).toBe(4);
    expect(stepsOf(withSteps(i, 16))).toBe(16);
    expect(signature(i)).toBe(signature(input()));
    expect(signature(i)).not.toBe(signature(input(square(2))));
    expect(stepsOf({ kind: 'text', text: '{}', optionsJson: '{"steps":8}' })).toBe(8);
    expect(ladderFrames(64, 2)).toEqual([3, 5, 9, 17, 33, 65]);
    expect(ladderFrames(5, 3)).toEqual([5, 9, 11]);
    expect(ladderFrames(1, 2)).toEqual([2]);
  });

  it('dispose ends the solver and drops late replies', async () => {
    const f = new FakeSolver();
    const s = new MorphSession(f);
    const log = record(s);
    const p = s.solve({ input: input() });
    s.dispose();
    expect(f.disposed).toBe(true);
    f.of('run')[0]!.resolve(path2d(4, 5) as never);
    expect(await p).toBeNull();
    expect(log.some((e) => e.type === 'path')).toBe(false);
    expect(await s.solve({ input: input() })).toBeNull();
  });
});
