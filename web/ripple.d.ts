// Types of ripple-decoder (ripple.js): ripple's streaming .rpl decoder in WebAssembly.

/** Where ripple.wasm comes from: a URL or path, a fetch() Response, its bytes, or a compiled
 * module (or a promise of one of these). Default: the ripple.wasm beside ripple.js. */
export type WasmSource = string | URL | Response | BufferSource | WebAssembly.Module;

export interface LoadOptions {
  wasm?: WasmSource | Promise<WasmSource>;
}

/** Loads and instantiates ripple.wasm: one heap, any number of decoders. */
export function loadRipple(options?: LoadOptions): Promise<Ripple>;

/** The C status codes (include/ripple/common.h; pinned: never renumbered). */
export type RippleCodeName =
  | 'RPL_ERR_INVALID_ARG' | 'RPL_ERR_NOMEM' | 'RPL_ERR_IO' | 'RPL_ERR_FORMAT'
  | 'RPL_ERR_TRUNCATED' | 'RPL_ERR_LIMIT' | 'RPL_ERR_MISMATCH' | 'RPL_ERR_NONFINITE'
  | 'RPL_ERR_RANGE' | 'RPL_ERR_EXISTS' | 'RPL_ERR_UNSUPPORTED' | 'RPL_ERR_EMPTY'
  | 'RPL_ERR_UNKNOWN';

/** A decoder error. A stream error is sticky: every later call on the decoder throws it again. */
export class RippleError extends Error {
  readonly name: 'RippleError';
  /** The C code: -4 RPL_ERR_FORMAT (malformed: bad checksum, chunk, payload), -5
   * RPL_ERR_TRUNCATED (the input ended early), -6 RPL_ERR_LIMIT (a count or the memory
   * estimate over a limit), -11 RPL_ERR_UNSUPPORTED (a newer format), -2 RPL_ERR_NOMEM,
   * -1 RPL_ERR_INVALID_ARG (misuse: bad options, a closed decoder), -9 RPL_ERR_RANGE
   * (seek past the end). */
  readonly code: number;
  readonly codeName: RippleCodeName;
  /** The stream byte the error is about, or null (misuse, out of memory). */
  readonly offset: number | null;
  /** The decoder's message, "byte N: ..." for stream errors. */
  readonly message: string;
}

export class Ripple {
  /** The C library's version ("MAJOR.MINOR.PATCH"), the package's version. */
  readonly version: string;
  /** Bytes in use in the WebAssembly heap (malloc's count): diagnostics and leak checks. */
  heapUsed(): number;
  /** Creates a decoder. Throws a RippleError (RPL_ERR_INVALID_ARG) on bad options. */
  createDecoder(options?: DecoderOptions): Decoder;
}

export interface DecoderOptions {
  /** Floats per vertex in the position array (>= 3; default 3, or 6 with interleaved
   * normals): x, y, z first, the rest left as they are. */
  stride?: number;
  /** false (default): none; true: unit area-weighted vertex normals in an array of their
   * own (same stride); 'interleaved': in the position array at float `normalOffset`. */
  normals?: boolean | 'interleaved';
  /** Where the interleaved normals start in each vertex (>= 3, <= stride - 3; default 3). */
  normalOffset?: number;
  /** Caps for untrusted streams; 0 or absent keeps the C library's default
   * (rpl_decoder_default_params). A stream over a cap is a RPL_ERR_LIMIT error raised when
   * its header arrives, before anything is allocated for it. */
  maxMemory?: number;
  maxVertices?: number;
  maxTriangles?: number;
  maxFrames?: number;
  /** Largest chunk accepted (default 16 MiB), and the input buffer of a format-1.0 stream,
   * whose header does not announce its largest chunk. */
  maxChunkSize?: number;
  /** The level of detail frames are decoded at (default 0: the full mesh; k: the pyramid's
   * level k, `info.levelVertices[k]` vertices; a level beyond the stream's coarsest gives the
   * coarsest). `Decoder.setLevel()` changes it on any frame. */
  level?: number;
}

/** What the stream holds, known once its header chunks (MESH, HIER, INDX) were pushed. */
export interface StreamInfo {
  readonly vertices: number;
  readonly triangles: number;
  /** Frames the stream announces (and holds, when complete). */
  readonly frames: number;
  /** Frames per second (rateNum / rateDen), 0 when the stream does not say. */
  readonly frameRate: number;
  readonly rateNum: number;
  readonly rateDen: number;
  /** Pyramid levels of the hierarchy (the full mesh included): the levels of detail a
   * decoder can decode at (`level` option, `Decoder.setLevel()`), 0 to levels - 1. */
  readonly levels: number;
  /** The vertex count of each level (levels entries; [0] = vertices), the same in every
   * block. */
  readonly levelVertices: readonly number[];
  /** The encoder's quantisation step relative to the bounding-box diagonal. */
  readonly relStep: number;
  /** Random-access points (seek targets are decoded from the start of their block). */
  readonly blocks: number;
  /** The encoder's block length in frames; 0: one block. */
  readonly keyframeInterval: number;
  /** 3 * triangles vertex indices, counter-clockwise (a copy: yours to keep). */
  readonly indices: Uint32Array;
}

