// The SVG import's maths (web/detail/svg.ts): basic shapes as path data, ring boxes,
// area and centroid, and the fit of an outline onto a mesh. DOM elements are stood in
// for by objects with the few methods the code reads.
import { describe, expect, it } from 'vitest';
import { areaCentroid, fitRings, ringsBox, shapePathData } from '../../web/detail/svg';
import { DetailError } from '../../web/detail/core';
import { SolverError } from '../../web/session/errors';

function el(localName: string, attrs: Record<string, string>): Element {
  return {
    localName,
    getAttribute: (n: string) => attrs[n] ?? null,
    hasAttribute: (n: string) => n in attrs,
  } as unknown as Element;
}

/** A counter-clockwise w × h rectangle at (x, y). */
const rect = (x: number, y: number, w: number, h: number) => Float64Array.from([x, y, x + w, y, x + w, y + h, x, y + h]);

describe('shapePathData', () => {
  it('rect, rounded rect, circle, ellipse, polygon, line', () => {
    expect(shapePathData(el('rect', { x: '1', y: '2', width: '3', height: '4' }))).toBe('M1 2H4V6H1Z');
    // rx alone sets ry too; each is clamped to half its side (SVG 2): a 4 × 2 pill.
    expect(shapePathData(el('rect', { width: '4', height: '2', rx: '5' }))).toBe(
      'M2 0H2A2 1 0 0 1 4 1V1A2 1 0 0 1 2 2H2A2 1 0 0 1 0 1V1A2 1 0 0 1 2 0Z',
    );
    expect(shapePathData(el('rect', { width: '4', height: '4', rx: '1', ry: '0' }))).toBe('M0 0H4V4H0Z');
    expect(shapePathData(el('circle', { cx: '1', cy: '1', r: '2' }))).toBe('M3 1A2 2 0 1 1 -1 1A2 2 0 1 1 3 1Z');
    expect(shapePathData(el('ellipse', { rx: '2', ry: '1' }))).toBe('M2 0A2 1 0 1 1 -2 0A2 1 0 1 1 2 0Z');
    expect(shapePathData(el('polygon', { points: ' 0,0 1,0 1,1 ' }))).toBe('M0,0 1,0 1,1Z');
    expect(shapePathData(el('line', { x1: '0', y1: '0', x2: '3', y2: '4' }))).toBe('M0 0L3 4Z');
    expect(shapePathData(el('path', { d: 'M0 0L1 1' }))).toBe('M0 0L1 1');
  });

  it('empty shapes give nothing; a bad number is a named error', () => {
    expect(shapePathData(el('rect', { width: '0', height: '4' }))).toBeNull();
    expect(shapePathData(el('circle', { r: '-1' }))).toBeNull();
    expect(shapePathData(el('polygon', { points: '  ' }))).toBeNull();
    expect(shapePathData(el('g', {}))).toBeNull();
    let err: unknown;
    try {
      shapePathData(el('circle', { r: 'big', id: 'c1' }));
    } catch (e) {
      err = e;
    }
    expect(err).toBeInstanceOf(DetailError);
    expect(err).toBeInstanceOf(SolverError); // one error type
    expect((err as DetailError).code).toBe('bad-svg-attribute');
    expect((err as Error).message).toContain('<circle id="c1">');
  });
});

describe('rings', () => {
  it('box over every ring', () => {
    expect(ringsBox([rect(0, 0, 1, 1), rect(2, -1, 1, 1)])).toEqual({ minX: 0, maxX: 3, minY: -1, maxY: 1 });
  });

  it('area and centroid, either orientation', () => {
    const r = rect(1, 2, 4, 2);
    const cw = Float64Array.from([1, 2, 1, 4, 5, 4, 5, 2]);
    for (const ring of [r, cw]) {
      const a = areaCentroid([ring]);
      expect(a.area).toBeCloseTo(8, 12);
      expect(a.cx).toBeCloseTo(3, 12);
      expect(a.cy).toBeCloseTo(3, 12);
    }
    // Two rings: areas add, the centroid is the area-weighted mean.
    const two = areaCentroid([rect(0, 0, 1, 1), rect(2, 0, 2, 1)]);
    expect(two.area).toBeCloseTo(3, 12);
    expect(two.cx).toBeCloseTo((1 * 0.5 + 2 * 3) / 3, 12);
  });

  it('fitRings scales and moves an outline onto a target area and centroid', () => {
    const rs = [rect(10, 10, 2, 2)];
    const map = fitRings(rs, { area: 16, cx: 0, cy: 0 });
    const out = map(rs[0]!);
    const a = areaCentroid([out]);
    expect(a.area).toBeCloseTo(16, 10);
    expect(a.cx).toBeCloseTo(0, 10);
    expect(a.cy).toBeCloseTo(0, 10);
    expect([...out]).toEqual([-2, -2, 2, -2, 2, 2, -2, 2]);
  });
});
