// What the player decodes, without the page: the stream's bytes as they arrive (ByteStore)
// and a decoder fed from them that delivers the frame asked for (Playback), reading forward
// or seeking. Nothing here waits: a frame whose bytes have not arrived yet is null, and the
// caller asks again on its next animation frame.

const PIECE = 1 << 16; // bytes pushed to the decoder at a time

/** The bytes received so far, kept: seeking back reads them again. */
export class ByteStore {
  constructor(total = null) {
    this.chunks = [];
    this.starts = [];
    this.length = 0;
    this.total = total; // the size announced (Content-Length, File.size), or null
    this.complete = false;
    this.error = null;
  }

  append(bytes) {
    if (!bytes.length)
      return;
    this.chunks.push(bytes);
    this.starts.push(this.length);
    this.length += bytes.length;
  }

  /** Up to max bytes from offset `from` (a view: no copy), empty when none has arrived. */
  read(from, max) {
    if (from >= this.length)
      return new Uint8Array(0);
    let lo = 0, hi = this.chunks.length - 1;
    while (lo < hi) { // the chunk holding `from`
      const mid = (lo + hi + 1) >> 1;
      if (this.starts[mid] <= from)
        lo = mid;
      else
        hi = mid - 1;
    }
    const c = this.chunks[lo], at = from - this.starts[lo];
    return c.subarray(at, Math.min(c.length, at + max));
  }
}

/** Reads a ReadableStream of bytes into store until it ends, fails or signal aborts. */
export async function receive(store, stream, signal) {
  const reader = stream.getReader();
  const abort = () => reader.cancel().catch(() => {});
  signal?.addEventListener('abort', abort);
  try {
    for (;;) {
      const { value, done } = await reader.read();
      if (done || signal?.aborted)
        break;
      store.append(value);
    }
    store.complete = !signal?.aborted;
  } catch (e) {
    store.error = e;
  } finally {
    signal?.removeEventListener('abort', abort);
  }
}

/** A decoder over a ByteStore, delivering the frames asked for. */
export class Playback {
  /** onFrame(frame, info): every frame decoded, shown or passed over (views valid only
   * during the call). */
  constructor(ripple, store, { onFrame } = {}) {
    this.decoder = ripple.createDecoder({ normals: true });
    this.store = store;
    this.onFrame = onFrame;
    this.feedAt = 0;   // the next stream byte to push
    this.next = 0;     // the index of the frame the decoder delivers next
    this.ended = false;
    this.decodeMs = 0; // time spent in the decoder for the last frameAt()
    this.decoded = 0;  // frames it decoded
  }

  get info() {
    return this.decoder.info;
  }

  /** The level of detail of the frames decoded from now on (frameAt() of the frame shown
   * decodes it again at that level). */
  setLevel(level) {
    this.decoder.setLevel(level);
  }

  /** Frame `target` (decoding the frames before it, or seeking), or null while its bytes
   * have not arrived. Throws a RippleError on a bad stream, or the network's error. */
  frameAt(target) {
    const t0 = performance.now();
    this.decoded = 0;
    try {
      const info = this.info;
      // forward within reach of the next random-access point, else seek (the decoder then
      // decodes from the start of the target's block, handing out only the target)
      if (info && (target < this.next || target - this.next > Math.max(info.keyframeInterval, 1))) {
        this.feedAt = this.decoder.seek(target);
        this.next = target;
        this.ended = false;
      }
      for (let f; (f = this.pull());) {
        this.decoded++;
        this.onFrame?.(f, this.info);
        if (f.index >= target)
          return f;
      }
      return null;
    } finally {
      this.decodeMs = performance.now() - t0;
    }
  }

  // The next frame from the decoder, pushing the bytes that have arrived; null: waiting.
  pull() {
    for (;;) {
      const f = this.decoder.readFrame();
      if (f) {
        this.next = f.index + 1;
        return f;
      }
      if (this.decoder.done)
        return null;
      const piece = this.store.read(this.feedAt, PIECE);
      if (piece.length) {
        this.decoder.push(piece);
        this.feedAt += piece.length;
        continue;
      }
      if (this.store.error)
        throw this.store.error;
      if (!this.store.complete || this.ended)
        return null;
      this.decoder.end();
      this.ended = true;
    }
  }

  close() {
    this.decoder.close();
  }
}
