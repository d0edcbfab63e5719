// The hashes of web/frame_hash.c, in JavaScript (node and the browser tests): two 32-bit
// lanes over 32-bit words, h1 FNV-1a and h2 multiply-xorshift, as 16 hex digits. (One
// function: the browser tests send its source into the page.)
//   hashXyz(floats, vertices, stride, offset): a frame's, the bit patterns of x, y, z of
//     every vertex, read from an array of `stride` floats per vertex from float `offset`;
//   hashXyz(null, 0, 0, 0, mesh): a level mesh's (frame.mesh), its vertex ids (none at
//     level 0) then its indices.
export function hashXyz(floats, vertices, stride = 3, offset = 0, mesh = null) {
  let h1 = 2166136261, h2 = 0x9747b28c;
  const add = (w) => {
    h1 = Math.imul(h1 ^ w, 16777619);
    h2 = Math.imul(h2 ^ w, 0x5bd1e995);
    h2 ^= h2 >>> 15;
  };
  if (floats) {
    const words = new Uint32Array(floats.buffer, floats.byteOffset, floats.length);
    for (let v = 0; v < vertices; v++)
      for (let k = 0; k < 3; k++)
        add(words[v * stride + offset + k]);
  }
  for (const words of mesh ? [mesh.vertexIds ?? [], mesh.indices] : [])
    for (const w of words)
      add(w);
  return (h1 >>> 0).toString(16).padStart(8, '0') + (h2 >>> 0).toString(16).padStart(8, '0');
}

export const hashMesh = (mesh) => hashXyz(null, 0, 0, 0, mesh);
