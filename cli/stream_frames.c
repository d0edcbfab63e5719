/* Frames pulled from a ripple stream; see stream_frames.h. */
#include "stream_frames.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "progress.h"

static int fail(cli_frames *s, int st, rpl_diag *d)
{
    const char *msg = s->dec ? rpl_decoder_error_message(s->dec) : "";
    rpl_diag_clear(d);
    d->code = st;
    if (s->dec)
        d->byte = rpl_decoder_error_offset(s->dec);
    if (msg[0])
        snprintf(d->message, sizeof d->message, "%.300s: %.700s", s->name, msg);
    else
        snprintf(d->message, sizeof d->message, "%.300s: %s", s->name, rpl_strerror(st));
    return st;
}

/* Gives the decoder the next input: the rest of the window, a new read of the file, or the
 * end of the input (rpl_decoder_finish()). RPL_OK or the error with d filled. */
static int feed(cli_frames *s, rpl_diag *d)
{
    if (s->in.pos == s->in.size && s->f) {
        size_t n = fread(s->buf, 1, CLI_FRAMES_READ, s->f);
        if (n == 0 && ferror(s->f)) {
            rpl_diag_clear(d);
            d->code = RPL_ERR_IO;
            snprintf(d->message, sizeof d->message, "%.300s: cannot read: %s", s->name,
                     strerror(errno));
            return RPL_ERR_IO;
        }
        s->in.src = s->buf;
        s->in.size = n;
        s->in.pos = 0;
    }
    double t0 = cli_now();
    int st;
    if (s->in.pos < s->in.size) {
        st = rpl_decoder_push(s->dec, &s->in);
    } else {
        s->at_end = 1;
        st = rpl_decoder_finish(s->dec);
    }
    s->decode_s += cli_now() - t0;
    return st < 0 ? fail(s, st, d) : RPL_OK;
}

int cli_frames_open(cli_frames *s, const char *path, const void *data, size_t size,
                    const rpl_decoder_params *dp, rpl_diag *d)
{
    memset(s, 0, sizeof *s);
    s->name = path;
    if (data) {
        s->in.src = data;
        s->in.size = size;
    } else {
        s->f = fopen(path, "rb");
        s->buf = malloc(CLI_FRAMES_READ);
        if (!s->f || !s->buf) {
            int st = s->f ? RPL_ERR_NOMEM : RPL_ERR_IO;
            rpl_diag_clear(d);
            d->code = st;
            snprintf(d->message, sizeof d->message, "%.300s: cannot open: %s", path,
                     s->f ? "out of memory" : strerror(errno));
            return st;
        }
        s->in.src = s->buf;
    }
    int st = rpl_decoder_create(&s->dec, dp);
    if (st < 0)
        return fail(s, st, d);
    while ((st = rpl_decoder_get_info(s->dec, &s->info)) == RPL_NEED_INPUT) {
        if (s->at_end)
            return fail(s, RPL_ERR_TRUNCATED, d);
        if ((st = feed(s, d)) < 0)
            return st;
    }
    if (st < 0)
        return fail(s, st, d);
    if (s->info.renumbered) {
        if (!s->info.vertex_ids) {
            rpl_diag_clear(d);
            d->code = RPL_ERR_UNSUPPORTED;
            snprintf(d->message, sizeof d->message,
                     "%.300s: the stream renumbers the vertices and does not carry their "
                     "input ids: its frames cannot be compared with the input's",
                     path);
            return RPL_ERR_UNSUPPORTED;
        }
        s->tmp = malloc(sizeof(float) * 3 * (size_t)(s->info.vertices ? s->info.vertices : 1));
        if (!s->tmp)
            return fail(s, RPL_ERR_NOMEM, d);
    }
    return RPL_OK;
}

/* After the last frame: the rest of the input must be nothing (bytes after END are an
 * error), and the decoder must agree that the stream is complete. */
static int drain(cli_frames *s, rpl_diag *d)
{
    while (!s->at_end) {
        int st = feed(s, d);
        if (st < 0)
            return st;
    }
    return RPL_END;
}

int cli_frames_next(cli_frames *s, float *xyz, rpl_diag *d)
{
    const uint32_t nv = s->info.vertices;
    float *dst = s->tmp ? s->tmp : xyz;
    for (;;) {
        double t0 = cli_now();
        int st = rpl_decoder_decode_frame(s->dec, dst, 3 * sizeof(float),
                                          3 * sizeof(float) * (size_t)(nv ? nv : 1));
        s->decode_s += cli_now() - t0;
        if (st == RPL_OK) {
            if (s->tmp)
                for (uint32_t i = 0; i < nv; i++)
                    memcpy(xyz + 3 * (size_t)s->info.vertex_ids[i], s->tmp + 3 * (size_t)i,
                           3 * sizeof(float));
            s->delivered++;
            return RPL_OK;
        }
        if (st == RPL_END)
            return drain(s, d);
        if (st != RPL_NEED_INPUT)
            return fail(s, st, d);
        if (s->at_end) {
            rpl_diag_clear(d);
            d->code = RPL_ERR_TRUNCATED;
            snprintf(d->message, sizeof d->message, "%.300s: ends after frame %u of %u",
                     s->name, s->delivered, s->info.frames);
            return RPL_ERR_TRUNCATED;
        }
        if ((st = feed(s, d)) < 0)
            return st;
    }
}

void cli_frames_close(cli_frames *s)
{
    rpl_decoder_destroy(&s->dec);
    if (s->f)
        fclose(s->f);
    free(s->buf);
    free(s->tmp);
    memset(s, 0, sizeof *s);
}
