// A 2D detail morph in the widget: the problem file's `detail` section (per key an SVG
// outline and optionally an image) → the core's elevation maps (on the page's own wasm
// instance, web/detail/) → per frame the detailed outline, its fill and the image morph over
// each view (the app's DetailLayer). The image morph is drawn in the first view only.
import { buildMaps, type Built } from '../detail/build';
import { detailError, loadCore } from '../detail/core';
import type { KeyImage } from '../detail/image-morph';
import { DetailLayer } from '../detail/layer';
import { svgDocument, type DetailSection } from '../detail/problem-section';
import { parseSvgOutline, ringsBox } from '../detail/svg';
import type { Box } from '../scene/shape';
import type { MorphView } from '../scene/view';
import type { Problem } from '../solver/problem';
import { MorphError } from './source';

/** Image-morph grid cells along the longer side of key 0's shape (as the app). */
const GRID_CELLS = 72;

function loadImage(url: string): Promise<HTMLImageElement> {
  const img = new Image();
  img.decoding = 'async';
  img.src = url;
  return img.decode().then(
    () => img,
    () => {
      throw new MorphError(`could not load the detail image “${url.startsWith('data:') ? 'data: URL' : url}”`, 'load-failed');
    },
  );
}

export class WidgetDetail {
  private built: Built | null = null;
  private readonly layers: { view: MorphView; layer: DetailLayer }[] = [];
  private problem: Problem | null = null;
  private gen = 0;
  /** The image morph's grid is placed (false without images). */
  imageReady = false;
  /** Called when the image morph is ready to draw. */
  onImageReady: (() => void) | null = null;

  /** Parse, place and build; then (time-sliced) the image grid. Resolves once the outlines draw. */
  async build(problem: Problem, section: DetailSection, base: string, views: MorphView[], wireframe: boolean): Promise<void> {
    const gen = ++this.gen;
    this.clear();
    const core = await loadCore();
    const outlines = section.keys.map((k, i) => {
      try {
        const o = parseSvgOutline(core, svgDocument(k.svg));
        return { rings: o.rings, rect: o.viewBox ?? ringsBox(o.rings), ...(k.exact ? { exact: true } : {}) };
      } catch (e) {
        const d = detailError(e);
        throw new MorphError(`key ${i}'s outline: ${d.message}`, d.code, { key: i });
      }
    });
    let built: Built;
    try {
      built = buildMaps(core, problem, outlines, section.placement ?? 'drawn', section.resolution ?? 32);
    } catch (e) {
      const d = detailError(e);
      throw new MorphError(`the detailed outline: ${d.message}`, d.code, d.key !== undefined ? { key: d.key } : {});
    }
    if (gen !== this.gen) return built.detail.free();
    this.built = built;
    this.problem = problem;
    const urls = section.keys.map((k) => (k.image ? new URL(k.image, base || document.baseURI).href : null));
    this.urls = urls.every((u) => u !== null) ? (urls as string[]) : null;
    this.attach(views, wireframe);
  }

  private urls: string[] | null = null;

  /** Draw the built detail over `views` (the views are rebuilt when the widget's view changes). */
  attach(views: MorphView[], wireframe: boolean): void {
    for (const { view, layer } of this.layers) {
      view.overlay.remove(layer.group);
      view.beforeRender = null;
      layer.image.clear();
    }
    this.layers.length = 0;
    this.imageReady = false;
    const b = this.built;
    const p = this.problem;
    if (!b || !p) return;
    const quads = new Uint32Array(p.quads.flat());
    views.forEach((view, i) => {
      const layer = new DetailLayer(view);
      layer.setStyle({ image: i === 0, mesh: wireframe, outline: true, fill: true });
      view.overlay.add(layer.group);
      view.beforeRender = (f) => layer.update(f);
      layer.setDetail(b.detail, quads, p.keys.length);
      view.setStyle({ body: false });
      const all = b.placed.map((o) => ringsBox(o.rings)).reduce(union);
      view.fitExtra = all;
      this.layers.push({ view, layer });
    });
    if (this.urls) void this.prepareImages(this.urls, this.gen);
  }

  /** The box of the outlines over all keys (the views fit it too). */
  get box(): Box | null {
    return this.built ? this.built.placed.map((o) => ringsBox(o.rings)).reduce(union) : null;
  }

  get active(): boolean {
    return this.built !== null;
  }

  setWireframe(on: boolean): void {
    for (const { layer } of this.layers) layer.setStyle({ mesh: on });
  }

  private async prepareImages(urls: string[], gen: number): Promise<void> {
    const b = this.built;
    const p = this.problem;
    const main = this.layers[0]?.layer;
    if (!b || !p || !main) return;
    const imgs = await Promise.all(urls.map(loadImage));
    if (gen !== this.gen) return;
    const images: KeyImage[] = imgs.map((image, k) => ({ image, rect: b.placed[k]!.rect }));
    const stats = await main.image.prepare(
      b.detail,
      new Uint32Array(p.quads.flat()),
      p.keys.map((k) => new Float64Array(k.flat())),
      images,
      ringsBox(b.placed[0]!.rings),
      GRID_CELLS,
      () => gen === this.gen && this.built === b,
    );
    if (stats && gen === this.gen && this.layers[0]?.layer === main) {
      this.imageReady = true;
      main.invalidate();
      this.onImageReady?.();
    }
  }

  /** The last drawn outline of the first view (world units), for tests. */
  lastOutline(): number[][] {
    return (this.layers[0]?.layer.lastOutline ?? []).map((r) => [...r]);
  }

  clear(): void {
    for (const { view, layer } of this.layers) {
      view.overlay.remove(layer.group);
      view.beforeRender = null;
      view.fitExtra = null;
      view.setStyle({ body: true });
      layer.image.clear();
    }
    this.layers.length = 0;
    this.built?.detail.free();
    this.built = null;
    this.imageReady = false;
  }

  dispose(): void {
    this.gen++;
    this.clear();
  }
}

function union(a: Box, b: Box): Box {
  return { minX: Math.min(a.minX, b.minX), minY: Math.min(a.minY, b.minY), maxX: Math.max(a.maxX, b.maxX), maxY: Math.max(a.maxY, b.maxY) };
}
