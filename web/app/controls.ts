// The 2D app's controls: header, playback bar and panel inputs, wired to the app's actions.
import { DEMOS } from '../demos/index';
import type * as M from '../editor/model';
import type { LoopMode, Playback } from '../playback/clock';
import type { ColourMode } from '../scene/colors';
import { errorText } from '../session/errors';
import type { Init, Method, SolveOptions, StepEnergy } from '../solver/problem';
import { demoButtons } from '../ui/demo-buttons';
import { bindDrawer } from '../ui/drawer';
import { readText } from '../ui/files';
import { $ } from '../ui/panel';

export type Mode = 'morph' | 'compare' | 'edit';

export interface Display {
  colour: ColourMode;
  wireframe: boolean;
  onionEvery: number;
}

/** What the controls do (the app implements these). */
export interface AppActions {
  pb: Playback;
  loadDemo(id: string): void;
  setMode(m: Mode): void;
  setDisplay(d: Partial<Display>): void;
  /** Change solver options and solve again. */
  setOptions(o: Partial<SolveOptions>): void;
  setEnergy(e: StepEnergy): void;
  updateCompare(): void;
  /** Change the project (steps, material) as one undoable edit. */
  editProject(f: (p: M.Project) => void): void;
  project(): M.Project;
  banner(text: string, kind?: 'error' | 'info', tag?: string): void;
  solve(): void;
  cancel(): void;
  /** Open a problem file's text (rejects with the core's message; the project stays then). */
  open(text: string): Promise<void>;
  save(): Promise<void>;
}

export function bindAppControls(a: AppActions): void {
  const pb = a.pb;
  bindDrawer();
  demoButtons($('.demos'), DEMOS, (d) => a.loadDemo(d.id));
  for (const b of document.querySelectorAll<HTMLButtonElement>('button[data-mode]'))
    b.addEventListener('click', () => a.setMode(b.dataset.mode as Mode));
  $('#play').addEventListener('click', () => pb.toggle());
  $('#prev').addEventListener('click', () => pb.step(-1));
  $('#next').addEventListener('click', () => pb.step(1));
  const scrub = $('#scrub') as HTMLInputElement;
  scrub.addEventListener('input', () => {
    pb.pause();
    pb.seek(Number(scrub.value));
  });
  const value = (e: Event) => (e.target as HTMLSelectElement).value;
  $('#speed').addEventListener('change', (e) => (pb.speed = Number(value(e))));
  $('#loop').addEventListener('change', (e) => (pb.mode = value(e) as LoopMode));
  $('#colour').addEventListener('change', (e) => a.setDisplay({ colour: value(e) as ColourMode }));
  $('#wireframe').addEventListener('change', (e) => a.setDisplay({ wireframe: (e.target as HTMLInputElement).checked }));
  $('#onion').addEventListener('change', (e) => a.setDisplay({ onionEvery: Number(value(e)) }));
  $('#method').addEventListener('change', (e) => a.setOptions({ method: value(e) as Method }));
  $('#init').addEventListener('change', (e) => a.setOptions({ init: value(e) as Init }));
  $('#energy').addEventListener('change', (e) => a.setEnergy(value(e) === 'symmetric' ? 'symmetric' : 'paper'));
  $('#compare-other').addEventListener('change', () => a.updateCompare());
  $('#steps').addEventListener('change', (e) => a.editProject((p) => (p.steps = Number(value(e)))));
  const young = $('#young') as HTMLInputElement;
  young.addEventListener('change', () => {
    const v = Number(young.value);
    if (!(v > 0)) {
      young.value = String(a.project().material.young);
      return a.banner('E must be positive', 'info');
    }
    a.editProject((p) => (p.material.young = v));
  });
  const nu = $('#poisson') as HTMLInputElement;
  nu.addEventListener('input', () => ($('#poisson-out').textContent = Number(nu.value).toFixed(2)));
  nu.addEventListener('change', () => a.editProject((p) => (p.material.poisson = Math.max(-0.95, Math.min(0.49, Number(nu.value))))));
  $('#solve').addEventListener('click', () => a.solve());
  $('#cancel').addEventListener('click', () => a.cancel());
  // Files.
  const open = $('#open-file') as HTMLInputElement;
  $('#open').addEventListener('click', () => open.click());
  open.addEventListener('change', async () => {
    const f = open.files?.[0];
    open.value = '';
    if (!f) return;
    try {
      await a.open(await readText(f));
    } catch (e) {
      a.banner(`Cannot open “${f.name}”: ${e instanceof Error ? e.message : errorText(e)}. Your project is unchanged.`, 'error', 'file');
    }
  });
  $('#save').addEventListener('click', () => void a.save());
}
