// The JavaScript module in node: frames bit for bit equal to the native decoder's (every
// frame, after seeks, in every layout, at every level of detail and switching level on any
// frame), streaming from a ReadableStream in small chunks, errors as RippleError with the C
// code, byte offset and message, and no leak across many decoders. Run by meson (web/meson.build) with the package built into the build dir.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { test } from 'node:test';
import { pathToFileURL } from 'node:url';

import { hashMesh, hashXyz } from './hash.js';
import { env, makeStreams } from './streams.js';

const pkg = env('RPL_WEB_PACKAGE');
const { loadRipple, RippleError } = await import(pathToFileURL(join(pkg, 'ripple.js')));
const ripple = await loadRipple();
const streams = makeStreams(join(env('RPL_WEB_TMP'), 'node'));
const { wave, adaptive } = streams;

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

// Every frame of `bytes` decoded with `options`, as hashes of positions, normals and level
// meshes, with each frame's level, vertex count and mesh object.
async function decodeAll(source, options = {}) {
  const d = ripple.createDecoder(options);
  const pos = [], nrm = [], index = [], level = [], vertices = [], mesh = [], meshes = [];
  try {
    for await (const f of d.frames(source)) {
      index.push(f.index);
      pos.push(hashXyz(f.positions, f.vertices, f.stride, 0));
      if (f.normals)
        nrm.push(hashXyz(f.normals, f.vertices, f.stride, f.normalOffset));
      level.push(f.level);
      vertices.push(f.vertices);
      assert.equal(f.positions.length, f.stride * f.vertices);
      mesh.push(hashMesh(f.mesh));
      meshes.push(f.mesh);
    }
    return { pos, nrm, index, level, vertices, mesh, meshes, info: d.info };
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

test('prepare() is false until the start is pushed, then true; the frames stay bit-exact', () => {
  const d = ripple.createDecoder();
  try {
    assert.equal(d.prepare(), false); // nothing pushed
    let at = 0, answers = [];
    while (at < wave.bytes.length) {
      d.push(wave.bytes.subarray(at, at + 97));
      at += 97;
      answers.push(d.prepare());
      if (answers.at(-1))
        break;
    }
    assert.ok(answers.length > 1 && answers.at(-1) === true);
    assert.deepEqual(answers.slice(0, -1), Array(answers.length - 1).fill(false));
    d.push(wave.bytes.subarray(at));
    d.end();
    const pos = [];
    for (let f; (f = d.readFrame());)
      pos.push(hashXyz(f.positions, f.vertices, f.stride, 0));
    assert.ok(d.done);
    assert.deepEqual(pos, wave.native.positions);
  } finally {
    d.close();
  }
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

test('every level of detail decodes bit-exact, with the native level mesh', async () => {
  const levels = wave.native.levels;
  assert.ok(levels >= 3, `${levels} levels`);
  for (let k = 0; k <= levels; k++) { // the last: beyond the coarsest, the coarsest
    const n = wave.levels[k];
    const want = Math.min(k, levels - 1);
    assert.equal(n.level, want);
    const r = await decodeAll(readable(wave.bytes, 4000), { normals: true, level: k });
    assert.deepEqual(r.index, [...Array(n.frames).keys()]);
    assert.deepEqual(r.pos, n.positions, `positions at level ${k}`);
    assert.deepEqual(r.nrm, n.normals, `normals at level ${k}`);
    assert.deepEqual(r.mesh, n.meshes, `level meshes at level ${k}`);
    assert.ok(r.level.every((l) => l === want) && r.vertices.every((v) => v === n.level_vertices));
    assert.equal(r.info.levelVertices[want], n.level_vertices);
    // a static hierarchy: one mesh object for the whole stream
    assert.ok(r.meshes.every((m) => m === r.meshes[0]));
    const m = r.meshes[0];
    assert.ok(Object.isFrozen(m) && m.level === want && m.vertices === n.level_vertices);
    if (want === 0) {
      assert.equal(m.vertexIds, null);
      assert.equal(m.indices, r.info.indices);
      assert.deepEqual(r.pos, wave.native.positions);
    } else {
      assert.ok(m.vertexIds.every((v, i) => v < wave.native.vertices && (i === 0 || m.vertexIds[i - 1] < v)));
      assert.equal(m.indices.length, 3 * m.triangles);
      assert.ok(m.indices.every((i) => i < m.vertices));
    }
  }
  const counts = wave.levels.slice(0, levels).map((n) => n.level_vertices);
  assert.deepEqual(counts, [...counts].sort((a, b) => b - a));
  assert.ok(counts[0] > counts[levels - 1]);
});

test('a level frame is the full frame at the level\'s vertex ids, bit for bit', () => {
  const full = [], lod = [];
  for (const [level, into] of [[0, full], [2, lod]]) {
    const d = ripple.createDecoder({ level });
    d.push(wave.bytes);
    d.end();
    for (let f; (f = d.readFrame());)
      into.push({ positions: f.positions.slice(), mesh: f.mesh });
    d.close();
  }
  assert.equal(lod.length, full.length);
  for (let i = 0; i < lod.length; i += 17) {
    const { positions, mesh } = lod[i];
    const picked = new Float32Array(3 * mesh.vertices);
    mesh.vertexIds.forEach((v, j) => picked.set(full[i].positions.subarray(3 * v, 3 * v + 3), 3 * j));
    assert.deepEqual(new Uint32Array(positions.buffer), new Uint32Array(picked.buffer), `frame ${i}`);
  }
});

test('setLevel switches the level on any frame, also after a seek, bit-exact', () => {
  const levels = wave.native.levels;
  const schedule = [levels - 1, 0, 2, 1, 1, levels + 5, 0, 0, 1]; // up, down, beyond, the same
  const d = ripple.createDecoder({ normals: 'interleaved', level: schedule[0] });
  assert.equal(d.level, schedule[0]);
  const check = (f, asked) => {
    const n = wave.levels[Math.min(asked, levels)];
    assert.equal(f.level, Math.min(asked, levels - 1));
    assert.equal(f.vertices, n.level_vertices);
    assert.equal(hashXyz(f.positions, f.vertices, 6, 0), n.positions[f.index], `frame ${f.index} at ${asked}`);
    assert.equal(hashXyz(f.normals, f.vertices, 6, 3), n.normals[f.index]);
    assert.equal(hashMesh(f.mesh), n.meshes[f.index]);
  };
  try {
    let at = 0, count = 0, last = null;
    for (;;) {
      const f = d.readFrame();
      if (!f) {
        if (d.done)
          break;
        if (at >= wave.bytes.length)
          d.end();
        else
          d.push(wave.bytes.subarray(at, at + 700));
        at += 700;
        continue;
      }
      const asked = schedule[count % schedule.length];
      check(f, asked);
      if (last && last.level === f.level)
        assert.equal(f.mesh, last, 'the mesh object stays while the level does');
      last = f.mesh;
      count++;
      d.setLevel(schedule[count % schedule.length]);
    }
    assert.equal(count, wave.native.frames);
    // a seek at a level: the frame asked for at that level; the level changes after it too
    for (const [target, level] of [[45, 1], [3, 2], [100, 0]]) {
      d.setLevel(level);
      let off = d.seek(target);
      const f = (() => {
        for (;;) {
          const g = d.readFrame();
          if (g)
            return g;
          d.push(wave.bytes.subarray(off, off + 4000));
          off += 4000;
        }
      })();
      assert.equal(f.index, target);
      check(f, level);
    }
  } finally {
    d.close();
  }
  for (const bad of [-1, 1.5, 2 ** 32, '1', null]) { // (level: null is the default, as for the caps)
    if (bad !== null)
      assert.throws(() => ripple.createDecoder({ level: bad }),
                    (e) => e instanceof RippleError && e.codeName === 'RPL_ERR_INVALID_ARG', String(bad));
    const ok = ripple.createDecoder();
    assert.throws(() => ok.setLevel(bad), (e) => e.codeName === 'RPL_ERR_INVALID_ARG', String(bad));
    ok.close();
  }
  assert.throws(() => d.setLevel(1), (e) => e.code === -1 && /closed/.test(e.message));
});

test('a time-varying hierarchy: the level mesh is taken again when a block changes it', async () => {
  for (const level of [1, 2]) {
    const n = adaptive.levels[level];
    assert.ok(n.blocks > 4, `${n.blocks} blocks`);
    const changes = n.meshes.flatMap((h, i) => (i > 0 && h !== n.meshes[i - 1] ? [i] : []));
    assert.ok(changes.length >= 2, `level ${level}'s mesh changes at frames ${changes}`);
    const r = await decodeAll(readable(adaptive.bytes, 1500), { normals: true, level });
    assert.deepEqual(r.pos, n.positions);
    assert.deepEqual(r.nrm, n.normals);
    assert.deepEqual(r.mesh, n.meshes);
    // a new object exactly where the mesh changes, and the earlier ones kept their contents
    const fresh = r.meshes.flatMap((m, i) => (i > 0 && m !== r.meshes[i - 1] ? [i] : []));
    assert.deepEqual(fresh, changes);
    assert.deepEqual(r.meshes.map(hashMesh), n.meshes, 'the copies are never written again');
    assert.ok(new Set(r.meshes.map((m) => m.generation)).size > changes.length / 2);
  }
  // level 0's mesh is the input's whatever the blocks do
  const r0 = await decodeAll([adaptive.bytes], { level: 0 });
  assert.deepEqual(r0.pos, adaptive.levels[0].positions);
  assert.ok(r0.meshes.every((m) => m === r0.meshes[0]));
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
  assert.throws(() => ripple.createDecoder({ maxMemory: 1 << 10 }),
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
    const d = ripple.createDecoder({ normals: i % 2 === 0, level: i % 3 });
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
    // the input buffer is the stream's largest chunk, allocated at its header: an open
    // decoder holds its struct, and its stream's buffers once the header has arrived
    assert.ok(ripple.heapUsed() > baseline, 'an open decoder holds its memory');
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
