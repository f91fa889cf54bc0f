// Reading the 3D page's inputs: a demo's problem and surfaces (fetched), or the user's
// files (a problem file and/or one surface per key). Surface files are parsed in the
// solver worker (never on the page's thread, so a hostile file cannot freeze it).
import { SolverError, coreError } from '../session/errors';
import type { SolverClient } from '../solver/client';
import type { Demo3 } from './demos';
import { Problem3Error, parseProblem3, type Problem3 } from './problem3';
import * as S from './surface';

/** What was read: the problem (null: surfaces only, to pick a mesh on) and per key its surface. */
export interface Inputs {
  problem: Problem3 | null;
  surfaces: (S.Mesh3 | null)[];
  names: string[];
}

type Parse = (bytes: Uint8Array, name: string, format: S.SurfaceFormat) => Promise<S.Mesh3>;

async function fetchOk(url: string): Promise<Response> {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
  return r;
}

function parseNamedProblem(text: string, name: string): Problem3 {
  try {
    return parseProblem3(text);
  } catch (e) {
    throw new Problem3Error(`${name}: ${e instanceof Error ? e.message : String(e)}`);
  }
}

/** A surface file parsed by the worker; the core's code kept (malformed-surface, …), the name said. */
export async function parseNamed(client: SolverClient, bytes: Uint8Array, name: string, format: S.SurfaceFormat): Promise<S.Mesh3> {
  try {
    return await client.parseSurface(bytes, format);
  } catch (e) {
    const err = coreError(e, 'bad-surface');
    throw new SolverError(`${name}: ${err.message}`, err.code);
  }
}

export async function fetchDemo(d: Demo3, parse: Parse): Promise<Inputs> {
  const [text, ...bufs] = await Promise.all([
    fetchOk(d.problemUrl).then((r) => r.text()),
    ...d.surfaces.map((s) => fetchOk(s.url).then((r) => r.arrayBuffer())),
  ]);
  const problem = parseNamedProblem(text, `${d.id}.json`);
  const surfaces = await Promise.all(bufs.map((b, i) => parse(new Uint8Array(b), d.surfaces[i]!.name, d.surfaces[i]!.format)));
  return { problem, surfaces, names: d.surfaces.map((s) => s.name) };
}

/** The user's files: at most one problem (.json) and surfaces in name order, one per key. */
export async function readFiles(files: File[], parse: Parse): Promise<Inputs & { label: string }> {
  const json = files.filter((f) => /\.json$/i.test(f.name));
  const surf = files.filter((f) => S.formatOf(f.name)).sort((a, b) => a.name.localeCompare(b.name, undefined, { numeric: true }));
  const other = files.filter((f) => !json.includes(f) && !surf.includes(f));
  if (other.length) throw new Problem3Error(`${other[0]!.name}: not a problem (.json) or a surface (.obj, .ply, .gltf, .glb)`);
  if (json.length > 1) throw new Problem3Error('open one problem file (.json) at a time');
  const problem = json[0] ? parseNamedProblem(await json[0].text(), json[0].name) : null;
  const surfaces: S.Mesh3[] = [];
  for (const f of surf) surfaces.push(await parse(new Uint8Array(await f.arrayBuffer()), f.name, S.formatOf(f.name)!));
  if (problem && surfaces.length && surfaces.length !== problem.keys.length)
    throw new Problem3Error(`${surfaces.length} surface files for ${problem.keys.length} keys: give one per key (or none)`);
  if (!problem && surfaces.length !== 2)
    throw new Problem3Error('give a 3D problem file, or two surfaces (key A and key B) to pick a mesh on');
  return { problem, surfaces, names: surf.map((f) => f.name), label: (json[0] ?? surf[0])!.name };
}
