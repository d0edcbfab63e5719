/* Decoding .rpl streams for the CLI, on the public decoder API; see stream_read.h. */
#include "stream_read.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int cli_io_fail(rpl_diag *d, const char *path, const char *what, int err)
{
    rpl_diag_clear(d);
    d->code = RPL_ERR_IO;
    snprintf(d->message, sizeof d->message, "%s: %s%s%s", path, what, err ? ": " : "",
             err ? strerror(err) : "");
    return RPL_ERR_IO;
}

int cli_stream_open(const char *path, int *out, rpl_diag *d)
{
    *out = -1;
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return cli_io_fail(d, path, "cannot open", errno);
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        return cli_io_fail(d, path, "cannot stat", e);
    }
    if (S_ISDIR(st.st_mode)) {
        close(fd);
        return cli_io_fail(d, path, "is a directory, not a .rpl stream", 0);
    }
    *out = fd;
    return RPL_OK;
}

ssize_t cli_read_some(int fd, void *buf, size_t cap)
{
    for (;;) {
        ssize_t n = read(fd, buf, cap);
        if (n >= 0 || errno != EINTR)
            return n;
    }
}

/* The decoder's sticky error as the message: "path: byte N: what (status)". */
static int stream_fail(rpl_diag *d, const char *path, const rpl_decoder *dec, int st)
{
    rpl_diag_clear(d);
    d->code = st;
    d->byte = rpl_decoder_error_offset(dec);
    snprintf(d->message, sizeof d->message, "%s: %s (%s)", path, rpl_decoder_error_message(dec),
             rpl_strerror(st));
    return st;
}

static int format_fail(rpl_diag *d, const char *path, const char *what)
{
    rpl_diag_clear(d);
    d->code = RPL_ERR_FORMAT;
    snprintf(d->message, sizeof d->message, "%s: %s", path, what);
    return RPL_ERR_FORMAT;
}

/* One step of feeding dec: refills *ib from fd (buf, CLI_READ_CHUNK bytes; fd < 0: a stream
 * in memory, all of it in *ib from the start) when it is used up, then pushes it. RPL_OK: the
 * decoder took input; RPL_END: the input ended and rpl_decoder_finish() found the stream
 * complete; RPL_ERR_IO: a read error (errno); another negative code: the decoder's sticky
 * error. */
static int feed(rpl_decoder *dec, int fd, uint8_t *buf, rpl_in_buffer *ib)
{
    if (ib->pos == ib->size) {
        ssize_t n = fd < 0 ? 0 : cli_read_some(fd, buf, CLI_READ_CHUNK);
        if (n < 0)
            return RPL_ERR_IO;
        if (n == 0) {
            int st = rpl_decoder_finish(dec);
            return st == RPL_OK ? RPL_END : st;
        }
        ib->src = buf;
        ib->size = (size_t)n;
        ib->pos = 0;
    }
    int st = rpl_decoder_push(dec, ib);
    return st < 0 ? st : RPL_OK; /* RPL_OK or RPL_NEED_INPUT: decode again */
}

typedef struct decode_run {
    const char *path;
    int fd;                /* -1: the stream is in memory (ib holds all of it) */
    uint64_t mem_size;     /* its size then */
    rpl_decoder *dec;
    uint8_t *buf;
    float *xyz;
    float *mapped;         /* a frame in the input's vertex order (cb->input_order, ids) */
    size_t cap;
    rpl_in_buffer ib;
    rpl_decoder_info info;
    uint32_t first, count; /* the frames to deliver, once info is known */
    int whole;             /* every frame: the decoder reads the file to its end */
    cli_stream_check check_rest; /* else: what checks the rest of the file */
} decode_run;

