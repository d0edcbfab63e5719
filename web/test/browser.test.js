// The player page in headless Chromium (Debian's, driven by puppeteer-core), served from
// 127.0.0.1: every frame it decodes equals the native decoder's bit for bit, playback
// advances (two screenshots differ, the mesh covers a plausible part of the canvas),
// scrubbing shows the frame asked for, the level picker switches the level of detail (paused
// and playing, bit-exact at every level), a truncated or corrupt stream shows a clear error
// and nothing crashes, a dropped file plays, and playback starts before a throttled server
// has sent the last byte. Screenshots go to build/web/test-out/browser/ (artefacts of the run).
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { after, before, test } from 'node:test';

import puppeteer from 'puppeteer-core';

import { playerMounts, startServer } from '../player/serve.js';
import { BACKGROUND } from '../player/view.js';
import { decodePng } from './png.js';
import { env, makeStreams } from './streams.js';

const out = join(env('RPL_WEB_TMP'), 'browser');
const streams = makeStreams(out);
const native = streams.wave.native;
const THROTTLE = { bytes: 1024, ms: 40 }; // the 28 KB test stream in about 1.2 s

let server, browser, page, pageErrors;

// In the page before its scripts: the hashes of every frame the player decodes, by index
// ([positions, normals, level, level mesh]).
const hashSource = readFileSync(new URL('./hash.js', import.meta.url), 'utf8').replace(/^export /gm, '');
function collectHashes(hashXyzSource) {
  // eslint-disable-next-line no-new-func
  const hashXyz = new Function(`${hashXyzSource}; return hashXyz;`)();
  window.__frames = { hashes: {}, order: [], first: null };
  window.addEventListener('ripple-frame', (e) => {
    const { index, level, positions, normals, vertices, mesh } = e.detail;
    const f = window.__frames;
    f.hashes[index] = [hashXyz(positions, vertices), hashXyz(normals, vertices), level,
                       hashXyz(null, 0, 0, 0, mesh)];
    f.order.push(index);
    if (!f.first) {
      const s = window.ripplePlayer.session;
      f.first = { at: Date.now(), received: s.store.length, total: s.store.total };
    }
  });
}

async function open(query) {
  pageErrors = [];
  await page.goto(`${server.url}/player/?${query}`);
}

const state = () => page.evaluate(() => document.body.dataset.state);
const shown = () => page.evaluate(() => Number(document.body.dataset.frame ?? -1));
const waitFor = (fn, arg, timeout = 20000) => page.waitForFunction(fn, { timeout, polling: 50 }, arg);

// The page as the user sees it, saved; and the canvas alone (overlays hidden) as pixels.
async function screenshot(name) {
  writeFileSync(join(out, `${name}.png`), await page.screenshot());
  const clip = await page.$eval('#view', (el) => {
    const r = el.getBoundingClientRect();
    document.body.classList.add('bare');
    return { x: r.x, y: r.y, width: r.width, height: r.height };
  });
  const png = await page.screenshot({ clip });
  await page.evaluate(() => document.body.classList.remove('bare'));
  return decodePng(Buffer.from(png));
}

// The play / pause button, clicked in the page (a mouse click through the protocol can take
// seconds on a loaded machine, and the playback would run on meanwhile).
const clickPlay = () => page.$eval('#play', (el) => el.click());

// Pauses once frame `frame` is shown (or the playback has ended first, on a slow machine):
// the state is then 'paused' or 'ended', and the frame shown stays.
async function pauseAt(frame) {
  await waitFor((f) => Number(document.body.dataset.frame) >= f || document.body.dataset.state === 'ended', frame);
  await page.$eval('#play', (el) => {
    if (document.body.dataset.state === 'playing')
      el.click();
  });
  assert.match(await state(), /^(paused|ended)$/);
  return shown();
}

async function resume() {
  if (await state() === 'paused')
    await clickPlay();
}

