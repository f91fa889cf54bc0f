// What one 3D viewport draws: the coarse shell patches and, when there is one, a fine surface.
import type * as THREE from 'three';
import { FineMesh, PatchMesh } from './meshes';
import type { Viewport } from './viewport';

export /** What one viewport draws: the coarse patches and, when there is one, a fine surface. */
class ShapeView {
  patch: PatchMesh | null = null;
  fine: FineMesh | null = null;
  private fineTris: Uint32Array | null = null;
  constructor(
    readonly vp: Viewport,
    /** Show the fine surface (when there is one) and the mesh edges and nodes. */
    private readonly style: () => { detail: boolean; mesh: boolean },
  ) {}

  private drop(o: THREE.Object3D, owner: { dispose(): void }): void {
    this.vp.root.remove(o);
    owner.dispose();
  }

  reset(): void {
    if (this.patch) this.drop(this.patch.group, this.patch);
    if (this.fine) this.drop(this.fine.mesh, this.fine);
    this.patch = null;
    this.fine = null;
    this.fineTris = null;
  }

  /** Coarse positions x (nNodes × 3 at offset) and optional fine vertex positions over `tris`. */
  show(
    quads: Uint32Array,
    n: number,
    x: ArrayLike<number>,
    offset: number,
    fine: { tris: Uint32Array; pos: ArrayLike<number> } | null,
  ): void {
    if (!this.patch || this.patch.nodes.geometry.getAttribute('position').count !== n || this.patch.quads !== quads) {
      if (this.patch) this.drop(this.patch.group, this.patch);
      this.patch = new PatchMesh(quads, n);
      this.vp.root.add(this.patch.group);
    }
    this.patch.update(x, offset);
    if (fine) {
      if (!this.fine || this.fineTris !== fine.tris) {
        if (this.fine) this.drop(this.fine.mesh, this.fine);
        this.fine = new FineMesh(fine.tris, fine.pos.length / 3);
        this.fineTris = fine.tris;
        this.vp.root.add(this.fine.mesh);
      }
      this.fine.update(fine.pos);
    }
    const { detail: wantDetail, mesh } = this.style();
    const detail = !!fine && wantDetail;
    if (this.fine) this.fine.mesh.visible = detail;
    this.patch.surface.visible = !detail;
    this.patch.edges.visible = mesh;
    this.patch.nodes.visible = mesh;
    this.vp.request();
  }
}
