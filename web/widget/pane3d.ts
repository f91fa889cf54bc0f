// A 3D (shell) view for the widget: the 3D page's Viewport (orbit camera, lights) and its
// coarse-mesh drawing, each quad a shaded bilinear patch Σ Nₐ xₐ with its edges. Draws one
// frame of a path of positions (nFrames × nNodes × 3). No fine surfaces in the widget.
import * as THREE from 'three';
import type { PathResult } from '../solver/protocol';
import { boxOf, PatchMesh } from '../view3d/meshes';
import { Viewport } from '../view3d/viewport';

/** The up axis: the normal of a flat key (e.g. the disk of disk → vase), else +y. */
export function upAxis(keys: ArrayLike<number>[]): THREE.Vector3 {
  for (const k of keys) {
    const s = boxOf(k).getSize(new THREE.Vector3()).toArray();
    const max = Math.max(...s);
    const i = s.indexOf(Math.min(...s));
    if (max > 0 && s[i]! < 0.1 * max) return new THREE.Vector3(i === 0 ? 1 : 0, i === 1 ? 1 : 0, i === 2 ? 1 : 0);
  }
  return new THREE.Vector3(0, 1, 0);
}

export class ShellView {
  readonly viewport: Viewport;
  private mesh: PatchMesh | null = null;
  private result: PathResult | null = null;
  private frame = 0;
  /** Called after each render with the frame drawn. */
  onDrawn: ((frame: number) => void) | null = null;

  constructor(readonly host: HTMLElement) {
    this.viewport = new Viewport(host);
    this.viewport.onRender = () => this.onDrawn?.(this.frame);
  }

  /** Show `result` on the mesh `quads`; frames the camera on `keys` when `fit`. */
  setData(quads: Uint32Array, result: PathResult, keys: ArrayLike<number>[], fit: boolean): void {
    if (!this.mesh || this.mesh.quads.length !== quads.length || !this.mesh.quads.every((v, i) => v === quads[i])) {
      if (this.mesh) {
        this.viewport.root.remove(this.mesh.group);
        this.mesh.dispose();
      }
      this.mesh = new PatchMesh(quads, result.nNodes);
      this.viewport.root.add(this.mesh.group);
    }
    this.result = result;
    if (fit) {
      const box = new THREE.Box3();
      for (const k of keys) boxOf(k, box);
      boxOf(result.frames, box);
      this.viewport.fit(box, upAxis(keys), keys);
    }
    this.setFrame(Math.min(this.frame, result.nFrames - 1));
  }

  setStyle(wireframe: boolean): void {
    if (!this.mesh) return;
    this.mesh.edges.visible = wireframe;
    this.mesh.nodes.visible = wireframe;
    this.viewport.request();
  }

  setFrame(f: number): void {
    const r = this.result;
    if (!r || !this.mesh) return;
    this.frame = Math.max(0, Math.min(Math.round(f), r.nFrames - 1));
    this.mesh.update(r.frames, this.frame * r.nNodes * 3);
    this.viewport.request();
  }

  dispose(): void {
    this.mesh?.dispose();
    this.viewport.dispose();
  }
}