// Share of the pixels that are not the background (the mesh), and of those that differ.
function covered({ pixels }) {
  const bg = [(BACKGROUND >> 16) & 255, (BACKGROUND >> 8) & 255, BACKGROUND & 255];
  let n = 0;
  for (let i = 0; i < pixels.length; i += 4)
    n += Math.abs(pixels[i] - bg[0]) + Math.abs(pixels[i + 1] - bg[1]) + Math.abs(pixels[i + 2] - bg[2]) > 24;
  return n / (pixels.length / 4);
}
function differ(a, b) {
  let n = 0;
  for (let i = 0; i < a.pixels.length; i += 4)
    n += Math.abs(a.pixels[i] - b.pixels[i]) + Math.abs(a.pixels[i + 1] - b.pixels[i + 1]) +
         Math.abs(a.pixels[i + 2] - b.pixels[i + 2]) > 24;
  return n / (a.pixels.length / 4);
}

before(async () => {
  server = await startServer({
    ...playerMounts(env('RPL_WEB_PACKAGE')),
    '/streams/': { dir: streams.dir },
    '/slow/': { dir: streams.dir, throttle: THROTTLE },
  });
  browser = await puppeteer.launch({
    executablePath: env('RPL_CHROMIUM'),
    headless: true,
    userDataDir: join(out, 'profile'),
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync',
           '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--window-size=900,700'],
  });
  page = await browser.newPage();
  await page.setViewport({ width: 900, height: 700 });
  page.on('pageerror', (e) => pageErrors.push(e.message));
  page.on('console', (m) => m.type() === 'error' && pageErrors.push(m.text()));
  await page.evaluateOnNewDocument(collectHashes, hashSource);
  await page.evaluateOnNewDocument(() => document.addEventListener('DOMContentLoaded', () => {
    const style = document.createElement('style');
    style.textContent = '.bare #stats, .bare #status, .bare #error { visibility: hidden }';
    document.head.append(style);
  }));
});

after(async () => {
  await browser?.close();
  await server?.close();
});

test('WebGL renders in this browser (SwiftShader without a GPU)', async () => {
  await open('');
  const gl = await page.evaluate(() => {
    const c = document.createElement('canvas').getContext('webgl2');
    return c ? c.getParameter(c.VERSION) : null;
  });
  assert.ok(gl, 'a WebGL 2 context');
});

test('playback advances, and every frame the page decodes is bit-exact', async () => {
  await open('src=/streams/wave.rpl&loop=0');
  const atA = await pauseAt(15); // paused for the screenshots: they show the frame they say
  const a = await screenshot('playing-early');
  await resume();
  const atB = await pauseAt(atA + 20);
  const b = await screenshot('playing-later');
  await resume();
  assert.ok(atB > atA, `frame ${atA} then ${atB}`);
  const ca = covered(a), cb = covered(b), d = differ(a, b);
  assert.ok(ca > 0.05 && ca < 0.95 && cb > 0.05 && cb < 0.95,
            `the mesh covers ${(100 * ca).toFixed(1)}% and ${(100 * cb).toFixed(1)}% of the canvas`);
  assert.ok(d > 0.005, `the screenshots differ in ${(100 * d).toFixed(2)}% of the pixels`);

  await waitFor(() => document.body.dataset.state === 'ended', undefined, 30000);
  const frames = await page.evaluate(() => window.__frames);
  assert.deepEqual(frames.order, [...Array(native.frames).keys()], 'each frame decoded once, in order');
  assert.deepEqual(frames.order.map((i) => frames.hashes[i][0]), native.positions);
  assert.deepEqual(frames.order.map((i) => frames.hashes[i][1]), native.normals);
  const stats = await page.evaluate(() => ({
    vertices: document.getElementById('s-vertices').textContent,
    frame: document.getElementById('s-frame').textContent,
    bpvf: document.getElementById('s-bpvf').textContent,
    decode: document.getElementById('s-decode').textContent,
  }));
  assert.equal(stats.vertices, native.vertices.toLocaleString('en'));
  assert.equal(stats.frame, `${native.frames} of ${native.frames}`);
  const bpvf = (8 * streams.wave.bytes.length / (native.vertices * native.frames)).toFixed(3);
  assert.equal(stats.bpvf, `${bpvf} bpvf`);
  assert.match(stats.decode, /^\d+\.\d\d ms\/frame \(mean \d+\.\d\d\)$/);
  assert.deepEqual(pageErrors, []);
});

