import { describe, expect, it } from 'vitest';
import { LazySolver } from '../../web/session/lazy';
import { MorphSession } from '../../web/session/session';
import type { SolveInput } from '../../web/solver/protocol';
import { FakeSolver, flush, path2d, square } from './fake-solver';

const input: SolveInput = { kind: 'plane', problem: square(), options: { method: 'newton', init: 'linear' } };

/** A lazy port over fake solvers, counting how many it made. */
function lazy() {
  const made: FakeSolver[] = [];
  const port = new LazySolver(() => {
    const f = new FakeSolver();
    made.push(f);
    return f;
  });
  return { port, made };
}

describe('LazySolver', () => {
  it('makes no solver for a restored path, its export, cancel, reset or dispose', async () => {
    const { port, made } = lazy();
    const s = new MorphSession(port);
    const r = { ...path2d(4, 5), pathJson: '{"format":"actual-morph/path"}' };
    s.restore(r, input);
    expect(await s.path('physics', input)).toBe(r);
    expect(await s.exportPath()).toBe(r.pathJson);
    expect(s.cancel()).toBe(false);
    s.reset();
    expect(port.solving).toBe(false);
    s.dispose();
    expect(made).toHaveLength(0);
    expect(port.current).toBeNull();
  });

  it('makes one solver on the first request and passes every call on to it', async () => {
    const { port, made } = lazy();
    const s = new MorphSession(port);
    const solved = s.solve({ input });
    const linear = s.path('linear', input);
    await flush();
    expect(made).toHaveLength(1);
    const f = made[0]!;
    expect(f.of('run')).toHaveLength(1);
    expect(f.of('baseline').map((c) => c.which)).toEqual(['linear']);
    const r = path2d(4, 5);
    f.of('run')[0]!.resolve(r as never);
    const lin = path2d(4, 5, undefined, 'linear');
    f.of('baseline')[0]!.resolve(lin as never);
    expect(await solved).toBe(r);
    expect(await linear).toBe(lin);
    f.solving = true;
    expect(port.solving).toBe(true);
    expect(port.cancel()).toBe(true);
    expect(f.cancels).toBe(1);
    // An export without a file goes to the worker that solved it.
    const exported = s.exportPath(r);
    await flush();
    f.of('export')[0]!.resolve('{"path":1}' as never);
    expect(await exported).toBe('{"path":1}');
    s.dispose();
    expect(f.disposed).toBe(true);
    expect(made).toHaveLength(1);
  });

  it('after dispose, a request rejects with `disposed` and makes nothing', async () => {
    const { port, made } = lazy();
    port.dispose();
    await expect(port.run(input)).rejects.toMatchObject({ code: 'disposed' });
    await expect(port.baselineOf(input, 'linear')).rejects.toMatchObject({ code: 'disposed' });
    expect(made).toHaveLength(0);
  });
});
