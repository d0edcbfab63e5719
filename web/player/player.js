// The player page: loads a .rpl by URL (?src=URL, or the form) or from a dropped / chosen
// file, starts playing as soon as the first frame has arrived, plays at the stream's frame
// rate (30 when it has none) with play / pause and a timeline that seeks, and shows the
// stream's size, rate, counts, the frame and the decode time per frame. The level picker
// chooses the level of detail on any frame: playing, the next frame comes at the new level;
// paused, the frame shown is decoded again at it.
//
// For tests and embedding it reports on window: a 'ripple-frame' event per decoded frame
// (detail: { index, level, positions, normals, vertices, mesh }; views valid during the
// event), 'ripple-error' (detail: the error), and body's data-state (idle, loading,
// buffering, playing, paused, ended, error), data-frame and data-level (the frame shown and
// its level).
import { loadRipple, RippleError } from 'ripple-decoder';

import { ByteStore, Playback, receive } from './playback.js';
import { View } from './view.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const loop = params.get('loop') !== '0';

const ripplePromise = loadRipple();
const view = new View($('view'));
let session = null; // the stream being played

function setState(s) {
  document.body.dataset.state = s;
  $('status').textContent = { idle: 'drop a .rpl file, or give its URL', loading: 'loading…',
                              buffering: 'buffering…', playing: '', paused: 'paused',
                              ended: 'end', error: '' }[s] ?? '';
}

function kib(n) {
  return n < 1024 ? `${n} B` : n < 1 << 20 ? `${(n / 1024).toFixed(1)} KiB` : `${(n / (1 << 20)).toFixed(2)} MiB`;
}

function showError(e) {
  const box = $('error');
  box.textContent = e instanceof RippleError
    ? `This stream cannot be decoded: ${e.codeName} (${e.code})` +
      `${e.offset !== null ? ` at byte ${e.offset}` : ''}\n${e.message}`
    : `${e.message ?? e}`;
  box.hidden = false;
  setState('error');
  window.dispatchEvent(new CustomEvent('ripple-error', { detail: e }));
}

class Session {
  constructor(ripple, stream, name, total) {
    this.name = name;
    this.abort = new AbortController();
    this.store = new ByteStore(total);
    this.playback = new Playback(ripple, this.store, { onFrame: (f) => this.decoded(f) });
    this.shown = -1;     // frame on screen
    this.playhead = 0;   // in frames: advances with time while playing
    this.playing = true;
    this.failed = false;
    this.decodeTotal = 0;
    this.decodedCount = 0;
    receive(this.store, stream, this.abort.signal);
  }

  decoded(f) {
    window.dispatchEvent(new CustomEvent('ripple-frame', { detail: {
      index: f.index, level: f.level, positions: f.positions, normals: f.normals,
      vertices: f.vertices, mesh: f.mesh,
    } }));
  }

  get fps() {
    return this.playback.info?.frameRate || 30;
  }

  // One animation frame: advance the playhead, decode and show the frame it points at.
  tick(dt) {
    if (this.failed)
      return;
    const info = this.playback.info;
    if (info && this.playing && this.shown === Math.floor(this.playhead)) {
      this.playhead += dt * this.fps / 1000;
      if (this.playhead >= info.frames) {
        if (loop) {
          this.playhead %= info.frames;
        } else {
          this.playhead = info.frames - 1;
          this.pause('ended');
        }
      }
    }
    const wanted = Math.floor(this.playhead);
    if (wanted !== this.shown)
      this.show(wanted);
    this.stats();
  }

  show(target) {
    let f;
    try {
      f = this.playback.frameAt(target);
    } catch (e) { // the decoder's errors are sticky: this stream is over
      this.failed = true;
      this.playing = false;
      this.abort.abort();
      this.updatePlayButton();
      $('play').disabled = $('timeline').disabled = $('level').disabled = true;
      showError(e);
      return;
    }
    if (this.playback.decoded) {
      this.decodeTotal += this.playback.decodeMs;
      this.decodedCount += this.playback.decoded;
      this.lastDecode = this.playback.decodeMs / this.playback.decoded;
    }
    if (!f) {
      setState(this.playback.info ? 'buffering' : 'loading');
      return;
    }
    const info = this.playback.info;
    if (!view.mesh)
      this.start(info, f);
    else
      view.update(f);
    this.shown = f.index;
    document.body.dataset.frame = String(f.index);
    document.body.dataset.level = String(f.level);
    $('s-vertices').textContent = f.vertices.toLocaleString('en');
    $('s-triangles').textContent = f.mesh.triangles.toLocaleString('en');
    $('timeline').value = String(f.index);
    $('frame-label').textContent = `${f.index + 1} / ${info.frames}`;
    if (document.body.dataset.state !== 'ended')
      setState(this.playing ? 'playing' : 'paused');
  }

