/* The WebAssembly module's exports (ripple_wasm.h documents each). Per decoder this layer
 * holds what JavaScript cannot keep in the WASM heap on its own: the input window the page's
 * chunks are copied into, the frame buffers the decoder writes (the JavaScript views alias
 * them: no copy per frame), the stream information and the last frame's numbers (index,
 * level, vertices, its level's mesh) as plain numbers, so that ripple.js never depends on a
 * C struct layout. Parameters always start from
 * rpl_decoder_default_params(): a field added to rpl_decoder_params keeps its default. */
#include <emscripten.h>
#include <malloc.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/decoder.h>

#include "ripple_wasm.h"

/* The stream information ripple.js reads, in this order (append only: ripple.js reads the
 * count first). */
enum {
    INFO_VERTICES, INFO_TRIANGLES, INFO_FRAMES, INFO_RATE_NUM, INFO_RATE_DEN,
    INFO_FRAME_RATE, INFO_LEVELS, INFO_REL_STEP, INFO_BLOCKS, INFO_KEYFRAME_INTERVAL,
    INFO_COUNT
};

/* The last frame's numbers (rplw_frame()), in this order. */
enum { FRAME_INDEX, FRAME_LEVEL, FRAME_VERTICES, FRAME_GENERATION, FRAME_TRIANGLES, FRAME_COUNT };

typedef struct rplw_decoder {
    rpl_decoder *d;
    /* the input window: bytes [in.pos, in.size) of buf are pushed next */
    unsigned char *buf;
    size_t buf_cap;
    rpl_in_buffer in;
    int ended;           /* the caller said the input has ended */
    /* frame layout, chosen at creation: floats per vertex, and where the normals go */
    uint32_t stride;
    int32_t normal_offset; /* < 0: none; 0: a buffer of their own; >= 3: interleaved */
    rpl_frame_out out;   /* xyz NULL until the stream's sizes are known */
    rpl_level_info level; /* the last frame's level mesh: its arrays are the decoder's, valid
                             until the next push (the next rplw_next() or rplw_seek()) */
    uint32_t frame_numbers[FRAME_COUNT];
    rpl_decoder_info info;
    double info_numbers[1 + INFO_COUNT];
    double seek_offset;
} rplw_decoder;

EMSCRIPTEN_KEEPALIVE
rplw_decoder *rplw_create(uint32_t stride, int32_t normal_offset, double max_memory,
                          uint32_t max_vertices, uint32_t max_triangles, uint32_t max_frames,
                          uint32_t max_chunk_size, uint32_t level, int *status)
{
    if (stride < 3 || (normal_offset > 0 && (normal_offset < 3 ||
                                             (uint32_t)normal_offset + 3 > stride)) ||
        !(max_memory >= 0 && max_memory < 18446744073709551616.0)) {
        *status = RPL_ERR_INVALID_ARG;
        return NULL;
    }
    rpl_decoder_params p;
    rpl_decoder_default_params(&p);
    if (max_memory > 0)
        p.max_memory = (uint64_t)max_memory;
    if (max_vertices)
        p.max_vertices = max_vertices;
    if (max_triangles)
        p.max_triangles = max_triangles;
    if (max_frames)
        p.max_frames = max_frames;
    if (max_chunk_size)
        p.max_chunk_size = max_chunk_size;
    p.level = level;
    rplw_decoder *w = calloc(1, sizeof *w);
    if (!w) {
        *status = RPL_ERR_NOMEM;
        return NULL;
    }
    *status = rpl_decoder_create(&w->d, &p);
    if (*status < 0) {
        free(w);
        return NULL;
    }
    w->stride = stride;
    w->normal_offset = normal_offset;
    return w;
}

EMSCRIPTEN_KEEPALIVE
void rplw_destroy(rplw_decoder *w)
{
    if (!w)
        return;
    rpl_decoder_destroy(&w->d);
    free(w->out.xyz);
    if (w->normal_offset == 0)
        free(w->out.normals);
    free(w->buf);
    free(w);
}

