/* The .rpl container writer (container_write.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/bytes.h"
#include "common/crc32c.h"
#include "encode/container_write.h"

enum { W_EMPTY, W_HEADER, W_CHUNK, W_ENDED };

void rpl_container_writer_init(rpl_container_writer *w)
{
    if (w)
        memset(w, 0, sizeof *w);
}

void rpl_container_writer_free(rpl_container_writer *w)
{
    if (!w)
        return;
    free(w->data);
    memset(w, 0, sizeof *w);
}

uint8_t *rpl_container_writer_take(rpl_container_writer *w, size_t *size)
{
    if (!w || !size)
        return NULL;
    uint8_t *d = NULL;
    *size = 0;
    if (w->status == 0 && w->state == W_ENDED) {
        d = w->data;
        *size = w->size;
        w->data = NULL;
    }
    rpl_container_writer_free(w);
    return d;
}

static int werr(rpl_container_writer *w, int code)
{
    w->status = code;
    return code;
}

/* Room for n more bytes (doubling: amortised O(1) per byte). */
static int reserve(rpl_container_writer *w, size_t n)
{
    if (n <= w->cap - w->size)
        return RPL_OK;
    if (n > SIZE_MAX / 2 - w->size)
        return werr(w, RPL_ERR_NOMEM);
    size_t cap = w->cap ? w->cap : 256;
    while (cap - w->size < n)
        cap *= 2;
    uint8_t *d = realloc(w->data, cap);
    if (!d)
        return werr(w, RPL_ERR_NOMEM);
    w->data = d;
    w->cap = cap;
    return RPL_OK;
}

static void put(rpl_container_writer *w, const void *p, size_t n)
{
    if (n)
        memcpy(w->data + w->size, p, n);
    w->size += n;
}

static void put_le(rpl_container_writer *w, uint64_t v, int bytes)
{
    for (int i = 0; i < bytes; i++)
        w->data[w->size++] = (uint8_t)(v >> (8 * i));
}


static void put_f64(rpl_container_writer *w, double d)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    put_le(w, u, 8);
}

int rpl_container_write_header(rpl_container_writer *w, const rpl_stream_header *h)
{
    if (!w || !h)
        return RPL_ERR_INVALID_ARG;
    if (w->status < 0)
        return w->status;
    int ok = w->state == W_EMPTY && !(h->required_features & ~RPL_REQUIRED_FEATURES_KNOWN) &&
             h->coder_params_size <= RPL_CODER_PARAMS_MAX &&
             (h->coder_params || !h->coder_params_size) &&
             (h->rate_num == 0) == (h->rate_den == 0) && isfinite(h->scale) && h->scale > 0;
    for (int i = 0; i < 3; i++)
        ok = ok && isfinite(h->offset[i]);
    if (!ok)
        return werr(w, RPL_ERR_INVALID_ARG);
    if (h->sizes_levels > RPL_HIER_MAX_LEVELS)
        return werr(w, RPL_ERR_INVALID_ARG);
    /* 1.2 when the encoder announces sizes, else 1.1 */
    const size_t sizes = h->sizes_levels ? RPL_SIZES_BYTES(h->sizes_levels) : 0;
    size_t hs = RPL_HEADER_MIN_SIZE + (size_t)h->coder_params_size + RPL_HEADER_EXT_1_1 + sizes;
    if (hs > UINT16_MAX)
        return werr(w, RPL_ERR_INVALID_ARG);
    if (reserve(w, hs) < 0)
        return w->status;
    static const uint8_t magic[RPL_MAGIC_SIZE] = {0x89, 'R', 'P', 'L', '\r', '\n', 0x1a, '\n'};
    size_t start = w->size;
    put(w, magic, sizeof magic);
    put_le(w, RPL_FORMAT_MAJOR, 1);
    put_le(w, sizes ? RPL_FORMAT_MINOR : 1, 1);
    put_le(w, hs, 2);
    put_le(w, h->required_features, 4);
    put_le(w, h->optional_features, 4);
    put_le(w, h->vertices, 4);
    put_le(w, h->triangles, 4);
    put_le(w, h->frames, 4);
    put_le(w, h->rate_num, 4);
    put_le(w, h->rate_den, 4);
    for (int i = 0; i < 3; i++)
        put_f64(w, h->offset[i]);
    put_f64(w, h->scale);
    put_le(w, h->coder_params_size, 2);
    put(w, h->coder_params, h->coder_params_size);
    put_le(w, 0, 4); /* largest_chunk: rpl_container_write_end() writes it */
    if (sizes) { /* the announcement: its level count, the counts patched at the end */
        put_le(w, h->sizes_levels, 4);
        for (size_t i = 4; i < sizes; i++)
            put_le(w, 0, 1);
    }
    put_le(w, rpl_crc32c(0, w->data + start, hs - 4), 4);
    w->state = W_HEADER;
    return RPL_OK;
}