/* Once the stream's sizes are known: the frame buffer, the range, the seek. */
static int start(decode_run *r, const cli_decode_cb *cb, rpl_diag *d)
{
    const rpl_decoder_info *in = &r->info;
    if (in->frames == 0 || in->vertices == 0)
        return format_fail(d, r->path, "the stream announces no frames or no vertices");
    /* every frame takes RPL_FRAME_MIN_BYTES or more: a file too small for the frames it
     * announces is refused before the callbacks size anything by that count (an OBJ
     * sequence's frame files, edit's frames) */
    struct stat fs;
    int sized = r->fd < 0 || (fstat(r->fd, &fs) == 0 && S_ISREG(fs.st_mode));
    const long long size = r->fd < 0 ? (long long)r->mem_size : sized ? (long long)fs.st_size : 0;
    if (sized && (uint64_t)in->frames * RPL_FRAME_MIN_BYTES > (uint64_t)size) {
        rpl_diag_clear(d);
        d->code = RPL_ERR_TRUNCATED;
        d->byte = size;
        snprintf(d->message, sizeof d->message, "%s: byte %lld: the stream announces %u frames, "
                 "but its %lld bytes hold at most %lld (a frame is a chunk of 12 bytes or more)",
                 r->path, size, in->frames, size, size / RPL_FRAME_MIN_BYTES);
        return RPL_ERR_TRUNCATED;
    }
    if (r->first >= in->frames) {
        rpl_diag_clear(d);
        d->code = RPL_ERR_RANGE;
        snprintf(d->message, sizeof d->message, "%s: --first %u, but the stream has %u frames",
                 r->path, r->first, in->frames);
        return RPL_ERR_RANGE;
    }
    if (r->count > in->frames - r->first)
        r->count = in->frames - r->first;
    r->whole = r->first == 0 && r->count == in->frames;
    if (!r->whole && !r->check_rest) {
        rpl_diag_clear(d);
        d->code = RPL_ERR_INVALID_ARG;
        snprintf(d->message, sizeof d->message, "%s: frames %u..%u of %u: a partial decode "
                 "needs a check of the rest of the stream", r->path, r->first,
                 r->first + r->count - 1, in->frames);
        return RPL_ERR_INVALID_ARG;
    }
    r->cap = sizeof(float) * 3 * (size_t)in->vertices;
    r->xyz = malloc(r->cap);
    if (cb && cb->input_order && in->vertex_ids)
        r->mapped = malloc(r->cap);
    if (!r->xyz || (cb && cb->input_order && in->vertex_ids && !r->mapped)) {
        rpl_diag_clear(d);
        d->code = RPL_ERR_NOMEM;
        snprintf(d->message, sizeof d->message, "%s: out of memory for a frame of %u vertices",
                 r->path, in->vertices);
        return RPL_ERR_NOMEM;
    }
    int st = cb && cb->info ? cb->info(cb->user, r->dec, in, r->first, r->count, d) : RPL_OK;
    if (st < 0 || r->first == 0)
        return st;
    uint64_t off = 0;
    st = rpl_decoder_seek(r->dec, r->first, &off);
    if (st < 0)
        return stream_fail(d, r->path, r->dec, st);
    if (lseek(r->fd, (off_t)off, SEEK_SET) < 0) {
        char what[80];
        snprintf(what, sizeof what, "cannot seek to byte %llu (frame %u)",
                 (unsigned long long)off, r->first);
        return cli_io_fail(d, r->path, what, errno);
    }
    r->ib.pos = r->ib.size = 0;
    return RPL_OK;
}

/* The decode loop: frames first .. first + count - 1 to cb; for a whole decode, then the rest
 * of the file through the decoder. */