EMSCRIPTEN_KEEPALIVE
unsigned char *rplw_input(rplw_decoder *w, size_t n)
{
    size_t left = w->in.size - w->in.pos;
    if (w->in.pos > 0) {
        memmove(w->buf, w->buf + w->in.pos, left);
        w->in.pos = 0;
        w->in.size = left;
    }
    if (n > w->buf_cap - left) {
        if (n > SIZE_MAX / 2 - left)
            return NULL;
        size_t cap = w->buf_cap ? w->buf_cap : 65536;
        while (cap < left + n)
            cap *= 2;
        unsigned char *b = realloc(w->buf, cap);
        if (!b)
            return NULL;
        w->buf = b;
        w->buf_cap = cap;
    }
    w->in.src = w->buf;
    return w->buf + left;
}

EMSCRIPTEN_KEEPALIVE
void rplw_commit(rplw_decoder *w, size_t n)
{
    w->in.size += n;
}

EMSCRIPTEN_KEEPALIVE
void rplw_end(rplw_decoder *w)
{
    w->ended = 1;
}

/* The frame buffers, once the vertex count is known. */
static int alloc_frames(rplw_decoder *w)
{
    if (w->info.vertices > SIZE_MAX / sizeof(float) / w->stride / 2)
        return RPL_ERR_NOMEM;
    size_t bytes = (size_t)w->stride * sizeof(float) * (w->info.vertices ? w->info.vertices : 1);
    w->out.xyz = calloc(1, bytes);
    if (!w->out.xyz)
        return RPL_ERR_NOMEM;
    w->out.xyz_stride = w->out.normal_stride = w->stride * sizeof(float);
    w->out.xyz_capacity = w->out.normal_capacity = bytes;
    if (w->normal_offset == 0) {
        w->out.normals = calloc(1, bytes);
        if (!w->out.normals)
            return RPL_ERR_NOMEM;
    } else if (w->normal_offset > 0) {
        w->out.normals = w->out.xyz + w->normal_offset;
        w->out.normal_capacity = bytes - (size_t)w->normal_offset * sizeof(float);
    }
    return RPL_OK;
}

/* Hands out the waiting frame and takes its level's mesh (before any further push). */
static int read_frame(rplw_decoder *w)
{
    int st = rpl_decoder_read_frame(w->d, &w->out);
    if (st != RPL_OK)
        return st;
    st = rpl_decoder_get_level(w->d, w->out.level, &w->level);
    if (st < 0) /* not reached: the frame was just decoded at that level */
        return st;
    uint32_t *n = w->frame_numbers;
    n[FRAME_INDEX] = w->out.frame;
    n[FRAME_LEVEL] = w->out.level;
    n[FRAME_VERTICES] = w->out.vertices;
    n[FRAME_GENERATION] = w->level.generation;
    n[FRAME_TRIANGLES] = w->level.triangles;
    return RPL_OK;
}

EMSCRIPTEN_KEEPALIVE
int rplw_next(rplw_decoder *w)
{
    for (;;) {
        int st;
        if (!w->out.xyz) {
            st = rpl_decoder_get_info(w->d, &w->info);
            if (st < 0)
                return st;
            if (st == RPL_OK && (st = alloc_frames(w)) < 0)
                return st;
        }
        if (w->out.xyz) {
            /* what input there is first, even while a frame waits: the decoder reads the
             * next window ahead and spreads its decoding over the frames before it (a push
             * with nothing to do returns at once) */
            if (w->in.pos < w->in.size && (st = rpl_decoder_push(w->d, &w->in)) < 0)
                return st;
            st = read_frame(w);
            if (st != RPL_NEED_INPUT)
                return st;
        }
        if (w->in.pos == w->in.size) {
            if (!w->ended)
                return RPL_NEED_INPUT;
            st = rpl_decoder_finish(w->d);
            if (st < 0)
                return st;
            if (!w->out.xyz)
                return RPL_ERR_TRUNCATED; /* not reached: a complete stream has an index */
            return read_frame(w);
        }
        st = rpl_decoder_push(w->d, &w->in);
        if (st < 0)
            return st;
    }
}

