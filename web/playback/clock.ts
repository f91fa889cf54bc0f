// Playback: a clock over the frames of a path (play/pause, scrub, step, speed, loop modes).

export type LoopMode = 'loop' | 'pingpong' | 'once';

/** Frames per second at speed 1. */
export const BASE_FPS = 30;

export class Playback {
  private pos = 0;
  private dir = 1;
  private last = 0;
  private raf = 0;
  private n = 1;
  playing = false;
  speed = 1;
  mode: LoopMode = 'loop';
  /** Called whenever the shown frame may have changed. */
  onFrame: (frame: number) => void = () => {};
  /** Called when play state changes. */
  onState: () => void = () => {};

  get frame(): number {
    return Math.min(this.n - 1, Math.max(0, Math.floor(this.pos + 1e-9)));
  }

  get nFrames(): number {
    return this.n;
  }

  /** A new path: keeps the relative position (so a re-solve with other frame counts stays in place). */
  setFrames(n: number): void {
    const rel = this.n > 1 ? this.pos / (this.n - 1) : 0;
    this.n = Math.max(1, n);
    this.pos = Math.round(rel * (this.n - 1));
    this.onFrame(this.frame);
  }

  play(): void {
    if (this.playing) return;
    if (this.mode === 'once' && this.frame >= this.n - 1) this.pos = 0;
    this.playing = true;
    this.last = performance.now();
    this.raf = requestAnimationFrame(this.tick);
    this.onState();
  }

  pause(): void {
    if (!this.playing) return;
    this.playing = false;
    cancelAnimationFrame(this.raf);
    this.onState();
  }

  toggle(): void {
    if (this.playing) this.pause();
    else this.play();
  }

  seek(f: number): void {
    this.pos = Math.max(0, Math.min(this.n - 1, Math.round(f)));
    this.onFrame(this.frame);
  }

  step(d: number): void {
    this.pause();
    let f = this.frame + d;
    if (this.mode !== 'once') f = ((f % this.n) + this.n) % this.n;
    this.seek(f);
  }

  private readonly tick = (now: number): void => {
    if (!this.playing) return;
    const dt = Math.min(0.25, Math.max(0, (now - this.last) / 1000));
    this.last = now;
    const before = this.frame;
    this.advance(dt * BASE_FPS * this.speed);
    if (this.frame !== before) this.onFrame(this.frame);
    if (this.playing) this.raf = requestAnimationFrame(this.tick);
  };

  private advance(df: number): void {
    const last = this.n - 1;
    if (last <= 0) return;
    // A frame shows for 1/fps; the position runs over [0, n) so the last frame shows too.
    this.pos += this.dir * df;
    if (this.mode === 'loop') {
      if (this.pos >= this.n) this.pos -= this.n * Math.floor(this.pos / this.n);
    } else if (this.mode === 'pingpong') {
      if (this.pos > last) {
        this.pos = 2 * last - this.pos;
        this.dir = -1;
      }
      if (this.pos < 0) {
        this.pos = -this.pos;
        this.dir = 1;
      }
      this.pos = Math.max(0, Math.min(last, this.pos));
    } else if (this.pos > last) {
      this.pos = last;
      this.pause();
    }
  }
}
