// A static server for the player page, on 127.0.0.1 only: /player/ (this folder), /ripple/
// (the built package: ripple.js, ripple.wasm), /three/ (three.js from web/node_modules) and
// any folders the caller adds; the browser tests add their streams, some served slowly.
//
//   node web/player/serve.js BUILD_DIR [PORT] [FOLDER_OF_RPL_FILES]
//   then open http://127.0.0.1:PORT/player/?src=/files/NAME.rpl
import { createReadStream, statSync } from 'node:fs';
import { createServer } from 'node:http';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = fileURLToPath(new URL('.', import.meta.url));
const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8', '.wasm': 'application/wasm', '.json': 'application/json',
  '.rpl': 'application/octet-stream', '.png': 'image/png', '.ts': 'text/plain; charset=utf-8',
};

// mounts: { '/prefix/': { dir, throttle?: { bytes, ms } } }; a throttled mount sends `bytes`
// every `ms` milliseconds and records when each response's last byte went out (sent).
export function startServer(mounts, port = 0) {
  const sent = new Map();
  const server = createServer((req, res) => {
    const url = new URL(req.url, 'http://127.0.0.1');
    if (url.pathname === '/') {
      res.writeHead(302, { Location: '/player/' }).end();
      return;
    }
    const prefix = Object.keys(mounts).find((p) => url.pathname.startsWith(p));
    if (!prefix) {
      res.writeHead(404).end('not found');
      return;
    }
    const mount = mounts[prefix];
    const root = resolve(mount.dir);
    let path = normalize(join(root, decodeURIComponent(url.pathname.slice(prefix.length))));
    if (path !== root && !path.startsWith(root + sep)) {
      res.writeHead(403).end('forbidden');
      return;
    }
    let st;
    try {
      st = statSync(path);
      if (st.isDirectory()) {
        path = join(path, 'index.html');
        st = statSync(path);
      }
    } catch {
      res.writeHead(404).end('not found');
      return;
    }
    res.writeHead(200, { 'Content-Type': TYPES[extname(path)] ?? 'application/octet-stream',
                         'Content-Length': st.size, 'Cache-Control': 'no-store' });
    if (req.method === 'HEAD') {
      res.end();
      return;
    }
    const file = createReadStream(path, mount.throttle ? { highWaterMark: mount.throttle.bytes } : {});
    if (!mount.throttle) {
      file.pipe(res);
      return;
    }
    // one piece per tick: the browser sees the stream arrive over time
    file.on('data', (piece) => {
      file.pause();
      res.write(piece);
      setTimeout(() => file.resume(), mount.throttle.ms);
    });
    file.on('end', () => {
      sent.set(url.pathname, Date.now());
      res.end();
    });
    req.on('close', () => file.destroy());
  });
  return new Promise((ok, fail) => {
    server.on('error', fail);
    server.listen(port, '127.0.0.1', () => ok({
      server, sent, url: `http://127.0.0.1:${server.address().port}`,
      close: () => new Promise((done) => { server.closeAllConnections?.(); server.close(done); }),
    }));
  });
}

// The page's own folders: the player, the built package (build/web/package), three.js.
export function playerMounts(packageDir) {
  return {
    '/player/': { dir: here },
    '/ripple/': { dir: packageDir },
    '/three/': { dir: join(here, '..', 'node_modules', 'three') },
  };
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const [build, port = '8080', files] = process.argv.slice(2);
  if (!build) {
    console.error('usage: node web/player/serve.js BUILD_DIR [PORT] [FOLDER_OF_RPL_FILES]');
    process.exit(2);
  }
  const mounts = playerMounts(join(build, 'web', 'package'));
  if (files)
    mounts['/files/'] = { dir: files };
  const s = await startServer(mounts, Number(port));
  console.log(`${s.url}/player/${files ? '?src=/files/NAME.rpl' : ''}`);
}
