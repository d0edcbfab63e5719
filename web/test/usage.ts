// How a TypeScript project uses ripple-decoder: compiled by types.test.js against
// ripple.d.ts (tsc --strict --noEmit), so that the declarations stay complete and usable.
import { loadRipple, RippleError } from 'ripple-decoder';
import type { Decoder, Frame, LevelMesh, Ripple, StreamInfo } from 'ripple-decoder';

export async function play(url: string, draw: (positions: Float32Array, normals: Float32Array | null) => void): Promise<number> {
  const ripple = await loadRipple({ wasm: new URL('./ripple.wasm', 'https://example.org/') });
  const decoder: Decoder = ripple.createDecoder({ normals: 'interleaved', stride: 8, normalOffset: 4, maxMemory: 1 << 28 });
  let shown = 0;
  try {
    const response = await fetch(url);
    for await (const frame of decoder.frames(response.body!)) {
      const info: StreamInfo = decoder.info!;
      const f: Frame = frame;
      if (f.index === 0)
        console.log(info.vertices, info.triangles, info.frameRate, info.levels, info.indices.length);
      draw(f.positions, f.normals);
      shown++;
    }
  } catch (e) {
    if (e instanceof RippleError)
      console.error(e.code, e.codeName, e.offset ?? 'no offset', e.message);
    throw e;
  } finally {
    decoder.close();
  }
  return shown + ripple.heapUsed();
}

// Level of detail: a coarse level first, the full mesh once the viewer comes close; the
// index buffer is rebuilt when the frame's mesh changes.
export function levelOfDetail(ripple: Ripple, chunk: Uint8Array, near: () => boolean,
                              upload: (indices: Uint32Array, ids: Uint32Array | null) => void): number {
  const decoder = ripple.createDecoder({ level: 2, normals: true });
  decoder.push(chunk);
  let mesh: LevelMesh | null = null;
  let vertices = 0;
  for (let f = decoder.readFrame(); f; f = decoder.readFrame()) {
    const m: LevelMesh = f.mesh;
    if (m !== mesh) {
      mesh = m;
      upload(m.indices, m.vertexIds);
    }
    const level: number = f.level;
    vertices += f.vertices + level + m.triangles + m.generation + (m.vertexIds?.[0] ?? 0);
    decoder.setLevel(near() ? 0 : Math.min(decoder.level + 1, (decoder.info?.levels ?? 1) - 1));
  }
  const counts: readonly number[] = decoder.info?.levelVertices ?? [];
  decoder.close();
  return vertices + (counts[0] ?? 0);
}

export function pushStyle(decoder: Decoder, chunk: Uint8Array): Frame[] {
  decoder.push(chunk);
  const frames: Frame[] = [];
  for (let f = decoder.readFrame(); f; f = decoder.readFrame())
    frames.push({ ...f, positions: f.positions.slice() });
  if (decoder.done)
    decoder.end();
  else if (decoder.info && decoder.info.frames > 10)
    decoder.seek(decoder.info.frames - 1);
  return frames;
}