test('scrubbing seeks: the frame shown is the frame asked for, decoded bit-exact', async () => {
  await open('src=/streams/wave.rpl&loop=0');
  await pauseAt(2);
  assert.equal(await state(), 'paused');
  for (const target of [77, 12, 13, 119, 30, 0, 95]) {
    await page.evaluate(() => { window.__frames.hashes = {}; window.__frames.order = []; });
    await page.$eval('#timeline', (el, t) => {
      el.value = String(t);
      el.dispatchEvent(new Event('input', { bubbles: true }));
    }, target);
    await waitFor((t) => document.body.dataset.frame === String(t), target);
    const frames = await page.evaluate(() => window.__frames);
    assert.equal(frames.order.at(-1), target);
    assert.deepEqual(frames.hashes[target], [native.positions[target], native.normals[target], 0,
                                             native.meshes[target]], `frame ${target}`);
    assert.equal(await page.$eval('#frame-label', (el) => el.textContent), `${target + 1} / ${native.frames}`);
  }
  await screenshot('scrub-95');
  assert.equal(await state(), 'paused');
  await clickPlay(); // plays on from frame 95
  await waitFor(() => Number(document.body.dataset.frame) >= 100);
  assert.deepEqual(pageErrors, []);
});

test('the level picker switches the level of detail on any frame, bit-exact', async () => {
  const levels = native.levels, atLevel = streams.wave.levels;
  await open('src=/streams/wave.rpl&loop=0');
  const at = await pauseAt(10);
  const stopped = await state(); // 'paused', or 'ended' when the playback outran the test
  const picker = await page.$eval('#level', (el) => ({
    disabled: el.disabled, value: el.value, options: [...el.options].map((o) => [o.value, o.textContent]) }));
  assert.equal(picker.disabled, false);
  assert.equal(picker.value, '0');
  assert.deepEqual(picker.options, atLevel.slice(0, levels).map((n, k) =>
    [String(k), `${k ? `level ${k}` : 'full mesh'} (${n.level_vertices.toLocaleString('en')} vertices)`]));
  const full = await screenshot('level-0');
  // paused: the frame shown is decoded again at the level picked
  for (const level of [2, 1, levels - 1, 0]) {
    await page.evaluate(() => { window.__frames.hashes = {}; window.__frames.order = []; });
    await page.select('#level', String(level));
    await waitFor((l) => document.body.dataset.level === String(l), level);
    const frames = await page.evaluate(() => window.__frames);
    const n = atLevel[level];
    assert.deepEqual(frames.order, [at], 'the frame shown, decoded once more');
    assert.deepEqual(frames.hashes[at], [n.positions[at], n.normals[at], level, n.meshes[at]], `level ${level}`);
    assert.equal(await shown(), at);
    assert.equal(await state(), stopped);
    assert.equal(await page.$eval('#s-vertices', (el) => el.textContent), n.level_vertices.toLocaleString('en'));
    // what three.js draws: the level's vertices and triangles
    const drawn = await page.evaluate(() => {
      const g = window.ripplePlayer.view.mesh.geometry;
      return [g.attributes.position.count, g.attributes.normal.count, g.index.count];
    });
    const triangles = Number((await page.$eval('#s-triangles', (el) => el.textContent)).replace(/,/g, ''));
    assert.deepEqual(drawn, [n.level_vertices, n.level_vertices, 3 * triangles]);
    if (level === levels - 1) { // the smooth test wave changes little, but visibly
      const coarse = await screenshot(`level-${level}`);
      const c = covered(coarse), d = differ(full, coarse);
      assert.ok(c > 0.05, `the coarsest level covers ${(100 * c).toFixed(1)}% of the canvas`);
      assert.ok(d > 0.0005, `it looks different from the full mesh: ${(100 * d).toFixed(2)}% of the pixels`);
    }
  }
  // playing: the frames after the switch come at the new level
  await page.evaluate(() => { window.__frames.hashes = {}; window.__frames.order = []; });
  await clickPlay();
  await waitFor((f) => Number(document.body.dataset.frame) >= f, at + 5);
  await page.select('#level', '1');
  await waitFor(() => document.body.dataset.state === 'ended', undefined, 30000);
  const frames = await page.evaluate(() => window.__frames);
  const lv = frames.order.map((i) => frames.hashes[i][2]);
  const switched = lv.indexOf(1);
  assert.ok(switched > 0 && lv.slice(0, switched).every((l) => l === 0) && lv.slice(switched).every((l) => l === 1),
            `levels ${lv}`);
  for (const i of frames.order) {
    const n = atLevel[frames.hashes[i][2]];
    assert.deepEqual(frames.hashes[i], [n.positions[i], n.normals[i], frames.hashes[i][2], n.meshes[i]], `frame ${i}`);
  }
  assert.equal(frames.order.at(-1), native.frames - 1);
  assert.deepEqual(pageErrors, []);
});

