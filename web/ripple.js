// ripple-decoder: ripple's streaming .rpl decoder (the C library, compiled to ripple.wasm)
// for browsers and node. README.md shows the use; ripple.d.ts documents every member.
//
// Memory: a Ripple instance owns one WebAssembly memory; each Decoder allocates its state
// there and frees it in close(). Frames are views of that memory, written in place by the
// decoder: nothing is copied per frame, and a frame's arrays are valid until the next call
// on its decoder. The WebAssembly memory can grow while a decoder reads the stream's header
// chunks or an I-frame; views are re-made after each call, so always read frame.positions
// from the frame just returned. A level's mesh (frame.mesh: vertex ids and triangles) is
// copied out of the heap once, when the frames' level or the level's hierarchy changes.

const PINNED_CODES = { // include/ripple/common.h: pinned forever
  0: 'RPL_OK', 1: 'RPL_END', 2: 'RPL_NEED_INPUT', [-1]: 'RPL_ERR_INVALID_ARG',
  [-2]: 'RPL_ERR_NOMEM', [-3]: 'RPL_ERR_IO', [-4]: 'RPL_ERR_FORMAT',
  [-5]: 'RPL_ERR_TRUNCATED', [-6]: 'RPL_ERR_LIMIT', [-7]: 'RPL_ERR_MISMATCH',
  [-8]: 'RPL_ERR_NONFINITE', [-9]: 'RPL_ERR_RANGE', [-10]: 'RPL_ERR_EXISTS',
  [-11]: 'RPL_ERR_UNSUPPORTED', [-12]: 'RPL_ERR_EMPTY',
};
const OK = 0, END = 1, NEED_INPUT = 2;
const ERR_INVALID_ARG = -1, ERR_NOMEM = -2, ERR_RANGE = -9;

/** A decoder error: the C status code, the stream byte at fault and the decoder's message. */
export class RippleError extends Error {
  constructor(code, message, offset = null) {
    super(message);
    this.name = 'RippleError';
    this.code = code;
    this.codeName = PINNED_CODES[code] ?? 'RPL_ERR_UNKNOWN';
    this.offset = offset;
  }
}

const isNode = typeof process === 'object' && typeof process.versions?.node === 'string';

async function wasmSource(wasm) {
  wasm = await wasm;
  if (wasm instanceof WebAssembly.Module || wasm instanceof ArrayBuffer ||
      ArrayBuffer.isView(wasm))
    return wasm;
  if (typeof Response !== 'undefined' && wasm instanceof Response)
    return wasm;
  const url = wasm === undefined ? new URL('./ripple.wasm', import.meta.url) : wasm;
  if (isNode && (url instanceof URL ? url.protocol === 'file:' : !/^[a-z]+:/i.test(url))) {
    const { readFile } = await import('node:fs/promises');
    return readFile(url);
  }
  return fetch(url);
}

async function instantiate(source, imports) {
  if (source instanceof WebAssembly.Module)
    return WebAssembly.instantiate(source, imports);
  if (typeof Response !== 'undefined' && source instanceof Response) {
    if (!source.ok)
      throw new Error(`ripple.wasm: HTTP ${source.status} ${source.statusText} (${source.url})`);
    if (WebAssembly.instantiateStreaming &&
        source.headers.get('Content-Type')?.startsWith('application/wasm'))
      return (await WebAssembly.instantiateStreaming(source, imports)).instance;
    source = await source.arrayBuffer();
  }
  return (await WebAssembly.instantiate(source, imports)).instance;
}

/**
 * Loads and instantiates ripple.wasm. options.wasm: where the module is (default: the
 * ripple.wasm beside this file): a URL or path, a fetch() Response, the bytes, or a compiled
 * WebAssembly.Module (or a promise of one of these).
 */
export async function loadRipple(options = {}) {
  let ripple = null;
  const imports = { env: { emscripten_notify_memory_growth: () => ripple?._grown() } };
  const instance = await instantiate(await wasmSource(options.wasm), imports);
  ripple = new Ripple(instance);
  return ripple;
}

/** One instance of the WebAssembly module: its memory, and the decoders made in it. */
export class Ripple {
  constructor(instance) {
    this._x = instance.exports;
    this._x._initialize();
    this._memory = this._x.memory;
    this._u8 = null;
    this.version = this._string(this._x.rplw_version());
  }

