import { describe, expect, it } from 'vitest';
import { Emitter } from '../../web/session/emitter';
import { SolverError, coreError, errorText, isSolverError } from '../../web/session/errors';
import { ERROR_CODES } from '../../web/solver/generated';

describe('one error type', () => {
  it('normalises what the core throws (an Error with code and location), keeping the location', () => {
    const thrown = Object.assign(new Error('quad 3 is clockwise'), { code: 'clockwise-quad', quad: 3, key: 1 });
    const e = coreError(thrown);
    expect(e).toBeInstanceOf(SolverError);
    expect([e.message, e.code, e.quad, e.key, e.node]).toEqual(['quad 3 is clockwise', 'clockwise-quad', 3, 1, undefined]);
    expect(coreError(e)).toBe(e);
    expect(isSolverError(e, 'clockwise-quad')).toBe(true);
    expect(isSolverError(e, 'cancelled')).toBe(false);
  });

  it('a worker error reply (a plain object) and anything else', () => {
    expect(coreError({ type: 'error', id: 1, message: 'bad', code: 'bad-pin', node: 4 }).toJSON()).toEqual({
      message: 'bad',
      code: 'bad-pin',
      node: 4,
    });
    expect(coreError('boom').code).toBe('internal');
    expect(coreError(new Error('x'), 'bad-file').code).toBe('bad-file');
    expect(errorText(coreError(thrownWith('too-large')))).toBe('big (too-large)');
    expect(errorText(new Error('plain'))).toBe('plain');
  });

  it('the generated codes are the crate’s', () => {
    expect(ERROR_CODES).toContain('clockwise-quad');
    expect(ERROR_CODES).toContain('no-valid-start');
    expect(new Set(ERROR_CODES).size).toBe(ERROR_CODES.length);
  });
});

function thrownWith(code: string): Error {
  return Object.assign(new Error('big'), { code });
}

describe('Emitter', () => {
  it('typed listeners in order; off; a throwing listener does not stop the others', async () => {
    const em = new Emitter<{ a: number; b: string }>();
    const seen: string[] = [];
    const off = em.on('a', (v) => seen.push(`1:${v}`));
    em.on('a', () => {
      throw new Error('listener failed');
    });
    em.on('a', (v) => seen.push(`3:${v}`));
    em.on('b', (v) => seen.push(`b:${v}`));
    const errors: unknown[] = [];
    const handler = (e: unknown) => errors.push(e);
    process.on('uncaughtException', handler);
    em.emit('a', 1);
    off();
    em.emit('a', 2);
    em.emit('b', 'x');
    await new Promise((r) => setTimeout(r, 0));
    process.off('uncaughtException', handler);
    expect(seen).toEqual(['1:1', '3:1', '3:2', 'b:x']);
    expect(errors).toHaveLength(2);
  });
});