EMSCRIPTEN_KEEPALIVE
int rplw_prepare(rplw_decoder *w)
{
    int st = RPL_OK;
    if (w->in.pos < w->in.size)
        st = rpl_decoder_push(w->d, &w->in);
    return st < 0 ? st : rpl_decoder_prepare(w->d);
}

EMSCRIPTEN_KEEPALIVE
const double *rplw_info(rplw_decoder *w)
{
    if (!w->out.xyz)
        return NULL;
    const rpl_decoder_info *i = &w->info;
    double *n = w->info_numbers;
    n[0] = INFO_COUNT;
    n[1 + INFO_VERTICES] = i->vertices;
    n[1 + INFO_TRIANGLES] = i->triangles;
    n[1 + INFO_FRAMES] = i->frames;
    n[1 + INFO_RATE_NUM] = i->rate_num;
    n[1 + INFO_RATE_DEN] = i->rate_den;
    n[1 + INFO_FRAME_RATE] = i->frame_rate;
    n[1 + INFO_LEVELS] = i->levels;
    n[1 + INFO_REL_STEP] = i->rel_step;
    n[1 + INFO_BLOCKS] = i->blocks;
    n[1 + INFO_KEYFRAME_INTERVAL] = i->keyframe_interval;
    return n;
}

EMSCRIPTEN_KEEPALIVE
const uint32_t *rplw_triangles(rplw_decoder *w)
{
    return w->info.tris;
}

EMSCRIPTEN_KEEPALIVE
float *rplw_positions(rplw_decoder *w)
{
    return w->out.xyz;
}

EMSCRIPTEN_KEEPALIVE
float *rplw_normals(rplw_decoder *w)
{
    return w->out.normals;
}

EMSCRIPTEN_KEEPALIVE
const uint32_t *rplw_frame(rplw_decoder *w)
{
    return w->frame_numbers;
}

EMSCRIPTEN_KEEPALIVE
const uint32_t *rplw_frame_vertex_ids(rplw_decoder *w)
{
    return w->level.vids;
}

EMSCRIPTEN_KEEPALIVE
const uint32_t *rplw_frame_triangles(rplw_decoder *w)
{
    return w->level.tris;
}

EMSCRIPTEN_KEEPALIVE
double rplw_level_vertices(rplw_decoder *w, uint32_t level)
{
    rpl_level_info li;
    return rpl_decoder_get_level(w->d, level, &li) == RPL_OK ? li.vertices : -1;
}

EMSCRIPTEN_KEEPALIVE
int rplw_set_level(rplw_decoder *w, uint32_t level)
{
    return rpl_decoder_set_level(w->d, level);
}

EMSCRIPTEN_KEEPALIVE
int rplw_seek(rplw_decoder *w, uint32_t frame)
{
    uint64_t at = 0;
    int st = rpl_decoder_seek(w->d, frame, &at);
    if (st == RPL_OK) {
        w->in.pos = w->in.size = 0;
        w->ended = 0;
        w->seek_offset = (double)at;
    }
    return st;
}

EMSCRIPTEN_KEEPALIVE
double rplw_seek_offset(rplw_decoder *w)
{
    return w->seek_offset;
}

EMSCRIPTEN_KEEPALIVE
double rplw_error_offset(rplw_decoder *w)
{
    return (double)rpl_decoder_error_offset(w->d);
}

EMSCRIPTEN_KEEPALIVE
const char *rplw_error_message(rplw_decoder *w)
{
    return rpl_decoder_error_message(w->d);
}

EMSCRIPTEN_KEEPALIVE
const char *rplw_strerror(int code)
{
    return rpl_strerror(code);
}

EMSCRIPTEN_KEEPALIVE
const char *rplw_version(void)
{
    return rpl_version_string();
}

EMSCRIPTEN_KEEPALIVE
double rplw_heap_used(void)
{
    return (double)mallinfo().uordblks;
}

EMSCRIPTEN_KEEPALIVE
void *rplw_alloc(size_t n)
{
    return malloc(n);
}

EMSCRIPTEN_KEEPALIVE
void rplw_free(void *p)
{
    free(p);
}