  /** Bytes of the WebAssembly heap in use (malloc's count): for leak checks. */
  heapUsed() {
    return this._x.rplw_heap_used();
  }

  /** Creates a decoder; see ripple.d.ts for the options. */
  createDecoder(options = {}) {
    return new Decoder(this, options);
  }

  _grown() {
    this._u8 = null;
  }

  _bytes() {
    if (!this._u8 || this._u8.buffer !== this._memory.buffer)
      this._u8 = new Uint8Array(this._memory.buffer);
    return this._u8;
  }

  _string(ptr) {
    const u8 = this._bytes();
    let end = ptr;
    while (u8[end])
      end++;
    return new TextDecoder().decode(u8.subarray(ptr, end));
  }
}

function uint32(v, name) {
  if (!Number.isInteger(v) || v < 0 || v > 0xffffffff)
    throw new RippleError(ERR_INVALID_ARG, `${name}: ${v} is not an integer in [0, 2^32)`);
  return v;
}

function limit(options, name) {
  return uint32(options[name] ?? 0, name);
}

function layout(options) {
  const normals = options.normals ?? false;
  const interleaved = normals === 'interleaved';
  const stride = options.stride ?? (interleaved ? 6 : 3);
  const normalOffset = interleaved ? (options.normalOffset ?? 3) : (normals ? 0 : -1);
  if (normals !== false && normals !== true && !interleaved)
    throw new RippleError(ERR_INVALID_ARG, `normals: ${normals}: false, true or 'interleaved'`);
  if (!Number.isInteger(stride) || stride < 3 || stride > 1 << 16)
    throw new RippleError(ERR_INVALID_ARG, `stride: ${stride}: an integer >= 3 (floats per vertex)`);
  if (interleaved && (!Number.isInteger(normalOffset) || normalOffset < 3 ||
                      normalOffset + 3 > stride))
    throw new RippleError(ERR_INVALID_ARG,
      `normalOffset: ${normalOffset}: the normals need floats [3, stride) of each vertex`);
  return { stride, normalOffset };
}

/** A streaming decoder: push() the stream's bytes, readFrame() the frames. */
export class Decoder {
  constructor(ripple, options = {}) {
    const { stride, normalOffset } = layout(options);
    const maxMemory = options.maxMemory ?? 0;
    if (typeof maxMemory !== 'number' || !(maxMemory >= 0))
      throw new RippleError(ERR_INVALID_ARG, `maxMemory: ${maxMemory}: a byte count >= 0`);
    const args = [limit(options, 'maxVertices'), limit(options, 'maxTriangles'),
                  limit(options, 'maxFrames'), limit(options, 'maxChunkSize'),
                  limit(options, 'level')];
    this._ripple = ripple;
    this._x = ripple._x;
    const status = this._x.rplw_alloc(4);
    if (!status)
      throw new RippleError(ERR_NOMEM, 'out of memory');
    const w = this._x.rplw_create(stride, normalOffset, maxMemory, ...args, status);
    const st = new Int32Array(ripple._memory.buffer, status, 1)[0];
    this._x.rplw_free(status);
    if (!w)
      throw new RippleError(st, `cannot create a decoder: ${ripple._string(this._x.rplw_strerror(st))}`);
    this._w = w;
    this.stride = stride;
    this.normalOffset = normalOffset;
    this._level = args[4];
    this._info = null;
    this._frame = null;
    this._mesh = null;
    this._buffer = null;
    this._ended = false;
    this.done = false;
  }

  /** The stream's description once its header chunks were pushed, else null. */
  get info() {
    if (!this._info && this._w) {
      const p = this._x.rplw_info(this._w);
      if (p) {
        const n = new Float64Array(this._ripple._memory.buffer, p, 1 + 10);
        const count = n[0];
        const v = Array.from(n.subarray(1, 1 + Math.min(count, 10)));
        const [vertices, triangles, frames, rateNum, rateDen, frameRate, levels, relStep,
               blocks, keyframeInterval] = v;
        const tris = this._x.rplw_triangles(this._w);
        const indices = new Uint32Array(this._ripple._memory.buffer, tris, 3 * triangles).slice();
        const levelVertices = Object.freeze(Array.from({ length: levels },
                                                       (_, k) => this._x.rplw_level_vertices(this._w, k)));
        this._info = Object.freeze({ vertices, triangles, frames, frameRate, rateNum, rateDen,
                                     levels, levelVertices, relStep, blocks, keyframeInterval,
                                     indices });
      }
    }
    return this._info;
  }