  start(info, first) {
    view.setMesh(first);
    $('timeline').max = String(info.frames - 1);
    $('timeline').disabled = false;
    $('play').disabled = false;
    const picker = $('level');
    picker.replaceChildren(...info.levelVertices.map((n, k) => new Option(
      `${k ? `level ${k}` : 'full mesh'} (${n.toLocaleString('en')} vertices)`, String(k))));
    picker.value = String(first.level);
    picker.disabled = info.levels < 2;
    $('s-fps').textContent = info.frameRate ? `${+info.frameRate.toFixed(3)} fps`
                                            : '30 fps (the stream gives none)';
    $('s-blocks').textContent = `${info.blocks}` +
      (info.keyframeInterval ? ` (a keyframe every ${info.keyframeInterval})` : '');
    $('s-levels').textContent = `${info.levels} levels`;
    this.updatePlayButton();
  }

  stats() {
    const s = this.store, info = this.playback.info;
    const size = s.total ?? (s.complete ? s.length : null);
    $('s-size').textContent = s.complete || s.length === s.total ? kib(s.length)
      : `${kib(s.length)} of ${size !== null ? kib(size) : '?'}`;
    if (info) {
      const bpvf = size !== null ? 8 * size / (info.vertices * info.frames) : null;
      $('s-bpvf').textContent = bpvf !== null ? `${bpvf.toFixed(3)} bpvf` : '-';
      $('s-frame').textContent = this.shown >= 0 ? `${this.shown + 1} of ${info.frames}` : '-';
    }
    if (this.decodedCount)
      $('s-decode').textContent = `${this.lastDecode.toFixed(2)} ms/frame ` +
        `(mean ${(this.decodeTotal / this.decodedCount).toFixed(2)})`;
  }

  play() {
    const info = this.playback.info;
    if (!info || this.failed)
      return;
    if (document.body.dataset.state === 'ended')
      this.playhead = 0;
    this.playing = true;
    setState('playing');
    this.updatePlayButton();
  }

  pause(state = 'paused') {
    this.playing = false;
    setState(state);
    this.updatePlayButton();
  }

  seek(frame) {
    this.playhead = frame;
    if (this.playing)
      setState('playing');
  }

  // The level of detail: the frames decoded from now on have it; paused, the frame shown is
  // decoded again at it (a seek to itself).
  setLevel(level) {
    if (this.failed)
      return;
    this.playback.setLevel(level);
    if (!this.playing && this.shown >= 0)
      this.show(this.shown);
  }

  updatePlayButton() {
    $('play').innerHTML = this.playing ? '&#10074;&#10074;' : '&#9654;';
    $('play').setAttribute('aria-label', this.playing ? 'pause' : 'play');
  }

  close() {
    this.abort.abort();
    this.playback.close();
  }
}

async function open(make) {
  session?.close();
  session = null;
  view.clear();
  $('error').hidden = true;
  $('timeline').disabled = $('play').disabled = $('level').disabled = true;
  $('level').replaceChildren(new Option('full mesh', '0')); // a new stream starts at the full mesh
  for (const id of ['s-size', 's-bpvf', 's-vertices', 's-triangles', 's-frame', 's-fps',
                    's-decode', 's-blocks'])
    $(id).textContent = '-';
  setState('loading');
  try {
    const ripple = await ripplePromise;
    const { stream, name, total } = await make();
    session = new Session(ripple, stream, name, total);
    document.title = `${name} - ripple player`;
  } catch (e) {
    showError(e);
  }
}

function openUrl(url) {
  $('url').value = url;
  open(async () => {
    const r = await fetch(url);
    if (!r.ok)
      throw new Error(`Cannot load ${url}: HTTP ${r.status} ${r.statusText}`);
    const n = Number(r.headers.get('Content-Length'));
    return { stream: r.body, name: url.split('/').pop(), total: n > 0 ? n : null };
  });
}

function openFile(file) {
  open(async () => ({ stream: file.stream(), name: file.name, total: file.size }));
}

$('open').addEventListener('submit', (e) => {
  e.preventDefault();
  const url = $('url').value.trim();
  if (url)
    openUrl(url);
});
$('file').addEventListener('change', () => {
  if ($('file').files[0])
    openFile($('file').files[0]);
});
document.addEventListener('dragover', (e) => {
  e.preventDefault();
  document.body.classList.add('dragging');
});
document.addEventListener('dragleave', () => document.body.classList.remove('dragging'));
document.addEventListener('drop', (e) => {
  e.preventDefault();
  document.body.classList.remove('dragging');
  const file = e.dataTransfer?.files[0];
  if (file)
    openFile(file);
});
$('play').addEventListener('click', () => {
  if (session)
    session.playing ? session.pause() : session.play();
});
$('timeline').addEventListener('input', () => session?.seek(Number($('timeline').value)));
$('level').addEventListener('change', () => session?.setLevel(Number($('level').value)));
document.addEventListener('keydown', (e) => {
  if (e.key === ' ' && e.target === document.body && session) {
    e.preventDefault();
    session.playing ? session.pause() : session.play();
  }
});

// A long gap between animation frames (a background tab, the first render compiling its
// shaders) resumes playback where it was instead of jumping over the frames in between.
const MAX_STEP_MS = 250;
let last = performance.now();
function frame(now) {
  session?.tick(Math.min(now - last, MAX_STEP_MS));
  last = now;
  view.render();
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);

window.ripplePlayer = { get session() { return session; }, view, openUrl, openFile };
setState('idle');
if (params.get('src'))
  openUrl(params.get('src'));
