// The JavaScript module in node: frames bit for bit equal to the native decoder's (every
// frame, after seeks, in every layout), streaming from a ReadableStream in small chunks,
// errors as RippleError with the C code, byte offset and message, and no leak across many
// decoders. Run by meson (web/meson.build) with the package built into the build dir.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { test } from 'node:test';
import { pathToFileURL } from 'node:url';

import { hashXyz } from './hash.js';
import { env, makeStreams } from './streams.js';

const pkg = env('RPL_WEB_PACKAGE');
const { loadRipple, RippleError } = await import(pathToFileURL(join(pkg, 'ripple.js')));
const ripple = await loadRipple();
const streams = makeStreams(join(env('RPL_WEB_TMP'), 'node'));
const { wave } = streams;

function* pieces(bytes, size) {
  for (let at = 0; at < bytes.length; at += size)
    yield bytes.subarray(at, at + size);
}

// A ReadableStream that hands out `bytes` in chunks of `size`, one per pull.
function readable(bytes, size) {
  const it = pieces(bytes, size);
  return new ReadableStream({
    pull(controller) {
      const { value, done } = it.next();
      if (done)
        controller.close();
      else
        controller.enqueue(value.slice()); // a chunk of its own, as fetch() gives
    },
  });
}

// Every frame of `bytes` decoded with `options`, as hashes of positions and normals.
async function decodeAll(source, options = {}) {
  const d = ripple.createDecoder(options);
  const pos = [], nrm = [], index = [];
  try {
    for await (const f of d.frames(source)) {
      index.push(f.index);
      pos.push(hashXyz(f.positions, d.info.vertices, f.stride, 0));
      if (f.normals)
        nrm.push(hashXyz(f.normals, d.info.vertices, f.stride, f.normalOffset));
    }
    return { pos, nrm, index, info: d.info };
  } finally {
    d.close();
  }
}

test('the package and the library have the version of package.json', () => {
  const manifest = JSON.parse(readFileSync(join(pkg, 'package.json'), 'utf8'));
  assert.equal(ripple.version, manifest.version);
});

test('npm packs and installs the package, and it loads by its name', () => {
  const dir = join(env('RPL_WEB_TMP'), 'npm');
  rmSync(dir, { recursive: true, force: true });
  mkdirSync(join(dir, 'app'), { recursive: true });
  const npm = (args, cwd) => execFileSync('npm', [...args, '--offline', '--no-audit', '--no-fund'],
                                          { cwd, encoding: 'utf8' });
  const [packed] = JSON.parse(npm(['pack', pkg, '--json', '--pack-destination', dir], dir));
  assert.deepEqual(packed.files.map((f) => f.path).sort(),
                   ['LICENSE.zstd', 'README.md', 'package.json', 'ripple.d.ts', 'ripple.js', 'ripple.wasm']);
  writeFileSync(join(dir, 'app', 'package.json'), '{"name": "app", "private": true, "type": "module"}');
  npm(['install', join(dir, packed.filename)], join(dir, 'app'));
  const out = execFileSync(process.execPath, ['--input-type=module', '-e',
    "const { loadRipple } = await import('ripple-decoder'); console.log((await loadRipple()).version);"],
    { cwd: join(dir, 'app'), encoding: 'utf8' });
  assert.equal(out.trim(), ripple.version);
});

test('stream info matches the native decoder', async () => {
  const { info } = await decodeAll([wave.bytes]);
  const n = wave.native;
  assert.equal(info.vertices, n.vertices);
  assert.equal(info.triangles, n.triangles);
  assert.equal(info.frames, n.frames);
  assert.equal(info.levels, n.levels);
  assert.equal(info.blocks, n.blocks);
  assert.ok(info.blocks >= 4, `a multi-block stream (${info.blocks} blocks)`);
  assert.equal(info.indices.length, 3 * n.triangles);
  assert.ok(info.indices.every((i) => i < n.vertices));
  // the hashes tell frames apart (an animation: no two frames alike)
  assert.equal(new Set(n.positions).size, n.frames);
  assert.equal(new Set(n.normals).size, n.frames);
});

