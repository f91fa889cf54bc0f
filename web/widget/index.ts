// The `actual-morph` package: the <actual-morph> custom element (registered on import where
// `customElements` exists; importing it without a DOM, e.g. during server-side rendering,
// does nothing) and the createMorph JS API it is built on. See web/embed.html and
// packages/actual-morph/README.md.
import { defineActualMorph } from './element';

export { ActualMorphElement, defineActualMorph } from './element';
export { createMorph } from './morph';
export type {
  ColourScheme,
  FrameDetail,
  Init,
  Method,
  Morph,
  MorphEventMap,
  MorphOptions,
  PathFileInput,
  PathKind,
  PathResult,
  Problem,
  ProgressInfo,
  ShellProblem,
  SolvedDetail,
  ViewMode,
} from './morph';
export { MorphError, type MorphErrorInfo, type ProblemFileObject, type ProblemInput } from './source';

defineActualMorph();