for (const [kind, codeName] of [['truncated', 'RPL_ERR_TRUNCATED'], ['corrupt', 'RPL_ERR_FORMAT']]) {
  test(`a ${kind} stream shows a clear error on the page, and the page goes on working`, async () => {
    const n = streams[kind].native.error;
    await open(`src=/streams/${kind}.rpl`);
    await waitFor(() => document.body.dataset.state === 'error');
    const text = await page.$eval('#error', (el) => (el.hidden ? '' : el.textContent));
    await screenshot(`error-${kind}`);
    assert.ok(text.includes(codeName), text);
    assert.ok(text.includes(`at byte ${n.offset}`), text);
    assert.ok(text.includes(n.message), text);
    assert.ok(await shown() > 0, 'the frames before the damage were shown');
    assert.deepEqual(await page.evaluate(() => [document.getElementById('play').disabled,
                                                document.getElementById('timeline').disabled]),
                     [true, true], 'nothing more to play');
    assert.deepEqual(pageErrors, [], 'no uncaught exception');
    // the page still works: another stream plays
    await page.evaluate(() => window.ripplePlayer.openUrl('/streams/wave.rpl'));
    await waitFor(() => document.body.dataset.state === 'playing' && Number(document.body.dataset.frame) >= 3);
    assert.equal(await page.$eval('#error', (el) => el.hidden), true);
  });
}

test('a missing URL shows the HTTP error', async () => {
  await open('src=/streams/missing.rpl');
  await waitFor(() => document.body.dataset.state === 'error');
  assert.match(await page.$eval('#error', (el) => el.textContent), /HTTP 404/);
  assert.deepEqual(pageErrors.filter((e) => !/404/.test(e)), []); // the browser logs the 404 itself
});

test('a dropped file plays', async () => {
  await open('');
  await page.evaluate(async () => {
    const blob = await (await fetch('/streams/wave.rpl')).blob();
    const dt = new DataTransfer();
    dt.items.add(new File([blob], 'dropped.rpl'));
    document.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  });
  await waitFor(() => document.body.dataset.state === 'playing' && Number(document.body.dataset.frame) >= 5);
  assert.equal(await page.title(), 'dropped.rpl - ripple player');
});

test('playback starts before a throttled server has sent the last byte', async () => {
  await open('src=/slow/wave.rpl&loop=0');
  await waitFor(() => document.body.dataset.state === 'ended', undefined, 30000);
  const { first, order } = await page.evaluate(() => window.__frames);
  const lastByte = server.sent.get('/slow/wave.rpl');
  assert.ok(lastByte, 'the server sent the whole stream');
  assert.ok(first.at < lastByte - 200,
            `first frame ${lastByte - first.at} ms before the last byte`);
  // the head (connectivity, texture coordinates, hierarchy) comes first; the first frame
  // must show before half of the frames have arrived
  const head = streams.wave.head;
  assert.ok(first.received < head + (streams.wave.bytes.length - head) / 2,
            `first frame after ${first.received} of ${streams.wave.bytes.length} bytes (head ${head})`);
  assert.equal(first.total, streams.wave.bytes.length);
  assert.deepEqual(order, [...Array(native.frames).keys()]);
  assert.deepEqual(pageErrors, []);
});