test('every frame bit-exact, from a ReadableStream fed in 97-byte chunks', async () => {
  const r = await decodeAll(readable(wave.bytes, 97), { normals: true });
  assert.deepEqual(r.index, [...Array(wave.native.frames).keys()]);
  assert.deepEqual(r.pos, wave.native.positions);
  assert.deepEqual(r.nrm, wave.native.normals);
});

test('strides and interleaved normals give the same frames', async () => {
  for (const options of [{ stride: 4 }, { stride: 4, normals: true },
                         { normals: 'interleaved' }, { normals: 'interleaved', stride: 8, normalOffset: 4 }]) {
    const r = await decodeAll(pieces(wave.bytes, 4096), options);
    assert.deepEqual(r.pos, wave.native.positions, JSON.stringify(options));
    if (options.normals)
      assert.deepEqual(r.nrm, wave.native.normals, JSON.stringify(options));
  }
});

test('a Response (fetch()) decodes the same', async () => {
  const r = await decodeAll(new Response(readable(wave.bytes, 1 << 14)));
  assert.deepEqual(r.pos, wave.native.positions);
});

test('seek: the next frame is the one asked for, bit-exact, across blocks', () => {
  const d = ripple.createDecoder({ normals: true });
  try {
    for (let at = 0; !d.info; at += 512) { // the header chunks, then seek
      d.push(wave.bytes.subarray(at, at + 512));
      d.readFrame();
    }
    const frames = wave.native.frames;
    for (const target of [frames - 1, 0, 29, 30, 31, 59, 61, 45, 5, frames - 2]) {
      const offset = d.seek(target);
      assert.ok(Number.isInteger(offset) && offset > 0 && offset < wave.bytes.length);
      let at = offset;
      const got = [];
      while (got.length < 3 && got.length + target < frames) {
        const f = d.readFrame();
        if (f) {
          got.push(f.index);
          assert.equal(hashXyz(f.positions, d.info.vertices), wave.native.positions[f.index]);
          assert.equal(hashXyz(f.normals, d.info.vertices), wave.native.normals[f.index]);
          continue;
        }
        assert.ok(at < wave.bytes.length, `input for frame ${target + got.length}`);
        d.push(wave.bytes.subarray(at, at + 1000));
        at += 1000;
      }
      assert.equal(got[0], target, `seek to ${target}`);
      assert.deepEqual(got, got.map((_, i) => target + i));
    }
    assert.throws(() => d.seek(frames), (e) => e instanceof RippleError && e.codeName === 'RPL_ERR_RANGE');
  } finally {
    d.close();
  }
});

test('a truncated stream throws RPL_ERR_TRUNCATED with the native offset and message', async () => {
  const n = streams.truncated.native.error;
  const d = ripple.createDecoder();
  let frames = 0;
  await assert.rejects(async () => {
    for await (const f of d.frames(readable(streams.truncated.bytes, 500)))
      frames += f ? 1 : 0;
  }, (e) => {
    assert.ok(e instanceof RippleError && e instanceof Error);
    assert.equal(e.code, -5);
    assert.equal(e.codeName, 'RPL_ERR_TRUNCATED');
    assert.equal(e.code, n.code);
    assert.equal(e.offset, n.offset);
    assert.equal(e.offset, streams.truncated.bytes.length);
    assert.equal(e.message, n.message);
    return true;
  });
  assert.ok(frames > 0, 'the frames before the cut were delivered');
  // sticky: the decoder keeps saying so
  assert.throws(() => d.readFrame(), (e) => e.code === -5 && e.offset === n.offset);
  d.close();
});

