// The frame hash of web/frame_hash.c, in JavaScript (node and the browser tests): two 32-bit
// lanes over the bit patterns of x, y, z of every vertex, read from an array of `stride`
// floats per vertex starting at float `offset`.
export function hashXyz(floats, vertices, stride = 3, offset = 0) {
  const words = new Uint32Array(floats.buffer, floats.byteOffset, floats.length);
  let h1 = 2166136261, h2 = 0x9747b28c;
  for (let v = 0; v < vertices; v++) {
    for (let k = 0; k < 3; k++) {
      const w = words[v * stride + offset + k];
      h1 = Math.imul(h1 ^ w, 16777619);
      h2 = Math.imul(h2 ^ w, 0x5bd1e995);
      h2 ^= h2 >>> 15;
    }
  }
  return (h1 >>> 0).toString(16).padStart(8, '0') + (h2 >>> 0).toString(16).padStart(8, '0');
}
