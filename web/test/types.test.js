// ripple.d.ts compiles and types a realistic use of the package (usage.ts) with
// TypeScript's strictest checks, and a wrong use is rejected.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdirSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { join } from 'node:path';
import { test } from 'node:test';
import { fileURLToPath } from 'node:url';

import { env } from './streams.js';

const tsc = createRequire(import.meta.url).resolve('typescript/bin/tsc');
const here = fileURLToPath(new URL('.', import.meta.url));
const dir = join(env('RPL_WEB_TMP'), 'types');
mkdirSync(dir, { recursive: true });

function check(file) {
  const config = join(dir, 'tsconfig.json');
  writeFileSync(config, JSON.stringify({
    compilerOptions: {
      strict: true, noEmit: true, target: 'ES2022', module: 'ES2022', moduleResolution: 'node',
      lib: ['ES2022', 'DOM', 'DOM.Iterable', 'DOM.AsyncIterable'], skipLibCheck: false,
      exactOptionalPropertyTypes: true, noUncheckedIndexedAccess: true,
      baseUrl: '.', paths: { 'ripple-decoder': [join(env('RPL_WEB_PACKAGE'), 'ripple.d.ts')] },
    },
    files: [file],
  }));
  return execFileSync(process.execPath, [tsc, '-p', config], { encoding: 'utf8' });
}

test('the declarations type a realistic use of the package', () => {
  check(join(here, 'usage.ts'));
});

// wrong options, a stream's info and a level 0 mesh's vertex ids used without their null
// check, a level that is not a number
test('a wrong use does not compile', () => {
  const bad = join(dir, 'bad.ts');
  writeFileSync(bad, `import { loadRipple } from 'ripple-decoder';
const r = await loadRipple();
const d = r.createDecoder({ normals: 'sideways' });
const n: number = d.info.vertices;
d.setLevel('2');
const f = d.readFrame();
const id: number = f!.mesh.vertexIds[0];
export {};
`);
  assert.throws(() => check(bad), (e) => /TS2322|TS2820/.test(e.stdout) && /TS18047/.test(e.stdout) &&
                                         /TS2345/.test(e.stdout) && /bad.ts\(7,\d+\): error TS2531/.test(e.stdout));
});