test('a corrupt stream throws RPL_ERR_FORMAT at the byte the native decoder names', async () => {
  const n = streams.corrupt.native.error;
  assert.equal(n.code, -4);
  const d = ripple.createDecoder();
  await assert.rejects(async () => {
    for await (const f of d.frames(readable(streams.corrupt.bytes, 333)))
      assert.ok(f.index < wave.native.frames);
  }, (e) => e instanceof RippleError && e.code === n.code && e.codeName === 'RPL_ERR_FORMAT' &&
            e.offset === n.offset && e.message === n.message && /checksum/.test(e.message));
  d.close();
});

test('not a stream, a memory cap, bad options and a closed decoder are RippleErrors', () => {
  const junk = ripple.createDecoder();
  junk.push(new TextEncoder().encode('this is not a ripple stream, just some text'));
  assert.throws(() => junk.readFrame(), (e) => e.code === -4 && e.offset === 0 && /byte 0/.test(e.message));
  junk.close();

  // a cap below what the decoder itself needs is refused at once; one the stream exceeds,
  // when its header arrives
  assert.throws(() => ripple.createDecoder({ maxMemory: 1 << 16 }),
                (e) => e instanceof RippleError && e.codeName === 'RPL_ERR_INVALID_ARG');
  const capped = ripple.createDecoder({ maxChunkSize: 1 << 16, maxMemory: 1 << 20 });
  capped.push(wave.bytes);
  assert.throws(() => capped.readFrame(), (e) => e.codeName === 'RPL_ERR_LIMIT' && e.offset >= 0);
  capped.close();

  for (const options of [{ stride: 2 }, { normals: 'interleaved', stride: 5 }, { normals: 'yes' },
                         { maxVertices: -1 }, { maxMemory: -5 }, { maxChunkSize: 1 }])
    assert.throws(() => ripple.createDecoder(options),
                  (e) => e instanceof RippleError && e.codeName === 'RPL_ERR_INVALID_ARG',
                  JSON.stringify(options));

  const d = ripple.createDecoder();
  d.close();
  d.close(); // twice is fine
  assert.throws(() => d.push(wave.bytes), (e) => e.code === -1 && /closed/.test(e.message));
  assert.throws(() => d.readFrame(), (e) => e.code === -1);
  assert.throws(() => ripple.createDecoder().push('text'), (e) => e.code === -1);
});

test('1000 decoders created, used and closed leave the WebAssembly heap at its baseline', () => {
  // warm up once (the allocator's first requests), then measure
  ripple.createDecoder().close();
  const baseline = ripple.heapUsed();
  for (let i = 0; i < 1000; i++) {
    const d = ripple.createDecoder({ normals: i % 2 === 0 });
    // a prefix of the stream: every 10th decoder reads the header chunks (the stream's
    // structures: ~13 ms each), the others stop inside them
    d.push(wave.bytes.subarray(0, i % 10 === 0 ? wave.head : 64 + (i * 37) % Math.min(2048, wave.head - 64)));
    d.readFrame();
    assert.equal(!!d.info, i % 10 === 0, `decoder ${i} read the header`);
    if (i % 100 === 0) { // some decode frames, some fail
      d.push(wave.bytes.subarray(wave.head, wave.head + 8000));
      for (let f; (f = d.readFrame());)
        assert.ok(f.index < 60);
    }
    if (i % 100 === 50) {
      d.push(streams.corrupt.bytes.subarray(wave.head));
      assert.throws(() => { while (d.readFrame()); }, RippleError);
    }
    assert.ok(ripple.heapUsed() > baseline + (1 << 20), 'an open decoder holds its buffers');
    d.close();
    assert.equal(ripple.heapUsed(), baseline, `after decoder ${i}`);
  }
});

test('a decoder abandoned in the middle of frames() closes cleanly', async () => {
  const baseline = ripple.heapUsed();
  const d = ripple.createDecoder();
  for await (const f of d.frames(readable(wave.bytes, 1000)))
    if (f.index === 3)
      break;
  d.close();
  assert.equal(ripple.heapUsed(), baseline);
});
