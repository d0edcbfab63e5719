// Test streams, made at test time with the native build (nothing derived from real data is
// committed): the README's example animation encoded with a block every 30 frames (4 blocks,
// so seeking crosses blocks), the native decoder's hash of every frame, and a truncated and a
// corrupt copy with the native decoder's error for each; for the level of detail, the native
// hashes at every level, and the same animation with an adaptive hierarchy, every proposed
// block start taken (no trials, which may refuse them), so that its level meshes change
// between blocks.
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

export function env(name) {
  const v = process.env[name];
  if (!v)
    throw new Error(`${name} is not set (the web tests run from meson: meson test -C build)`);
  return v;
}

function nativeHashes(path, level = 0) {
  try {
    return JSON.parse(execFileSync(env('RPL_FRAME_HASH'), [path, '--level', String(level)],
                                   { encoding: 'utf8' }));
  } catch (e) {
    if (e.status === 1 && e.stdout)
      return JSON.parse(e.stdout); // {"error": ...}
    throw e;
  }
}

// The native hashes at levels 0 to `levels` (the last beyond the coarsest).
function atLevels(path, levels) {
  return Array.from({ length: levels + 1 }, (_, k) => nativeHashes(path, k));
}

// The offset of the first BLCK chunk of a .rpl stream (docs/bitstream.md: the header's size
// at byte 10, then chunks of tag, u32 length, payload, u32 CRC).
export function headBytes(bytes) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let at = view.getUint16(10, true);
  while (at + 8 <= bytes.length) {
    const tag = String.fromCharCode(...bytes.subarray(at, at + 4));
    if (tag === 'BLCK')
      return at;
    at += 12 + view.getUint32(at + 4, true);
  }
  throw new Error('no BLCK chunk');
}

// dir: a fresh folder of the test's own. Returns the streams' paths, bytes and native results.
export function makeStreams(dir) {
  mkdirSync(dir, { recursive: true });
  execFileSync(env('RPL_MAKE_EXAMPLE'), [dir]);
  const wave = join(dir, 'wave.rpl');
  // at 10 fps (12 s of playback, not 4 s at the player's default 30): the browser tests pause
  // the playback at given frames, and each of their steps can take a second on a loaded machine
  execFileSync(env('RPL_RIPPLE'), ['encode', join(dir, 'wave.pc2'), '-o', wave,
                                   '--keyframe-interval', '30', '--fps', '10', '--force'],
               { stdio: 'ignore' });
  const bytes = new Uint8Array(readFileSync(wave));
  // the stream's head (header, MESH, HIER, INDX: what a decoder reads before any frame) ends
  // where the first BLCK chunk starts; the damage goes into the frames after it
  const head = headBytes(bytes);
  const truncatedBytes = bytes.slice(0, head + Math.floor((bytes.length - head) * 0.6));
  const corruptBytes = bytes.slice();
  corruptBytes[head + Math.floor((bytes.length - head) * 0.5)] ^= 0x55; // in a frame: its chunk's CRC fails
  const truncated = join(dir, 'truncated.rpl'), corrupt = join(dir, 'corrupt.rpl');
  writeFileSync(truncated, truncatedBytes);
  writeFileSync(corrupt, corruptBytes);
  const adaptive = join(dir, 'adaptive.rpl');
  execFileSync(env('RPL_RIPPLE'), ['encode', join(dir, 'wave.pc2'), '-o', adaptive,
                                   '--keyframe-interval', '30', '--hierarchy', 'adaptive',
                                   '--block-threshold', '0.01', '--min-block', '2',
                                   '--adapt-first-level', '0', '--block-trial', 'off',
                                   '--fps', '10', '--force'], { stdio: 'ignore' });
  const native = nativeHashes(wave);
  return {
    dir,
    wave: { path: wave, bytes, head, native, levels: atLevels(wave, native.levels) },
    adaptive: { path: adaptive, bytes: new Uint8Array(readFileSync(adaptive)),
                levels: atLevels(adaptive, native.levels) },
    truncated: { path: truncated, bytes: truncatedBytes, native: nativeHashes(truncated) },
    corrupt: { path: corrupt, bytes: corruptBytes, native: nativeHashes(corrupt) },
  };
}
