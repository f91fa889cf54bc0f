// The demos, one click each: problem files in the project's problem format.
import barArch from './bar-arch.json';
import barRot90 from './bar-rot90.json';
import barRot180 from './bar-rot180.json';
import gymnastAbc from './gymnast-abc.json';
import gymnastAb from './gymnast-ab.json';
import vase from './vase.json';
import { FIGURE_DETAIL, VASE_DETAIL, type DetailDemoSpec } from './detail-demos';
import { problemFromJson, type Problem } from '../solver/problem';

export interface Demo {
  id: string;
  label: string;
  title: string;
  problem: () => Problem;
  /** Detailed outlines (and images) per key, drawn over the coarse mesh. */
  detail?: DetailDemoSpec;
}

export const DEMOS: Demo[] = [
  {
    id: 'bar-arch',
    label: 'Bar → arch',
    title: 'The paper’s coloured bar, straight to a 180° arch (14 quads)',
    problem: () => problemFromJson(barArch),
  },
  {
    id: 'bar-rot90',
    label: 'Bar 90°',
    title: 'The bar rigidly rotated by 90°: a linear blend shrinks it',
    problem: () => problemFromJson(barRot90),
  },
  {
    id: 'bar-rot180',
    label: 'Bar 180°',
    title: 'The bar rotated by 180°: a linear blend collapses it to a point',
    problem: () => problemFromJson(barRot180),
  },
  {
    id: 'gymnast-abc',
    label: 'Gymnast ABC',
    title: 'Three key poses: arms swing, legs spread (35 quads)',
    problem: () => problemFromJson(gymnastAbc),
  },
  { id: 'gymnast-ab', label: 'Gymnast AB', title: 'Two key poses (35 quads)', problem: () => problemFromJson(gymnastAb) },
  {
    id: 'figure-detail',
    label: 'Figure (detail)',
    title: 'A detailed figure (head, hands, fingers, feet) carried by the gymnast’s 35 quads; image morph of two costumes',
    problem: () => problemFromJson(gymnastAb),
    detail: FIGURE_DETAIL,
  },
  {
    id: 'vase',
    label: 'Circle → vase',
    title: 'A circle becomes a vase: 28 coarse quads carry the detailed profile; an orange morphs into porcelain',
    problem: () => problemFromJson(vase),
    detail: VASE_DETAIL,
  },
];

export function demo(id: string): Demo | undefined {
  return DEMOS.find((d) => d.id === id);
}
