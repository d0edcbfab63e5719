// Decode speed of ripple.wasm, the same measurement in node and in the browser (and the same
// as `frame_hash --time [--level K]`, natively): the whole stream from memory, pushed 64 KiB
// at a time, positions only, at level of detail `level`, a new decoder per run; the median of
// `runs`, in full-mesh vertex-frames per second (a coarser level counts as fast as it runs).
export function decodeSpeed(ripple, bytes, runs, level = 0) {
  const times = [];
  let info = null;
  for (let r = 0; r < runs; r++) {
    const t0 = performance.now();
    const d = ripple.createDecoder({ level });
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
  return { vertices: info.vertices, frames: info.frames, level, runs, median_s: median,
           vertex_frames_per_s: info.vertices * info.frames / median };
}