/* END only through rpl_container_write_end(), so that nothing can follow it. */
static int begin(rpl_container_writer *w, const char *tag, int end)
{
    if (!w)
        return RPL_ERR_INVALID_ARG;
    if (w->status < 0)
        return w->status;
    if (w->state != W_HEADER || !tag || strlen(tag) != 4 ||
        !rpl_container_tag_valid((const uint8_t *)tag) || (strcmp(tag, "END ") == 0) != end)
        return werr(w, RPL_ERR_INVALID_ARG);
    if (reserve(w, 8) < 0)
        return w->status;
    w->chunk_start = w->size;
    put(w, tag, 4);
    put_le(w, 0, 4); /* the length, filled in by rpl_container_chunk_end() */
    w->state = W_CHUNK;
    return RPL_OK;
}

int rpl_container_chunk_begin(rpl_container_writer *w, const char *tag)
{
    return begin(w, tag, 0);
}

int rpl_container_chunk_append(rpl_container_writer *w, const void *data, size_t size)
{
    if (!w)
        return RPL_ERR_INVALID_ARG;
    if (w->status < 0)
        return w->status;
    if (w->state != W_CHUNK || (!data && size))
        return werr(w, RPL_ERR_INVALID_ARG);
    /* Invariant: the open chunk's payload so far is size - chunk_start - 8 <= UINT32_MAX. */
    if (size > UINT32_MAX - (w->size - w->chunk_start - 8))
        return werr(w, RPL_ERR_INVALID_ARG);
    if (reserve(w, size) < 0)
        return w->status;
    put(w, data, size);
    return RPL_OK;
}

int rpl_container_chunk_end(rpl_container_writer *w)
{
    if (!w)
        return RPL_ERR_INVALID_ARG;
    if (w->status < 0)
        return w->status;
    if (w->state != W_CHUNK)
        return werr(w, RPL_ERR_INVALID_ARG);
    if (reserve(w, 4) < 0)
        return w->status;
    uint8_t *c = w->data + w->chunk_start;
    size_t len = w->size - w->chunk_start - 8;
    rpl_store_le32(c + 4, (uint32_t)len);
    put_le(w, rpl_crc32c(0, c, len + 8), 4);
    if (len > w->largest)
        w->largest = (uint32_t)len;
    w->state = W_HEADER;
    return RPL_OK;
}

int rpl_container_write_chunk(rpl_container_writer *w, const char *tag, const void *payload,
                              size_t size)
{
    int st = rpl_container_chunk_begin(w, tag);
    if (st == 0)
        st = rpl_container_chunk_append(w, payload, size);
    if (st == 0)
        st = rpl_container_chunk_end(w);
    return st;
}

/* The header's header_size and coder_size (the header was written whole). */
static size_t header_size(const rpl_container_writer *w)
{
    return (size_t)w->data[10] | (size_t)w->data[11] << 8;
}

static size_t coder_size(const rpl_container_writer *w)
{
    return (size_t)w->data[RPL_HEADER_FIXED_SIZE - 2] |
           (size_t)w->data[RPL_HEADER_FIXED_SIZE - 1] << 8;
}

