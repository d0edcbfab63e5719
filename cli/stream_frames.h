/* The frames of a ripple stream pulled one at a time, in the input's vertex order: how
 * `ripple eval` reads a .rpl as its decoded side and `ripple rd` measures every point.
 * The public decoder API only (ripple/decoder.h); the stream comes from a file (read in
 * CLI_FRAMES_READ bytes at a time, never whole) or from memory.
 *
 * A stream is accepted only when the library finishes it cleanly: every frame it announces
 * delivered, its END read, nothing after END (rpl_decoder_finish() agreeing). Streams that
 * renumber their vertices are mapped back to the input's order through the vertex ids they
 * carry; one that renumbers without them cannot be compared with its input and is refused.
 *
 * Messages name the source and the byte ("S.rpl: byte N: ..."). Single-threaded. */
#ifndef RPL_CLI_STREAM_FRAMES_H
#define RPL_CLI_STREAM_FRAMES_H

#include <stdint.h>
#include <stdio.h>

#include <ripple/decoder.h>

enum { CLI_FRAMES_READ = 1 << 16 };

typedef struct cli_frames {
    const char *name;      /* for messages: the file, or what the caller calls the stream */
    FILE *f;               /* NULL for a stream in memory */
    uint8_t *buf;          /* CLI_FRAMES_READ bytes when reading a file */
    rpl_in_buffer in;
    int at_end;            /* the input is used up and rpl_decoder_finish() was called */
    rpl_decoder *dec;
    rpl_decoder_info info; /* valid after cli_frames_open() */
    float *tmp;            /* a frame in the stream's order (renumbered streams) */
    uint32_t delivered;
    double decode_s;       /* time spent in the decoder's calls so far */
} cli_frames;

/** Opens the stream in the file at path (data NULL) or in data[0..size) (named by path in
 * messages), decodes up to its MESH, HIER and INDX chunks and fills s->info.
 * @return RPL_OK; RPL_ERR_IO (the file cannot be opened or read); the decoder's errors;
 *         RPL_ERR_UNSUPPORTED (renumbered without vertex ids); RPL_ERR_TRUNCATED (the
 *         input ends first); RPL_ERR_NOMEM. d is filled on failure; cli_frames_close() is
 *         needed either way. */
int cli_frames_open(cli_frames *s, const char *path, const void *data, size_t size,
                    const rpl_decoder_params *dp, rpl_diag *d);

/** The next frame into xyz (3 * info.vertices floats, the input's vertex order): RPL_OK;
 * RPL_END after the last frame once the stream finished cleanly; an error with d filled
 * (the decoder's message, or "ends after frame N of M"). */
int cli_frames_next(cli_frames *s, float *xyz, rpl_diag *d);

/** Frees everything; s may be zeroed or half-opened. */
void cli_frames_close(cli_frames *s);

#endif
