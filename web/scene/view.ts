// A three.js view of a path: every quad drawn as a k×k patch through the bilinear shape
// functions of the current frame's node positions, coloured by a texture carried by the
// source-key position (so colour follows the material) or by strain-energy density;
// wireframe, onion skin of every n-th frame, inverted elements in red.
import * as THREE from 'three';
import type { PathResult } from '../solver/protocol';
import { HeatScale, INVERTED_RGB, heat, textureCanvas, type ColourMode } from './colors';
import { bounds, gridWeights, interpolate, meshEdges, type Box } from './shape';

export interface ViewData {
  quads: Uint32Array;
  /** Key 0, flat x/y per node: the material coordinates that carry the colour. */
  source: Float64Array;
  result: PathResult;
}

export interface ViewStyle {
  colour: ColourMode;
  wireframe: boolean;
  /** Draw every n-th frame faintly behind the current one (0 = off). */
  onionEvery: number;
  /** Draw the body's patches (off when an overlay, e.g. a detailed shape, draws it). */
  body?: boolean;
}

export interface SourceImage {
  image: TexImageSource;
  /** Where the image lies in key-0 coordinates (y up). */
  rect: Box;
}

const SUB = 8; // k: patch subdivisions per element side

const VERT = /* glsl */ `
attribute vec3 tint;
attribute float flag;
attribute vec2 local;
varying vec2 vUv;
varying vec3 vTint;
varying float vFlag;
varying vec2 vLocal;
void main() {
  vUv = uv;
  vLocal = local;
  vTint = tint;
  vFlag = flag;
  gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
}`;

const FRAG = /* glsl */ `
uniform sampler2D map;
uniform float useMap;
uniform float opacity;
uniform vec3 bad;
uniform float wire;
uniform float wirePx;
varying vec2 vUv;
varying vec3 vTint;
varying float vFlag;
varying vec2 vLocal;
void main() {
  vec3 c = useMap > 0.5 ? texture2D(map, vUv).rgb : vTint;
  c = mix(c, bad, clamp(vFlag, 0.0, 1.0) * 0.85);
  // Element edges (ξ or η = ±1), a constant width on screen: the mesh wireframe.
  vec2 d = (1.0 - abs(vLocal)) / max(fwidth(vLocal), vec2(1e-6));
  float e = 1.0 - smoothstep(wirePx - 0.75, wirePx + 0.75, min(d.x, d.y));
  c = mix(c, vec3(0.11, 0.14, 0.19), wire * e);
  gl_FragColor = vec4(c, opacity);
}`;

/** One drawn copy of the body (the current frame, or an onion-skin frame). */
class Body {
  readonly geometry = new THREE.BufferGeometry();
  readonly mesh: THREE.Mesh;
  readonly outline: THREE.LineSegments;
  private readonly pos: Float32Array;
  private readonly tint: Float32Array;
  private readonly flag: Float32Array;
  private readonly linePos: Float32Array;

  constructor(
    private readonly quads: Uint32Array,
    private readonly weights: Float32Array,
    private readonly edges: number[],
    uv: Float32Array,
    material: THREE.ShaderMaterial,
    lineMaterial: THREE.LineBasicMaterial,
  ) {
    const nq = quads.length / 4;
    const vpq = (SUB + 1) * (SUB + 1);
    this.pos = new Float32Array(nq * vpq * 3);
    this.tint = new Float32Array(nq * vpq * 3).fill(1);
    this.flag = new Float32Array(nq * vpq);
    const index: number[] = [];
    for (let e = 0; e < nq; e++)
      for (let j = 0; j < SUB; j++)
        for (let i = 0; i < SUB; i++) {
          const a = e * vpq + j * (SUB + 1) + i;
          const b = a + 1;
          const c = a + SUB + 1;
          const d = c + 1;
          index.push(a, b, d, a, d, c);
        }
    this.geometry.setIndex(index);
    this.geometry.setAttribute('position', new THREE.BufferAttribute(this.pos, 3));
    this.geometry.setAttribute('uv', new THREE.BufferAttribute(uv, 2));
    this.geometry.setAttribute('tint', new THREE.BufferAttribute(this.tint, 3));
    this.geometry.setAttribute('flag', new THREE.BufferAttribute(this.flag, 1));
    const local = new Float32Array(nq * vpq * 2);
    for (let e = 0, p = 0; e < nq; e++)
      for (let j = 0; j <= SUB; j++)
        for (let i = 0; i <= SUB; i++) {
          local[p++] = -1 + (2 * i) / SUB;
          local[p++] = -1 + (2 * j) / SUB;
        }
    this.geometry.setAttribute('local', new THREE.BufferAttribute(local, 2));
    this.mesh = new THREE.Mesh(this.geometry, material);
    this.mesh.frustumCulled = false;
    this.linePos = new Float32Array(edges.length * 3);
    const lg = new THREE.BufferGeometry();
    lg.setAttribute('position', new THREE.BufferAttribute(this.linePos, 3));
    this.outline = new THREE.LineSegments(lg, lineMaterial);
    this.outline.frustumCulled = false;
  }