  /** Appends stream bytes (copied into the WebAssembly heap; the caller keeps its array). */
  push(bytes) {
    this._check();
    if (bytes instanceof ArrayBuffer)
      bytes = new Uint8Array(bytes);
    else if (ArrayBuffer.isView(bytes) && !(bytes instanceof Uint8Array))
      bytes = new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    else if (!(bytes instanceof Uint8Array))
      throw new RippleError(ERR_INVALID_ARG, 'push: a Uint8Array, an ArrayBuffer or a typed array');
    if (this._ended)
      throw new RippleError(ERR_INVALID_ARG, 'push after end()');
    if (bytes.length === 0)
      return;
    const p = this._x.rplw_input(this._w, bytes.length);
    if (!p)
      throw new RippleError(ERR_NOMEM, `out of memory for ${bytes.length} input bytes`);
    this._ripple._bytes().set(bytes, p);
    this._x.rplw_commit(this._w, bytes.length);
  }

  /** Says the input has ended: a stream cut short is then a RPL_ERR_TRUNCATED error. */
  end() {
    this._check();
    this._ended = true;
    this._x.rplw_end(this._w);
  }

  /**
   * Decodes the next frame: a Frame (its arrays alias the decoder's buffers until the next
   * call), or null when more input is needed, or when every frame was delivered (then
   * `done` is true). Throws a RippleError on a bad stream.
   */
  readFrame() {
    this._check();
    if (this.done)
      return null;
    const st = this._x.rplw_next(this._w);
    if (st === OK)
      return this._fill();
    if (st === NEED_INPUT)
      return null;
    if (st === END) {
      this.done = true;
      return null;
    }
    throw this._error(st);
  }

  /**
   * Does now, from the bytes pushed so far, the work the next frame and the one after it
   * would pay for as they are read (rpl_decoder_prepare()): at load time the stream's
   * set-up, its first I-frame and its first window, so that the first frames cost what the
   * others do. true when done, false when the input pushed does not reach that far yet
   * (push more and call it again). Throws a RippleError on a bad stream; the frames decoded
   * are the same with or without it.
   */
  prepare() {
    this._check();
    const st = this._x.rplw_prepare(this._w);
    if (st === OK)
      return true;
    if (st === NEED_INPUT)
      return false;
    throw this._error(st);
  }

  /** The level of detail asked for last (the frames' own: frame.level). */
  get level() {
    return this._level;
  }

  /**
   * Sets the level of detail of the frames read from now on: 0 the full mesh, k the
   * pyramid's level k (a level beyond the stream's coarsest gives the coarsest). Possible on
   * any frame, before the stream too.
   */
  setLevel(level) {
    this._check();
    uint32(level, 'level');
    const st = this._x.rplw_set_level(this._w, level);
    if (st < 0)
      throw this._error(st);
    this._level = level;
  }

  /**
   * Moves to frame `frame`: the next frame read is that one. Returns the stream byte offset
   * the input must resume from (push the stream's bytes from there on). Needs `info`.
   */
  seek(frame) {
    this._check();
    if (!this.info)
      throw new RippleError(ERR_INVALID_ARG, 'seek before the stream\'s header was read (info is null)');
    if (!Number.isInteger(frame) || frame < 0 || frame >= this.info.frames)
      throw new RippleError(ERR_RANGE, `seek: frame ${frame} is not in [0, ${this.info.frames})`);
    const st = this._x.rplw_seek(this._w, frame);
    if (st < 0)
      throw this._error(st);
    this._ended = false;
    this.done = false;
    return this._x.rplw_seek_offset(this._w);
  }

