// Sizes of the web package and decode speed, native against node against Chromium, on the
// same streams (docs/results.md, "Web"), at the full mesh or at a level of detail. The
// streams are encoded at default settings into BUILD/web/bench/ from ../shared/data (never
// committed).
//   node web/bench/bench.js BUILD_DIR [--runs N] [--level K] SEQUENCE...
//   (or: meson compile -C BUILD bench-web)
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { gzipSync } from 'node:zlib';

import puppeteer from 'puppeteer-core';

import { playerMounts, startServer } from '../player/serve.js';
import { decodeSpeed } from './decode_speed.js';

const here = fileURLToPath(new URL('.', import.meta.url));
const args = process.argv.slice(2);
const build = resolve(args.shift() ?? '');
let runs = 5, level = 0;
while (args[0] === '--runs' || args[0] === '--level') {
  const v = Number(args[1]);
  if (args[0] === '--runs')
    runs = v;
  else
    level = v;
  args.splice(0, 2);
}
const data = resolve(here, '..', '..', '..', 'shared', 'data');
const sequences = args.length ? args : ['horse-gallop', 'cloth-flag', 'dance'];
if (!existsSync(join(build, 'web', 'package', 'ripple.wasm')) || !(runs >= 1) ||
    !(Number.isInteger(level) && level >= 0)) {
  console.error('usage: node web/bench/bench.js BUILD_DIR [--runs N] [--level K] SEQUENCE... (after meson compile -C BUILD_DIR)');
  process.exit(2);
}
const pkg = join(build, 'web', 'package');
const out = join(build, 'web', 'bench');
mkdirSync(out, { recursive: true });

const size = (p) => {
  const b = readFileSync(p);
  return { raw: b.length, gzip: gzipSync(b, { level: 9 }).length };
};
const wasm = size(join(pkg, 'ripple.wasm')), js = size(join(pkg, 'ripple.js'));
console.log(`ripple.wasm ${wasm.raw} bytes (gzip -9 ${wasm.gzip}); ripple.js ${js.raw} bytes (gzip -9 ${js.gzip})`);

const { loadRipple } = await import(pathToFileURL(join(pkg, 'ripple.js')));
const ripple = await loadRipple();
const server = await startServer({ ...playerMounts(pkg), '/bench/': { dir: here }, '/streams/': { dir: out } });
const browser = await puppeteer.launch({
  executablePath: process.env.RPL_CHROMIUM ?? '/usr/bin/chromium', headless: true,
  userDataDir: join(out, 'profile'),
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const page = await browser.newPage();
await page.goto(`${server.url}/bench/index.html`);
await page.waitForFunction(() => typeof window.bench === 'function');

const M = (r) => (r.vertex_frames_per_s / 1e6).toFixed(2);
if (level)
  console.log(`\nAt level of detail ${level}: M vf/s counts the full mesh's vertices.`);
console.log(`\n| sequence | vertices x frames | stream bytes | native M vf/s | node M vf/s | Chromium M vf/s | node / native | Chromium / native |`);
console.log('|---|---|---|---|---|---|---|---|');
try {
  for (const seq of sequences) {
    const rpl = join(out, `${seq}.rpl`);
    if (!existsSync(rpl))
      execFileSync(join(build, 'cli', 'ripple'), ['encode', join(data, seq, 'anim.pc2'), '--mesh',
                   join(data, seq, 'mesh.obj'), '-o', rpl], { stdio: 'ignore' });
    const bytes = new Uint8Array(readFileSync(rpl));
    const native = JSON.parse(execFileSync(join(build, 'web', 'frame_hash'),
                                           [rpl, '--time', String(runs), '--level', String(level)],
                                           { encoding: 'utf8' }));
    const node = decodeSpeed(ripple, bytes, runs, level);
    const chromium = await page.evaluate((u, n, k) => window.bench(u, n, k), `/streams/${seq}.rpl`, runs, level);
    console.log(`| ${seq} | ${native.vertices} x ${native.frames} | ${bytes.length} | ${M(native)} | ${M(node)} | ` +
                `${M(chromium)} | ${(node.vertex_frames_per_s / native.vertex_frames_per_s).toFixed(2)} | ` +
                `${(chromium.vertex_frames_per_s / native.vertex_frames_per_s).toFixed(2)} |`);
  }
} finally {
  await browser.close();
  await server.close();
}
