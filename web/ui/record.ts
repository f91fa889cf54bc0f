// Record the animation as WebM: MediaRecorder on the canvas's capture stream, stepping
// through every frame at the playback rate.

export async function recordWebm(canvas: HTMLCanvasElement, nFrames: number, drawFrame: (f: number) => void, fps = 30): Promise<Blob> {
  if (typeof MediaRecorder === 'undefined' || !canvas.captureStream) throw new Error('this browser cannot record video');
  const stream = canvas.captureStream(fps);
  const type = ['video/webm;codecs=vp9', 'video/webm;codecs=vp8', 'video/webm'].find((t) => MediaRecorder.isTypeSupported(t));
  if (!type) throw new Error('this browser cannot record WebM');
  const rec = new MediaRecorder(stream, { mimeType: type, videoBitsPerSecond: 6_000_000 });
  const chunks: Blob[] = [];
  rec.ondataavailable = (e) => {
    if (e.data.size) chunks.push(e.data);
  };
  const done = new Promise<void>((resolve) => (rec.onstop = () => resolve()));
  rec.start();
  for (let f = 0; f < nFrames; f++) {
    drawFrame(f);
    await new Promise((r) => setTimeout(r, 1000 / fps));
  }
  await new Promise((r) => setTimeout(r, 200));
  rec.stop();
  await done;
  for (const t of stream.getTracks()) t.stop();
  return new Blob(chunks, { type: 'video/webm' });
}
