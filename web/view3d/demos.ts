// The 3D page's demos: every web/demos/3d/<name>.json with its surfaces <name>-<k>.(obj|ply|gltf|glb).
import type { SurfaceFormat } from './surface';

const FILES = import.meta.glob('../demos/3d/*', { query: '?url', import: 'default', eager: true }) as Record<string, string>;
const LABELS: Record<string, { label: string; title: string; order: number }> = {
  vase: {
    label: 'Disk → vase',
    title: 'The paper’s Fig. 6: a circular disk morphs into a vase (shell patches + elevation maps)',
    order: 0,
  },
  heads: { label: 'Heads', title: 'The paper’s Fig. 5: one human head into another, on a cube-sphere shell mesh', order: 1 },
};
export interface Demo3 {
  id: string;
  label: string;
  title: string;
  problemUrl: string;
  surfaces: { url: string; name: string; format: SurfaceFormat }[];
}
export const DEMOS: Demo3[] = Object.keys(FILES)
  .map((p) => /\/([\w-]+)\.json$/.exec(p)?.[1])
  .filter((id): id is string => !!id)
  .map((id) => {
    const surfaces = Object.keys(FILES)
      .map((p) => ({ p, m: new RegExp(`/${id}-(\\d+)\\.(obj|ply|gltf|glb)$`, 'i').exec(p) }))
      .filter((x) => x.m)
      .sort((a, b) => Number(a.m![1]) - Number(b.m![1]))
      .map((x) => ({ url: FILES[x.p]!, name: x.p.split('/').pop()!, format: x.m![2]!.toLowerCase() as SurfaceFormat }));
    const l = LABELS[id] ?? { label: id, title: id, order: 9 };
    return { id, label: l.label, title: l.title, problemUrl: FILES[`../demos/3d/${id}.json`]!, surfaces, order: l.order };
  })
  .sort((a, b) => a.order - b.order || a.id.localeCompare(b.id));
