// Export menu: the path JSON (the core's path file), the current frame as PNG or SVG, the
// animation as WebM.
import type { Playback } from '../playback/clock';
import type { ColourMode } from '../scene/colors';
import { frameSvg } from '../scene/svg-export';
import type { MorphView } from '../scene/view';
import type { PathResult } from '../solver/protocol';
import { errorText } from '../session/errors';
import { download } from './files';
import { $ } from './panel';
import { recordWebm } from './record';

export interface ExportContext {
  view: MorphView;
  pb: Playback;
  /** The path on screen, its topology and key 0. */
  shown: () => { result: PathResult; quads: Uint32Array; source: Float64Array } | null;
  name: () => string;
  /** The path file of the path on screen (made by the worker on request). */
  pathFile: () => Promise<string>;
  display: () => { colour: ColourMode; wireframe: boolean };
  banner: (text: string, kind?: 'error' | 'info') => void;
}

export function bindExports(c: ExportContext): void {
  $('#export-path').addEventListener('click', async () => {
    if (!c.shown()) return c.banner('Nothing solved yet', 'info');
    try {
      download(`${c.name()}.path.json`, await c.pathFile());
    } catch (e) {
      c.banner(`Export failed: ${errorText(e)}`);
    }
  });
  $('#export-png').addEventListener('click', () => {
    c.view.render();
    c.view.canvas.toBlob((b) => b && download(`${c.name()}-frame${c.pb.frame}.png`, b));
  });
  $('#export-svg').addEventListener('click', () => {
    const s = c.shown();
    if (!s) return;
    const d = c.display();
    download(
      `${c.name()}-frame${c.pb.frame}.svg`,
      frameSvg(s.quads, s.source, s.result, c.pb.frame, d.colour, d.wireframe),
      'image/svg+xml',
    );
  });
  $('#export-webm').addEventListener('click', async () => {
    const s = c.shown();
    if (!s) return;
    c.pb.pause();
    c.banner('Recording the animation…', 'info');
    try {
      const blob = await recordWebm(c.view.canvas, s.result.nFrames, (f) => {
        c.view.setFrame(f);
        c.view.render();
      });
      download(`${c.name()}.webm`, blob);
      c.banner(`Recorded ${s.result.nFrames} frames (${Math.round(blob.size / 1024)} kB)`, 'info');
    } catch (e) {
      c.banner(`Recording failed: ${e instanceof Error ? e.message : String(e)}`);
    }
    c.pb.seek(c.pb.frame);
  });
  for (const d of document.querySelectorAll('details.export button'))
    d.addEventListener('click', () => d.closest('details')!.removeAttribute('open'));
}