  setFrame(frames: Float64Array, f: number, nNodes: number, z: number): void {
    const off = f * nNodes * 2;
    const nq = this.quads.length / 4;
    const vpq = (SUB + 1) * (SUB + 1);
    let p = 0;
    for (let e = 0; e < nq; e++) {
      const q = this.quads.subarray(4 * e, 4 * e + 4);
      for (let v = 0; v < vpq; v++) {
        const [x, y] = interpolate(frames, off, q, this.weights, 4 * v);
        this.pos[p++] = x;
        this.pos[p++] = y;
        this.pos[p++] = z;
      }
    }
    this.geometry.attributes.position!.needsUpdate = true;
    for (let i = 0; i < this.edges.length; i++) {
      const n = this.edges[i]!;
      this.linePos[3 * i] = frames[off + 2 * n]!;
      this.linePos[3 * i + 1] = frames[off + 2 * n + 1]!;
      this.linePos[3 * i + 2] = z + 0.01;
    }
    this.outline.geometry.attributes.position!.needsUpdate = true;
  }

  /** Per-quad tint (rgb, 3 per quad) and flags (1 per quad). */
  setQuadColours(tints: Float32Array | null, flags: Uint8Array | null, flagOffset: number): void {
    const nq = this.quads.length / 4;
    const vpq = (SUB + 1) * (SUB + 1);
    for (let e = 0; e < nq; e++) {
      const fl = flags ? flags[flagOffset + e]! : 0;
      for (let v = 0; v < vpq; v++) {
        const i = e * vpq + v;
        this.flag[i] = fl;
        if (tints) {
          this.tint[3 * i] = tints[3 * e]!;
          this.tint[3 * i + 1] = tints[3 * e + 1]!;
          this.tint[3 * i + 2] = tints[3 * e + 2]!;
        }
      }
    }
    this.geometry.attributes.tint!.needsUpdate = true;
    this.geometry.attributes.flag!.needsUpdate = true;
  }

  dispose(): void {
    this.geometry.dispose();
    this.outline.geometry.dispose();
  }
}

export class MorphView {
  readonly canvas: HTMLCanvasElement;
  readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.OrthographicCamera(-1, 1, 1, -1, -10, 10);
  private readonly weights = gridWeights(SUB);
  private data: ViewData | null = null;
  private style: ViewStyle = { colour: 'bands', wireframe: true, onionEvery: 0 };
  private image: SourceImage | null = null;
  private frame = 0;
  private body: Body | null = null;
  private wire: THREE.LineSegments | null = null;
  private onion: Body[] = [];
  private onionFor: { r: PathResult | null; n: number; colour: string } = { r: null, n: 0, colour: '' };
  private edges: { all: number[]; boundary: number[] } = { all: [], boundary: [] };
  private material: THREE.ShaderMaterial;
  private onionMaterial: THREE.ShaderMaterial;
  private readonly wireMaterial = new THREE.LineBasicMaterial({ color: 0x1d2430 });
  private readonly outlineMaterial = new THREE.LineBasicMaterial({ color: 0x1d2430, transparent: true, opacity: 0.45 });
  private readonly onionOutline = new THREE.LineBasicMaterial({ color: 0x394150, transparent: true, opacity: 0.35 });
  private texture: THREE.Texture | null = null;
  private heatScale: HeatScale | null = null;
  private box: Box = { minX: -1, minY: -1, maxX: 1, maxY: 1 };
  private pending = false;
  private readonly resizeObserver: ResizeObserver;
  /** Called after each render with the frame drawn. */
  onDrawn: ((frame: number) => void) | null = null;
  /** Extra content in world units drawn with the path (e.g. a detailed shape). */
  readonly overlay = new THREE.Group();
  /** Called before each render with the frame about to be drawn (to update the overlay). */
  beforeRender: ((frame: number) => void) | null = null;
  /** Screen pixels kept clear at the top when fitting (a caption over the view). */
  topInset: () => number = () => 0;
  /** Also fit this box (content beyond the mesh, e.g. a detailed outline). */
  fitExtra: Box | null = null;

