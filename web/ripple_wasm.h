/* The WebAssembly module's exports (web/ripple_wasm.c), what web/ripple.js calls: a thin
 * layer over the public decoder API (include/ripple/decoder.h). Not a public C API: it exists
 * only inside ripple.wasm.
 *
 * Ownership: rplw_create() allocates one rplw_decoder; everything it points to is freed by
 * rplw_destroy(). Errors are the decoder's (sticky, with its byte offset and message); the
 * layer's own failures are RPL_ERR_NOMEM and RPL_ERR_INVALID_ARG. Single-threaded, as the
 * decoder. Numbers that may exceed 32 bits cross as doubles (JavaScript's number). */
#ifndef RIPPLE_WASM_H
#define RIPPLE_WASM_H

#include <stddef.h>
#include <stdint.h>

typedef struct rplw_decoder rplw_decoder;

/* Creates a decoder whose frames hold `stride` floats per vertex (>= 3); normal_offset < 0:
 * no normals, 0: normals in a separate buffer of the same stride, k >= 3: normals at float
 * k of each vertex of the position buffer (k + 3 <= stride). A zero limit keeps the default
 * of rpl_decoder_default_params(); max_memory is in bytes (a double: JavaScript's number).
 * level: the level of detail frames are decoded at (rpl_decoder_params.level).
 * Returns NULL on a bad layout or limit, or out of memory; *status says which. */
rplw_decoder *rplw_create(uint32_t stride, int32_t normal_offset, double max_memory,
                          uint32_t max_vertices, uint32_t max_triangles, uint32_t max_frames,
                          uint32_t max_chunk_size, uint32_t level, int *status);

/* Frees w and everything it owns; NULL is ignored. */
void rplw_destroy(rplw_decoder *w);

/* Makes room for n more input bytes after the ones not yet consumed and returns where the
 * caller writes them (then rplw_commit(w, n)); NULL out of memory. May grow the WASM
 * memory: views of it made before the call are stale. */
unsigned char *rplw_input(rplw_decoder *w, size_t n);

/* The n bytes written at rplw_input()'s pointer are part of the stream. */
void rplw_commit(rplw_decoder *w, size_t n);

/* The input has ended: once the window is used up, a stream without its END is
 * RPL_ERR_TRUNCATED. */
void rplw_end(rplw_decoder *w);

/* Decodes the next frame into the frame buffers, pushing buffered input as needed.
 * @return RPL_OK (a frame: rplw_frame(), rplw_positions()); RPL_NEED_INPUT (the
 *         window is used up: rplw_input() more, or rplw_end()); RPL_END (every frame was
 *         delivered); a negative code (the decoder's sticky error, or RPL_ERR_NOMEM). */
int rplw_next(rplw_decoder *w);

/* rpl_decoder_prepare() after pushing the buffered input: RPL_OK when the next frames are
 * normal frames (the stream's set-up, its first I-frame and the window after it done);
 * RPL_NEED_INPUT (the input pushed does not reach that far: rplw_input() more); the
 * sticky error. */
int rplw_prepare(rplw_decoder *w);

/* [count, vertices, triangles, frames, rate_num, rate_den, frame_rate, levels, rel_step,
 * blocks, keyframe_interval], or NULL while the stream's header chunks have not arrived. */
const double *rplw_info(rplw_decoder *w);

/* The 3 * triangles vertex indices (owned by the decoder), once rplw_info() is not NULL. */
const uint32_t *rplw_triangles(rplw_decoder *w);

/* The frame buffers (stable from the first rplw_info() on, sized for the full mesh: a frame
 * at a coarser level fills their first rplw_frame()[2] vertices). */
float *rplw_positions(rplw_decoder *w);

float *rplw_normals(rplw_decoder *w);

/* The last frame's [index, level, vertices, generation, triangles] (rpl_frame_out,
 * rpl_level_info: the level it was decoded at, its vertex count, the level's hierarchy
 * generation and triangle count), at an address stable for w's life. */
const uint32_t *rplw_frame(rplw_decoder *w);

/* The last frame's level mesh (rpl_decoder_get_level()): the stream vertex id of each of its
 * vertices (NULL at level 0: the identity) and 3 * triangles indices into them. Owned by the
 * decoder, valid until the next rplw_next() or rplw_seek(). */
const uint32_t *rplw_frame_vertex_ids(rplw_decoder *w);

const uint32_t *rplw_frame_triangles(rplw_decoder *w);

/* The vertex count of level `level` (the same in every block), or -1 before the stream's
 * index, for a level >= levels or after an error. */
double rplw_level_vertices(rplw_decoder *w, uint32_t level);

/* rpl_decoder_set_level(): the level of the frames rplw_next() decodes from now on (a level
 * beyond the coarsest gives the coarsest). RPL_OK or the sticky error. */
int rplw_set_level(rplw_decoder *w, uint32_t level);

/* rpl_decoder_seek(): drops the buffered input; the caller pushes the stream from
 * rplw_seek_offset() on. Same returns. */
int rplw_seek(rplw_decoder *w, uint32_t frame);

double rplw_seek_offset(rplw_decoder *w);

/* The sticky error's stream byte (-1 without one) and message ("" without one). */
double rplw_error_offset(rplw_decoder *w);

const char *rplw_error_message(rplw_decoder *w);

/* rpl_strerror(), for errors without a decoder (creation). */
const char *rplw_strerror(int code);

const char *rplw_version(void);

/* Bytes of the WASM heap in use (malloc's count): the leak tests compare it to a baseline. */
double rplw_heap_used(void);

/* Scratch for the caller's small arguments (rplw_create()'s status). */
void *rplw_alloc(size_t n);

void rplw_free(void *p);

#endif /* RIPPLE_WASM_H */