static int run(decode_run *r, const cli_decode_cb *cb, rpl_diag *d)
{
    uint32_t delivered = 0;
    int ended = 0, eofs = 0;
    for (;;) {
        if (!r->xyz && rpl_decoder_get_info(r->dec, &r->info) == RPL_OK) {
            int st = start(r, cb, d);
            if (st < 0)
                return st;
        }
        if (r->xyz && !ended) {
            rpl_frame_out fo = {.xyz = r->xyz, .xyz_stride = 3 * sizeof(float),
                                .xyz_capacity = r->cap};
            int st = rpl_decoder_read_frame(r->dec, &fo);
            if (st == RPL_OK) {
                if (delivered == r->count)
                    return format_fail(d, r->path, "more frames than the stream announces");
                const float *out = r->xyz;
                if (r->mapped && fo.level == 0) { /* stream vertex v is input vertex_ids[v] */
                    const uint32_t *ids = r->info.vertex_ids;
                    for (uint32_t v = 0; v < r->info.vertices; v++)
                        memcpy(r->mapped + 3 * (size_t)ids[v], r->xyz + 3 * (size_t)v,
                               3 * sizeof(float));
                    out = r->mapped;
                }
                if (cb && cb->frame && (st = cb->frame(cb->user, r->dec, r->first + delivered,
                                                       out, d)) < 0)
                    return st;
                if (++delivered == r->count && !r->whole)
                    return RPL_OK; /* the rest is walked, not decoded */
                eofs = 0;
                continue;
            }
            if (st == RPL_END) {
                if (delivered != r->count)
                    return format_fail(d, r->path, "the stream ended before its last frame");
                ended = 1; /* what follows must be the end of the file */
            } else if (st < 0) {
                return stream_fail(d, r->path, r->dec, st);
            }
        }
        int st = feed(r->dec, r->fd, r->buf, &r->ib);
        if (st == RPL_ERR_IO)
            return cli_io_fail(d, r->path, "read error", errno);
        if (st < 0)
            return stream_fail(d, r->path, r->dec, st);
        if (st == RPL_END) {
            if (ended)
                return RPL_OK;
            /* END was read: the frames before it come out first (at most one more pass) */
            if (++eofs > 1)
                return format_fail(d, r->path, "the stream ended before its frames");
        }
    }
}

/* Creates r's decoder and buffer (buf: NULL for a stream in memory), runs the decode and
 * frees everything but the file. */
static int decode(decode_run *r, const rpl_decoder_params *dp, int with_buf,
                  const cli_decode_cb *cb, rpl_diag *d)
{
    r->buf = with_buf ? malloc(CLI_READ_CHUNK) : NULL;
    int st = r->buf || !with_buf ? rpl_decoder_create(&r->dec, dp) : RPL_ERR_NOMEM;
    if (st < 0) {
        rpl_diag_clear(d);
        d->code = st;
        snprintf(d->message, sizeof d->message, "%s: cannot create the decoder: %s", r->path,
                 rpl_strerror(st));
    } else {
        if (r->buf)
            r->ib.src = r->buf;
        st = run(r, cb, d);
    }
    free(r->buf);
    free(r->xyz);
    free(r->mapped);
    rpl_decoder_destroy(&r->dec);
    return st;
}

int cli_stream_decode(const char *path, const rpl_decoder_params *dp, uint32_t first,
                      uint32_t count, cli_stream_check check_rest, const cli_decode_cb *cb,
                      rpl_diag *d)
{
    decode_run r;
    memset(&r, 0, sizeof r);
    r.path = path;
    r.first = first;
    r.count = count;
    r.check_rest = check_rest;
    int st = cli_stream_open(path, &r.fd, d);
    if (st < 0)
        return st;
    st = decode(&r, dp, 1, cb, d);
    close(r.fd);
    if (st >= 0 && !r.whole)
        st = check_rest(path, dp, d);
    return st;
}

int cli_stream_decode_memory(const char *name, const void *data, size_t size,
                             const rpl_decoder_params *dp, const cli_decode_cb *cb, rpl_diag *d)
{
    decode_run r;
    memset(&r, 0, sizeof r);
    r.path = name;
    r.fd = -1;
    r.mem_size = size;
    r.ib.src = data;
    r.ib.size = size;
    r.count = UINT32_MAX;
    return decode(&r, dp, 0, cb, d); /* every frame: whole, no check_rest needed */
}