  private readonly warn: HTMLElement;

  constructor(readonly host: HTMLElement) {
    this.canvas = document.createElement('canvas');
    this.canvas.className = 'view-canvas';
    host.appendChild(this.canvas);
    this.warn = document.createElement('div');
    this.warn.className = 'view-warn';
    this.warn.hidden = true;
    host.appendChild(this.warn);
    this.renderer = new THREE.WebGLRenderer({ canvas: this.canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
    this.renderer.setClearColor(0xfbfaf7, 1);
    const mk = (opacity: number) =>
      new THREE.ShaderMaterial({
        vertexShader: VERT,
        fragmentShader: FRAG,
        uniforms: {
          map: { value: null },
          useMap: { value: 0 },
          opacity: { value: opacity },
          bad: { value: new THREE.Vector3(...INVERTED_RGB) },
          wire: { value: 0 },
          wirePx: { value: 1.1 * Math.min(2, window.devicePixelRatio || 1) },
        },
        transparent: opacity < 1,
        depthTest: false,
        depthWrite: false,
        side: THREE.DoubleSide,
      });
    this.material = mk(1);
    this.onionMaterial = mk(0.16);
    this.scene.add(this.overlay);
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(host);
    this.resize();
  }

  get currentFrame(): number {
    return this.frame;
  }

  get nFrames(): number {
    return this.data?.result.nFrames ?? 0;
  }

  get result(): PathResult | null {
    return this.data?.result ?? null;
  }

  /** The bounding box of the path over all frames. */
  pathBox(): Box | null {
    return this.data ? bounds(this.data.result.frames) : null;
  }

  setData(data: ViewData | null, fit = true): void {
    const topologyChanged =
      !this.data || !data || this.data.quads.length !== data.quads.length || !this.data.quads.every((v, i) => v === data.quads[i]);
    this.data = data;
    this.heatScale = data ? new HeatScale(data.result.energyDensity) : null;
    if (topologyChanged) this.rebuild();
    else this.updateUv();
    if (fit && data)
      this.fit(
        this.fitExtra
          ? bounds([this.fitExtra.minX, this.fitExtra.minY, this.fitExtra.maxX, this.fitExtra.maxY], bounds(data.result.frames))
          : bounds(data.result.frames),
      );
    this.frame = Math.min(this.frame, Math.max(0, this.nFrames - 1));
    this.refresh();
  }

  setStyle(style: Partial<ViewStyle>): void {
    const colourChanged = style.colour !== undefined && style.colour !== this.style.colour;
    this.style = { ...this.style, ...style };
    if (colourChanged) this.updateUv();
    this.refresh();
  }

  setImage(image: SourceImage | null): void {
    this.image = image;
    if (this.style.colour === 'image') this.updateUv();
    this.refresh();
  }

  /** Show frame f (drawn on the next animation frame, or at once with `now`). */
  setFrame(f: number, now = false): void {
    this.frame = Math.max(0, Math.min(Math.round(f), Math.max(0, this.nFrames - 1)));
    this.refresh();
    if (now) this.render();
  }

  /** Fit the camera to a box (e.g. the path's bounding box over all frames). */
  fit(box: Box): void {
    if (!Number.isFinite(box.minX)) return;
    this.box = { ...box };
    this.updateCamera();
    this.requestRender();
  }

  /** Draw now (synchronously). */
  render(): void {
    this.pending = false;
    this.beforeRender?.(this.frame);
    this.renderer.render(this.scene, this.camera);
    this.onDrawn?.(this.frame);
  }

  requestRender(): void {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      if (this.pending) this.render();
    });
  }

