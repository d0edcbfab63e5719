// Decode speed of ripple.wasm, the same measurement in node and in the browser (and the same
// as `frame_hash --time`, natively): the whole stream from memory, pushed 64 KiB at a time,
// positions only, a new decoder per run; the median of `runs`.
export function decodeSpeed(ripple, bytes, runs) {
  const times = [];
  let info = null;
  for (let r = 0; r < runs; r++) {
    const t0 = performance.now();
    const d = ripple.createDecoder();
    let frames = 0;
    for (let at = 0; !d.done; ) {
      if (d.readFrame()) {
        frames++;
      } else if (!d.done) {
        if (at >= bytes.length)
          d.end();
        else
          d.push(bytes.subarray(at, at + 65536));
        at += 65536;
      }
    }
    info = d.info;
    d.close();
    times.push((performance.now() - t0) / 1000);
    if (frames !== info.frames)
      throw new Error(`decoded ${frames} of ${info.frames} frames`);
  }
  times.sort((a, b) => a - b);
  const median = times[runs >> 1];
  return { vertices: info.vertices, frames: info.frames, runs, median_s: median,
           vertex_frames_per_s: info.vertices * info.frames / median };
}