int rpl_container_write_end(rpl_container_writer *w)
{
    int st = begin(w, "END ", 1);
    if (st == 0)
        st = rpl_container_chunk_end(w);
    if (st < 0)
        return st;
    /* every chunk is written: the largest goes into the header (format 1.1), which a
     * reader sizes its input buffer by */
    uint8_t *h = w->data;
    const size_t hs = header_size(w);
    rpl_store_le32(h + RPL_HEADER_FIXED_SIZE + coder_size(w), w->largest);
    rpl_store_le32(h + hs - 4, rpl_crc32c(0, h, hs - 4));
    w->state = W_ENDED;
    return RPL_OK;
}

int rpl_container_patch_chunk(rpl_container_writer *w, size_t offset, const void *payload,
                              size_t size)
{
    if (!w)
        return RPL_ERR_INVALID_ARG;
    if (w->status < 0)
        return w->status;
    /* only complete chunks: not the open one, and within what was written */
    size_t limit = w->state == W_CHUNK ? w->chunk_start : w->size;
    if (offset > limit || limit - offset < 12 || (!payload && size))
        return RPL_ERR_INVALID_ARG;
    uint8_t *c = w->data + offset;
    uint32_t len = (uint32_t)c[4] | (uint32_t)c[5] << 8 | (uint32_t)c[6] << 16 |
                   (uint32_t)c[7] << 24;
    if (len != size || limit - offset - 12 < size)
        return RPL_ERR_INVALID_ARG;
    if (size)
        memcpy(c + 8, payload, size);
    rpl_store_le32(c + 8 + size, rpl_crc32c(0, c, size + 8));
    return RPL_OK;
}

int rpl_container_insert_chunk(rpl_container_writer *w, size_t offset, const char *tag,
                               const void *payload, size_t size)
{
    if (!w)
        return RPL_ERR_INVALID_ARG;
    if (w->status < 0)
        return w->status;
    if (w->state != W_HEADER || offset > w->size)
        return RPL_ERR_INVALID_ARG;
    const size_t before = w->size;
    int st = rpl_container_write_chunk(w, tag, payload, size);
    if (st < 0)
        return st;
    const size_t n = w->size - before; /* the new chunk, now at the end */
    uint8_t *tmp = malloc(n);
    if (!tmp)
        return werr(w, RPL_ERR_NOMEM);
    memcpy(tmp, w->data + before, n);
    memmove(w->data + offset + n, w->data + offset, before - offset);
    memcpy(w->data + offset, tmp, n);
    free(tmp);
    return RPL_OK;
}

int rpl_container_patch_header_coder(rpl_container_writer *w, const void *coder, size_t size)
{
    if (!w || (!coder && size))
        return RPL_ERR_INVALID_ARG;
    if (w->status < 0)
        return w->status;
    if (w->state == W_EMPTY || w->size < RPL_HEADER_MIN_SIZE)
        return RPL_ERR_INVALID_ARG;
    uint8_t *h = w->data;
    const size_t hs = header_size(w);
    if (coder_size(w) != size || hs < RPL_HEADER_MIN_SIZE + size + RPL_HEADER_EXT_1_1 ||
        w->size < hs)
        return RPL_ERR_INVALID_ARG;
    if (size)
        memcpy(h + RPL_HEADER_FIXED_SIZE, coder, size);
    rpl_store_le32(h + hs - 4, rpl_crc32c(0, h, hs - 4));
    return RPL_OK;
}

int rpl_container_patch_header_sizes(rpl_container_writer *w, const rpl_sizes *s)
{
    if (!w || !s)
        return RPL_ERR_INVALID_ARG;
    if (w->status < 0)
        return w->status;
    if (w->state == W_EMPTY || w->size < RPL_HEADER_MIN_SIZE || w->data[9] < 2)
        return RPL_ERR_INVALID_ARG;
    uint8_t *h = w->data;
    const size_t hs = header_size(w), at = RPL_HEADER_SIZES_AT(coder_size(w));
    if (w->size < hs || at + 4 > hs || rpl_load_le32(h + at) != s->nlevels ||
        at + RPL_SIZES_BYTES(s->nlevels) + 4 != hs)
        return RPL_ERR_INVALID_ARG;
    rpl_sizes_write(s, h + at);
    rpl_store_le32(h + hs - 4, rpl_crc32c(0, h, hs - 4));
    return RPL_OK;
}