  /** World → CSS pixel position within the canvas (for overlays). */
  toScreen(x: number, y: number): [number, number] {
    const v = new THREE.Vector3(x, y, 0).project(this.camera);
    const r = this.canvas.getBoundingClientRect();
    return [((v.x + 1) / 2) * r.width, ((1 - v.y) / 2) * r.height];
  }

  dispose(): void {
    this.resizeObserver.disconnect();
    this.clear();
    this.renderer.dispose();
    this.canvas.remove();
  }

  private clear(): void {
    for (const b of [this.body, ...this.onion])
      if (b) {
        this.scene.remove(b.mesh, b.outline);
        b.dispose();
      }
    this.onion = [];
    this.onionFor = { r: null, n: 0, colour: '' };
    this.body = null;
    if (this.wire) {
      this.scene.remove(this.wire);
      this.wire.geometry.dispose();
    }
    this.wire = null;
  }

  private rebuild(): void {
    this.clear();
    if (!this.data) return;
    this.edges = meshEdges(this.data.quads);
    this.body = new Body(this.data.quads, this.weights, this.edges.boundary, this.uv(), this.material, this.outlineMaterial);
    this.body.mesh.renderOrder = 2;
    this.body.outline.renderOrder = 3;
    this.scene.add(this.body.mesh, this.body.outline);
    const wg = new THREE.BufferGeometry();
    wg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(this.edges.all.length * 3), 3));
    this.wire = new THREE.LineSegments(wg, this.wireMaterial);
    this.wire.frustumCulled = false;
    this.wire.renderOrder = 4;
    this.scene.add(this.wire);
    this.updateUv();
  }

  /** Texture coordinates: the key-0 position of each patch point in the texture's box. */
  private uv(): Float32Array {
    const d = this.data!;
    const nq = d.quads.length / 4;
    const vpq = (SUB + 1) * (SUB + 1);
    const uv = new Float32Array(nq * vpq * 2);
    const box = this.style.colour === 'image' && this.image ? this.image.rect : bounds(d.source);
    const w = box.maxX - box.minX || 1;
    const h = box.maxY - box.minY || 1;
    let p = 0;
    for (let e = 0; e < nq; e++) {
      const q = d.quads.subarray(4 * e, 4 * e + 4);
      for (let v = 0; v < vpq; v++) {
        const [x, y] = interpolate(d.source, 0, q, this.weights, 4 * v);
        uv[p++] = (x - box.minX) / w;
        uv[p++] = (y - box.minY) / h;
      }
    }
    return uv;
  }

  private updateUv(): void {
    if (!this.data || !this.body) return;
    const uv = this.uv();
    for (const b of [this.body, ...this.onion]) {
      const a = b.geometry.attributes.uv as THREE.BufferAttribute;
      (a.array as Float32Array).set(uv);
      a.needsUpdate = true;
    }
    this.texture?.dispose();
    this.texture = null;
    const mode = this.style.colour;
    if (mode === 'bands' || mode === 'checker' || (mode === 'image' && !this.image)) {
      const box = bounds(this.data.source);
      this.texture = new THREE.CanvasTexture(
        textureCanvas(mode === 'checker' ? 'checker' : 'bands', box.maxX - box.minX, box.maxY - box.minY),
      );
    } else if (mode === 'image' && this.image) {
      this.texture = new THREE.Texture(this.image.image);
      this.texture.needsUpdate = true;
    }
    if (this.texture) {
      this.texture.colorSpace = THREE.NoColorSpace;
      this.texture.anisotropy = 4;
      this.texture.wrapS = this.texture.wrapT = THREE.ClampToEdgeWrapping;
    }
    for (const m of [this.material, this.onionMaterial]) {
      m.uniforms.map!.value = this.texture;
      m.uniforms.useMap!.value = this.texture ? 1 : 0;
    }
  }

  /** Per-quad heat colours of step `s` (energy density of the step into frame s+1). */
  private heatTints(f: number): Float32Array | null {
    const d = this.data!;
    if (this.style.colour !== 'energy' || !this.heatScale) return null;
    const nq = d.result.nQuads;
    const steps = d.result.nFrames - 1;
    const s = Math.max(0, Math.min(steps - 1, f - 1));
    const t = new Float32Array(nq * 3);
    for (let e = 0; e < nq; e++) {
      const v = steps > 0 ? d.result.energyDensity[s * nq + e]! : 0;
      t.set(heat(this.heatScale.t(v)), 3 * e);
    }
    return t;
  }

  private refresh(): void {
    if (!this.data || !this.body || !this.wire) {
      this.requestRender();
      return;
    }
    const r = this.data.result;
    const f = this.frame;
    const nq = r.nQuads;
    const drawBody = this.style.body !== false;
    this.body.mesh.visible = this.body.outline.visible = drawBody;
    this.body.setFrame(r.frames, f, r.nNodes, 0);
    this.body.setQuadColours(this.heatTints(f), r.inverted, f * nq);
    // Wireframe: every element edge.
    const wp = (this.wire.geometry.attributes.position as THREE.BufferAttribute).array as Float32Array;
    const off = f * r.nNodes * 2;
    this.edges.all.forEach((n, i) => {
      wp[3 * i] = r.frames[off + 2 * n]!;
      wp[3 * i + 1] = r.frames[off + 2 * n + 1]!;
      wp[3 * i + 2] = 0.02;
    });
    this.wire.geometry.attributes.position!.needsUpdate = true;
    // The wireframe is drawn by the body's shader (thick, anti-aliased element edges).
    this.wire.visible = false;
    this.material.uniforms.wire!.value = this.style.wireframe ? 1 : 0;
    let bad = 0;
    for (let e = 0; e < nq; e++) bad += r.inverted[f * nq + e]!;
    this.warn.hidden = bad === 0;
    this.warn.textContent =
      bad === nq ? `all ${nq} elements collapsed or inverted` : `${bad} of ${nq} elements inverted or collapsed (red)`;
    this.updateOnion();
    this.requestRender();
  }

  private updateOnion(): void {
    const d = this.data!;
    const r = d.result;
    const n = this.style.body === false ? 0 : this.style.onionEvery;
    if (this.onionFor.r === r && this.onionFor.n === n && this.onionFor.colour === this.style.colour) return;
    this.onionFor = { r, n, colour: this.style.colour };
    const wanted: number[] = [];
    if (n > 0) {
      for (let f = 0; f < r.nFrames; f += n) wanted.push(f);
      if (wanted[wanted.length - 1] !== r.nFrames - 1) wanted.push(r.nFrames - 1);
    }
    while (this.onion.length > wanted.length) {
      const b = this.onion.pop()!;
      this.scene.remove(b.mesh, b.outline);
      b.dispose();
    }
    while (this.onion.length < wanted.length) {
      const b = new Body(d.quads, this.weights, this.edges.boundary, this.uv(), this.onionMaterial, this.onionOutline);
      b.mesh.renderOrder = 0;
      b.outline.renderOrder = 1;
      this.scene.add(b.mesh, b.outline);
      this.onion.push(b);
    }
    wanted.forEach((f, i) => {
      const b = this.onion[i]!;
      b.setFrame(r.frames, f, r.nNodes, -0.1);
      b.setQuadColours(this.heatTints(f), r.inverted, f * r.nQuads);
    });
  }

  private resize(): void {
    const w = Math.max(1, this.host.clientWidth);
    const h = Math.max(1, this.host.clientHeight);
    this.renderer.setSize(w, h, false);
    this.updateCamera();
    this.render();
  }

  private updateCamera(): void {
    const w = Math.max(1, this.host.clientWidth);
    const fullH = Math.max(1, this.host.clientHeight);
    // The box is fitted below the inset (at most half the view).
    const inset = Math.min(Math.max(0, this.topInset()), fullH / 2);
    const h = fullH - inset;
    const b = this.box;
    const cx = (b.minX + b.maxX) / 2;
    const cy = (b.minY + b.maxY) / 2;
    let bw = (b.maxX - b.minX) * 1.12 || 2;
    let bh = (b.maxY - b.minY) * 1.12 || 2;
    const aspect = w / h;
    if (bw / bh > aspect) bh = bw / aspect;
    else bw = bh * aspect;
    this.camera.left = cx - bw / 2;
    this.camera.right = cx + bw / 2;
    this.camera.top = cy + bh / 2 + (bh * inset) / h;
    this.camera.bottom = cy - bh / 2;
    this.camera.updateProjectionMatrix();
  }
}
