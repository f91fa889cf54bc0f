// The problem file's optional `detail` section (schema/problem.schema.json): per key the SVG
// outline (a document or bare path data) and optionally an image reference (a URL relative
// to the file, or a data: URL), so a detail morph is one file. Pure data, no DOM: the app
// writes it on Save and in the autosave, the app and the widget read it.

/** One key's detailed shape. */
export interface DetailKey {
  /** An SVG document, or path data (`M0 0L1 0…`, world units, y up as in the file's other SVGs). */
  svg: string;
  /** Where the outline came from (a file name, `drawn outline`), for the panel. */
  name?: string;
  /** The key's image for the image morph, stretched over the SVG's viewBox: a URL or a data: URL. */
  image?: string;
  /** The image's file name, for the panel. */
  imageName?: string;
  /** Already in mesh units (drawn over the view): never fitted, whatever `placement` says. */
  exact?: boolean;
}

export interface DetailSection {
  keys: DetailKey[];
  /** Elevation samples per boundary edge (default 32). */
  resolution?: number;
  /** `drawn` (default): SVG user units are mesh units; `fit`: scaled and moved onto the key's mesh. */
  placement?: 'drawn' | 'fit';
}

/** A section that does not have the documented shape (code `bad-detail`). */
export class DetailSectionError extends Error {
  readonly code = 'bad-detail';
}

const KEY_FIELDS = new Set(['svg', 'name', 'image', 'imageName', 'exact']);
const FIELDS = new Set(['keys', 'resolution', 'placement']);

/**
 * The `detail` value of a parsed problem file (undefined → null), checked against the
 * schema and the number of keys; throws DetailSectionError naming the key (0-based, like the core).
 */
export function readDetailSection(raw: unknown, nKeys: number): DetailSection | null {
  if (raw === undefined || raw === null) return null;
  if (typeof raw !== 'object' || Array.isArray(raw)) throw new DetailSectionError('"detail" must be an object');
  const o = raw as Record<string, unknown>;
  for (const k of Object.keys(o))
    if (!FIELDS.has(k)) throw new DetailSectionError(`unknown detail field "${k}" (keys, resolution, placement)`);
  if (!Array.isArray(o.keys)) throw new DetailSectionError('"detail.keys" must be an array (one entry per key)');
  if (o.keys.length !== nKeys) throw new DetailSectionError(`"detail.keys" has ${o.keys.length} entries, the problem has ${nKeys} keys`);
  const keys = o.keys.map((e: unknown, k: number): DetailKey => {
    if (typeof e !== 'object' || e === null || Array.isArray(e)) throw new DetailSectionError(`detail key ${k} is not an object`);
    const d = e as Record<string, unknown>;
    for (const f of Object.keys(d)) if (!KEY_FIELDS.has(f)) throw new DetailSectionError(`detail key ${k}: unknown field "${f}"`);
    if (typeof d.svg !== 'string' || d.svg.trim() === '') throw new DetailSectionError(`detail key ${k}: "svg" must be a non-empty string`);
    const out: DetailKey = { svg: d.svg };
    for (const f of ['name', 'image', 'imageName'] as const) {
      if (d[f] === undefined) continue;
      if (typeof d[f] !== 'string') throw new DetailSectionError(`detail key ${k}: "${f}" must be a string`);
      out[f] = d[f] as string;
    }
    if (d.exact !== undefined) {
      if (typeof d.exact !== 'boolean') throw new DetailSectionError(`detail key ${k}: "exact" must be true or false`);
      if (d.exact) out.exact = true;
    }
    return out;
  });
  const s: DetailSection = { keys };
  if (o.resolution !== undefined) {
    if (!Number.isInteger(o.resolution) || (o.resolution as number) < 1 || (o.resolution as number) > 256)
      throw new DetailSectionError('"detail.resolution" must be a whole number from 1 to 256');
    s.resolution = o.resolution as number;
  }
  if (o.placement !== undefined) {
    if (o.placement !== 'drawn' && o.placement !== 'fit') throw new DetailSectionError('"detail.placement" must be "drawn" or "fit"');
    s.placement = o.placement;
  }
  return s;
}

/** The section as it goes into the file (defaults left out). */
export function writeDetailSection(s: DetailSection): object {
  const out: Record<string, unknown> = {
    keys: s.keys.map((k) => {
      const e: Record<string, unknown> = { svg: k.svg };
      if (k.name) e.name = k.name;
      if (k.image) e.image = k.image;
      if (k.imageName) e.imageName = k.imageName;
      if (k.exact) e.exact = true;
      return e;
    }),
  };
  if (s.resolution !== undefined && s.resolution !== 32) out.resolution = s.resolution;
  if (s.placement === 'fit') out.placement = 'fit';
  return out;
}

/** A key's `svg` as an SVG document: bare path data is wrapped in one <path>. */
export function svgDocument(svg: string): string {
  const t = svg.trim();
  if (t.startsWith('<')) return t;
  const esc = t.replace(/&/g, '&amp;').replace(/"/g, '&quot;').replace(/</g, '&lt;');
  return `<svg xmlns="http://www.w3.org/2000/svg"><path d="${esc}"/></svg>`;
}

/** A problem file object with the section added (or left out when null). */
export function withDetailSection(problemFile: object, s: DetailSection | null): object {
  return s ? { ...problemFile, detail: writeDetailSection(s) } : problemFile;
}
