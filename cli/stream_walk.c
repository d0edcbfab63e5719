/* Walking the chunks of .rpl streams for ripple; see stream_walk.h. */
#include "stream_walk.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "stream_read.h"

void cli_stream_limits(const rpl_decoder_params *dp, rpl_container_limits *lim)
{
    rpl_decoder_params p;
    rpl_decoder_default_params(&p);
    if (!dp)
        dp = &p;
    rpl_container_limits_default(lim);
    lim->counts.max_vertices = dp->max_vertices;
    lim->counts.max_triangles = dp->max_triangles;
    lim->counts.max_frames = dp->max_frames;
    lim->max_chunk_size = dp->max_chunk_size;
}

int cli_stream_walk(const char *path, const rpl_container_limits *lim, const cli_walk_cb *cb,
                    uint64_t *bytes, rpl_diag *d)
{
    int fd = -1;
    int st = cli_stream_open(path, &fd, d);
    if (st < 0)
        return st;
    rpl_container_reader cr;
    uint8_t *buf = malloc(CLI_READ_CHUNK);
    st = buf ? rpl_container_reader_init(&cr, NULL, lim) : RPL_ERR_NOMEM;
    if (st < 0) {
        free(buf);
        close(fd);
        rpl_diag_clear(d);
        d->code = st;
        snprintf(d->message, sizeof d->message, "%s: %s", path, rpl_strerror(st));
        return st;
    }
    uint64_t total = 0;
    for (;;) {
        const ssize_t got = cli_read_some(fd, buf, CLI_READ_CHUNK);
        if (got <= 0) {
            if (got < 0)
                st = cli_io_fail(d, path, "read error", errno);
            else
                st = rpl_container_finish(&cr);
            break;
        }
        rpl_container_input in = {buf, (size_t)got, 0};
        total += in.size;
        rpl_container_event ev;
        while ((st = rpl_container_push(&cr, &in, &ev)) == 1) {
            if (ev.kind == RPL_CONTAINER_EV_HEADER && cb && cb->header)
                st = cb->header(cb->user, ev.header);
            else if (ev.kind == RPL_CONTAINER_EV_CHUNK && cb && cb->chunk)
                st = cb->chunk(cb->user, &ev.chunk);
            else
                st = 1;
            if (st < 0)
                break;
        }
        if (st < 0)
            break;
    }
    if (st < 0 && st != RPL_ERR_IO && rpl_container_error_message(&cr)[0]) {
        rpl_diag_clear(d);
        d->code = st;
        d->byte = rpl_container_error_offset(&cr);
        snprintf(d->message, sizeof d->message, "%s: %s (%s)", path,
                 rpl_container_error_message(&cr), rpl_strerror(st));
    }
    rpl_container_reader_free(&cr);
    free(buf);
    close(fd);
    if (st >= 0 && bytes)
        *bytes = total;
    return st < 0 ? st : RPL_OK;
}

int cli_stream_check_rest(const char *path, const rpl_decoder_params *dp, rpl_diag *d)
{
    rpl_container_limits lim;
    cli_stream_limits(dp, &lim);
    return cli_stream_walk(path, &lim, NULL, NULL, d);
}