  /**
   * Decodes a whole stream as it arrives: an async iterator over the frames of `source` (a
   * ReadableStream of bytes, such as fetch()'s response.body, a Response, an async or sync
   * iterable of byte chunks, or one Uint8Array). Each frame is valid until the next step.
   */
  async *frames(source) {
    const chunks = byteChunks(source);
    try {
      for (;;) {
        let frame;
        while ((frame = this.readFrame()))
          yield frame;
        if (this.done)
          return;
        const { value, done } = await chunks.next();
        if (done)
          this.end();
        else
          this.push(value);
      }
    } finally {
      await chunks.return?.();
    }
  }

  /** Frees everything the decoder holds in the WebAssembly heap; later calls throw. */
  close() {
    if (this._w) {
      this._x.rplw_destroy(this._w);
      this._w = 0;
      this._frame = null;
    }
  }

  _check() {
    if (!this._w)
      throw new RippleError(ERR_INVALID_ARG, 'the decoder is closed');
  }

  _error(code) {
    const r = this._ripple;
    const message = r._string(this._x.rplw_error_message(this._w)) ||
                    r._string(this._x.rplw_strerror(code));
    const offset = this._x.rplw_error_offset(this._w);
    return new RippleError(code, message, offset >= 0 ? offset : null);
  }

  _fill() {
    const x = this._x, w = this._w;
    const buffer = this._ripple._memory.buffer;
    if (this._buffer !== buffer) { // first frame, or the memory grew: new views
      const n = this.stride * this.info.vertices;
      this._positions = new Float32Array(buffer, x.rplw_positions(w), n);
      this._normals = this.normalOffset === 0 ? new Float32Array(buffer, x.rplw_normals(w), n)
        : this.normalOffset > 0 ? this._positions : null;
      this._numbers = new Uint32Array(buffer, x.rplw_frame(w), 5);
      this._buffer = buffer;
      this._frame = null;
    }
    const n = this._numbers; // ripple_wasm.h, rplw_frame()
    const index = n[0], level = n[1], vertices = n[2], generation = n[3], triangles = n[4];
    let f = this._frame;
    if (!f) {
      f = this._frame = { index, level, vertices: -1, positions: null, normals: null, mesh: null,
                          stride: this.stride, normalOffset: Math.max(this.normalOffset, 0) };
    }
    if (f.vertices !== vertices) { // the level's vertices: the buffers' first ones
      const floats = this.stride * vertices;
      f.vertices = vertices;
      f.positions = this._positions.subarray(0, floats);
      f.normals = this._normals === this._positions ? f.positions
        : this._normals?.subarray(0, floats) ?? null;
    }
    f.index = index;
    f.level = level;
    f.mesh = this._levelMesh(level, generation, vertices, triangles);
    return f;
  }

  // The frame's level mesh: the one kept unless the level, or above level 0 the level's
  // hierarchy (generation), changed; else copied out of the decoder (its arrays are valid
  // only until the next push).
  _levelMesh(level, generation, vertices, triangles) {
    const m = this._mesh;
    if (m && m.level === level && (level === 0 || m.generation === generation))
      return m;
    const buffer = this._ripple._memory.buffer;
    const copy = (p, n) => new Uint32Array(buffer, p, n).slice();
    this._mesh = Object.freeze({
      level, generation, vertices, triangles,
      vertexIds: level ? copy(this._x.rplw_frame_vertex_ids(this._w), vertices) : null,
      indices: level ? copy(this._x.rplw_frame_triangles(this._w), 3 * triangles) : this.info.indices,
    });
    return this._mesh;
  }
}

// The chunks of a byte source as an async iterator of Uint8Array.
function byteChunks(source) {
  if (typeof Response !== 'undefined' && source instanceof Response)
    source = source.body;
  if (source instanceof Uint8Array || source instanceof ArrayBuffer)
    source = [source];
  if (source && typeof source.getReader === 'function') {
    const reader = source.getReader();
    return {
      next: () => reader.read(),
      return: async () => {
        await reader.cancel().catch(() => {});
        reader.releaseLock();
        return { done: true };
      },
    };
  }
  if (source?.[Symbol.asyncIterator])
    return source[Symbol.asyncIterator]();
  if (source?.[Symbol.iterator]) {
    const it = source[Symbol.iterator]();
    return { next: async () => it.next(), return: async () => it.return?.() ?? { done: true } };
  }
  throw new RippleError(ERR_INVALID_ARG,
    'frames: a ReadableStream, a Response, an iterable of Uint8Array or a Uint8Array');
}