/** The mesh of a pyramid level: a frame decoded at level k > 0 holds only the level's
 * vertices (a subset of the full mesh's, in this order), and its triangles join them. A
 * level-k frame's positions are bit for bit those the full decode gives these vertices. Its
 * arrays are copies (yours to keep, never written again); a decoder hands out the same
 * object until the frames' level changes or, above level 0, a block changes the level's
 * hierarchy (streams with a time-varying hierarchy): compare frame.mesh with the last one
 * to know when to rebuild an index buffer. */
export interface LevelMesh {
  readonly level: number;
  /** The hierarchy's generation when the mesh was taken (it changes when a block brings a
   * new hierarchy; level 0's mesh stays the input's whatever it is). */
  readonly generation: number;
  readonly vertices: number;
  readonly triangles: number;
  /** The full-mesh vertex index of each of the level's vertices, increasing (positions of
   * vertex vertexIds[i] of a full frame = positions of vertex i of this level's frame), or
   * null at level 0 (the identity). */
  readonly vertexIds: Uint32Array | null;
  /** 3 * triangles indices into the level's vertices, counter-clockwise (level 0: the same
   * array as info.indices). */
  readonly indices: Uint32Array;
}

/** A decoded frame. Its arrays are views of the decoder's buffers in the WebAssembly heap,
 * written in place (no copy per frame): valid until the next call on the decoder. Copy
 * them (positions.slice(), or attribute.array.set(positions)) to keep them. The Frame
 * object itself is reused from frame to frame. */
export interface Frame {
  /** The frame's index in the stream. */
  index: number;
  /** The level of detail it was decoded at (0: the full mesh). */
  readonly level: number;
  /** Its vertex count: the level's (info.levelVertices[level]). */
  readonly vertices: number;
  /** The level's vertex ids and triangles. */
  readonly mesh: LevelMesh;
  /** stride floats per vertex (`vertices` of them), x y z first. */
  readonly positions: Float32Array;
  /** The normals: their own array (normals: true), the position array itself
   * (normals: 'interleaved': at normalOffset), or null. */
  readonly normals: Float32Array | null;
  readonly stride: number;
  /** Where each vertex's normal starts in `normals` (0 for their own array). */
  readonly normalOffset: number;
}

/** Bytes as they arrive: fetch()'s response.body, a Response, an (async) iterable of
 * chunks, or the whole stream. */
export type ByteSource =
  | ReadableStream<Uint8Array> | Response | AsyncIterable<Uint8Array> | Iterable<Uint8Array>
  | Uint8Array | ArrayBuffer;

/** A streaming decoder. One caller at a time; decoders are independent. */
export class Decoder {
  readonly stride: number;
  /** < 0: no normals; 0: normals in their own array; >= 3: interleaved at that float. */
  readonly normalOffset: number;
  /** True once every frame was delivered (and the stream's END read). */
  readonly done: boolean;
  /** The stream's description, or null until its header chunks were pushed. */
  readonly info: StreamInfo | null;
  /** The level of detail asked for last (the option, or setLevel()); frame.level says the
   * level a frame has. */
  readonly level: number;
  /** Sets the level of detail of the frames read from now on (those not decoded yet): 0 the
   * full mesh, k the pyramid's level k, beyond the coarsest the coarsest. Possible on any
   * frame; the decoder keeps its temporal state exact whatever the level, and a coarser
   * level decodes faster. Throws RPL_ERR_INVALID_ARG unless an integer in [0, 2^32). */
  setLevel(level: number): void;
  /** Appends stream bytes: any split works. They are copied into the WebAssembly heap. */
  push(bytes: Uint8Array | ArrayBuffer | ArrayBufferView): void;
  /** The input has ended (a stream cut short then throws RPL_ERR_TRUNCATED). */
  end(): void;
  /** The next frame; null when more input is needed, or when done. Throws RippleError. */
  readFrame(): Frame | null;
  /** Does now, from the bytes pushed so far, the work of the stream's start (its set-up,
   * first I-frame and first window: rpl_decoder_prepare()), so that the first frames cost
   * what the others do: true when done, false when more input is needed. Throws
   * RippleError. */
  prepare(): boolean;
  /** Positions the decoder on frame `frame` (needs info): returns the stream byte offset
   * from which to push the input again; the next frame read is `frame`. */
  seek(frame: number): number;
  /** Decodes `source` as it arrives, yielding each frame (valid until the next step).
   * Throws (rejects) with a RippleError on a bad stream; breaking out cancels the source. */
  frames(source: ByteSource): AsyncGenerator<Frame, void, undefined>;
  /** Frees the decoder's WebAssembly memory. Later calls throw; close() again is a no-op. */
  close(): void;
}
