// Colour for the body: textures carried by the source-key position (bands, checker), and
// the heat map used for strain-energy density.

export type ColourMode = 'bands' | 'checker' | 'energy' | 'image';

/** Rainbow bands, red → violet (10 along the long axis, as in the paper's coloured bar). */
export const BAND_COLOURS = ['#d7263d', '#f0592b', '#f7a21b', '#f2d500', '#8cc63f', '#2e9e5b', '#1ba6b8', '#2470c7', '#5a3fb5', '#a33ab8'];

/**
 * A texture image over the source key's bounding box (u along x, v along y; the canvas
 * is drawn with y up, i.e. flipped when used with flipY = true).
 */
export function textureCanvas(mode: 'bands' | 'checker', width: number, height: number): HTMLCanvasElement {
  const aspect = Math.max(1e-6, width) / Math.max(1e-6, height);
  const c = document.createElement('canvas');
  const long = 1024;
  c.width = aspect >= 1 ? long : Math.max(64, Math.round(long * aspect));
  c.height = aspect >= 1 ? Math.max(64, Math.round(long / aspect)) : long;
  const g = c.getContext('2d')!;
  const W = c.width;
  const H = c.height;
  const alongX = aspect >= 1;
  if (mode === 'bands') {
    const n = BAND_COLOURS.length;
    for (let i = 0; i < n; i++) {
      g.fillStyle = BAND_COLOURS[i]!;
      if (alongX) g.fillRect((i * W) / n, 0, W / n + 1, H);
      else g.fillRect(0, H - ((i + 1) * H) / n, W, H / n + 1);
    }
    // One half of the width a shade darker: shows the bar's orientation (a flip vs a turn).
    g.fillStyle = 'rgba(0,0,0,0.22)';
    if (alongX) g.fillRect(0, H / 2, W, H / 2);
    else g.fillRect(W / 2, 0, W / 2, H);
    g.fillStyle = 'rgba(255,255,255,0.85)';
    const t = Math.max(2, Math.round(Math.min(W, H) / 28));
    if (alongX) g.fillRect(0, H / 2 - t / 2, W, t);
    else g.fillRect(W / 2 - t / 2, 0, t, H);
  } else {
    const cells = 12;
    const size = Math.max(W, H) / cells;
    for (let y = 0; y * size < H; y++)
      for (let x = 0; x * size < W; x++) {
        const hue = ((alongX ? x : y) / cells) * 300;
        const light = (x + y) % 2 === 0 ? 58 : 78;
        g.fillStyle = `hsl(${hue} 75% ${light}%)`;
        g.fillRect(x * size, H - (y + 1) * size, size + 1, size + 1);
      }
  }
  return c;
}

/** Viridis, sampled (t ∈ [0, 1] → sRGB 0..1). */
const VIRIDIS: [number, number, number][] = [
  [0.267, 0.005, 0.329],
  [0.283, 0.141, 0.458],
  [0.254, 0.265, 0.53],
  [0.207, 0.372, 0.553],
  [0.164, 0.471, 0.558],
  [0.128, 0.567, 0.551],
  [0.135, 0.659, 0.518],
  [0.267, 0.749, 0.441],
  [0.478, 0.821, 0.318],
  [0.741, 0.873, 0.15],
  [0.993, 0.906, 0.144],
];

export function heat(t: number): [number, number, number] {
  const x = Math.min(1, Math.max(0, Number.isFinite(t) ? t : 1)) * (VIRIDIS.length - 1);
  const i = Math.min(VIRIDIS.length - 2, Math.floor(x));
  const f = x - i;
  const a = VIRIDIS[i]!;
  const b = VIRIDIS[i + 1]!;
  return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])];
}

export function heatCss(t: number): string {
  const [r, g, b] = heat(t);
  return `rgb(${Math.round(r * 255)} ${Math.round(g * 255)} ${Math.round(b * 255)})`;
}

/** Log scale for energy density: maps [max·10⁻³, max] → [0, 1]. */
export class HeatScale {
  readonly max: number;
  readonly min: number;
  constructor(values: ArrayLike<number>) {
    let max = 0;
    for (let i = 0; i < values.length; i++) {
      const v = values[i]!;
      if (Number.isFinite(v) && v > max) max = v;
    }
    this.max = max > 0 ? max : 1;
    this.min = this.max * 1e-3;
  }
  t(v: number): number {
    if (!Number.isFinite(v)) return 1;
    if (v <= this.min) return 0;
    return Math.log(v / this.min) / Math.log(this.max / this.min);
  }
}

export const INVERTED_RGB: [number, number, number] = [0.92, 0.1, 0.1];
