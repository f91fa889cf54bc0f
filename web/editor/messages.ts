// What the editor says, in the editor's numbering: points from 1 (as labelled in the
// panes), keys by letter. The core numbers nodes, quads and keys from 0 (as in the file).
import { keyName } from './model';

export interface CoreError {
  code: string;
  message: string;
  quad?: number;
  node?: number;
  key?: number;
}

/** The core's rejection of the mesh, retold for the editor (the culprit is also drawn in red). */
export function editorMessage(e: CoreError): string {
  const q = e.quad !== undefined ? e.quad + 1 : null;
  const n = e.node !== undefined ? e.node + 1 : null;
  const k = e.key !== undefined ? keyName(e.key) : null;
  switch (e.code) {
    case 'clockwise-quad':
      if (q && k)
        return `The quad in red (quad ${q} of key ${k}) is turned inside out: its corners run clockwise. Drag its points back, or undo.`;
      break;
    case 'degenerate-quad':
      if (q && k) return `The quad in red (quad ${q} of key ${k}) is flat or folded. Drag its points apart, or undo.`;
      break;
    case 'self-intersecting-quad':
      if (q && k) return `The quad in red (quad ${q} of key ${k}) crosses itself (a bow tie). Drag its points, or undo.`;
      break;
    case 'repeated-node':
      if (q && n) return `The quad in red (quad ${q}) uses point ${n} twice.`;
      break;
    case 'index-out-of-range':
      if (q && n) return `The quad in red (quad ${q}) refers to point ${n}, which does not exist.`;
      break;
    case 'unused-node':
      if (n) return `Point ${n} is in no quad: join it into one, or delete it.`;
      break;
    case 'non-finite-coordinate':
      if (n && k) return `Point ${n} of key ${k} has a NaN or infinite coordinate.`;
      break;
    case 'bad-pin':
      if (n) return `Pinned point ${n} does not exist.`;
      break;
    case 'node-count-mismatch':
      if (k) return `Key ${k} does not have the same points as key A.`;
      break;
  }
  return e.message.charAt(0).toUpperCase() + e.message.slice(1);
}

/** The neutral next-step hint while picking a quad's four points. */
export function quadPickHint(picked: number[]): string | null {
  if (picked.length === 0) return null;
  const left = 4 - picked.length;
  return `Quad: ${picked.length} of 4 points picked (${picked.map((n) => n + 1).join(', ')}); pick ${left} more.`;
}
