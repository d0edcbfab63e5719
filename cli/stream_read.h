/* The read side of the commands that take a .rpl stream (ripple decode, info, edit, eval,
 * rd): a file (or, for rd, a stream in memory) decoded frame by frame through a rpl_decoder,
 * the frames handed to callbacks. The only stream reader of the CLI. The public decoder API only (ripple/
 * decoder.h), so that ripple-edit, built on the public headers and the shared library, uses
 * it as ripple does.
 *
 * The rule: a stream is accepted only when the library finishes it cleanly. A whole decode
 * reads every byte of the file through the decoder: every frame decoded, the END chunk read,
 * nothing after it, rpl_decoder_finish() agreeing. A partial decode (frames first ..
 * first + count - 1, by a seek through the index) decodes the blocks holding those frames
 * only, so the rest of the stream must be checked another way: the caller passes that check
 * (ripple decode: cli_stream_check_rest(), stream_walk.h, every chunk's checksum to END),
 * and without one a partial decode is refused.
 *
 * Messages name the file and the byte: "FILE: byte N: what (status)". Single-threaded. */
#ifndef RPL_CLI_STREAM_READ_H
#define RPL_CLI_STREAM_READ_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include <ripple/decoder.h>

/** What cli_stream_decode() calls. Either function may be NULL. A negative return stops the
 * decode and is returned, with d filled by the callback. */
typedef struct cli_decode_cb {
    /** Once the stream's MESH, HIER and INDX chunks have been read, before any frame: what
     * the stream holds, and the frames that will be delivered (first, count: already
     * clamped to the stream); dec for rpl_decoder_get_memory() and the like (the stream
     * may come from a pipe: its first bytes cannot be read again). */
    int (*info)(void *user, const rpl_decoder *dec, const rpl_decoder_info *info,
                uint32_t first, uint32_t count, rpl_diag *d);
    /** Frame `index` (first .. first + count - 1, in order): 3 floats per vertex, valid
     * during the call; dec for rpl_edit_blocks_add_decoded() and the like. With a level of
     * detail (dp->level > 0, clamped to the stream's coarsest) the frame holds that level's
     * vertices in the decoder's order (rpl_decoder_get_level(dec, ...) gives them, valid
     * during the call), never mapped by input_order. */
    int (*frame)(void *user, const rpl_decoder *dec, uint32_t index, const float *xyz,
                 rpl_diag *d);
    void *user;
    /** Non-zero: a stream that carries its vertices' input ids (one that renumbers them) has
     * its frames delivered in the input's vertex order, mapped back through the ids; 0: in
     * the stream's order. (info's arrays are the stream's either way.) */
    int input_order;
} cli_decode_cb;

/** Checks the stream in the file at path beyond what a partial decode with params dp read:
 * RPL_OK, or the error with d filled ("path: byte N: ..."). */
typedef int (*cli_stream_check)(const char *path, const rpl_decoder_params *dp, rpl_diag *d);

/** Decodes frames first .. first + count - 1 of the stream in the file at path (count
 * UINT32_MAX: to the end) with a decoder made from dp, calling cb. A whole decode (every
 * frame) then reads the rest of the file through the decoder; a partial one then calls
 * check_rest on the file (NULL: a partial decode is RPL_ERR_INVALID_ARG, nothing delivered).
 * A file too small for the frames its stream announces (RPL_FRAME_MIN_BYTES each) is
 * RPL_ERR_TRUNCATED before cb->info.
 * @return RPL_OK; RPL_ERR_RANGE (first >= the stream's frames); the decoder's errors (d says
 *         "path: byte N: ... (status)", d->byte the offset); RPL_ERR_IO (path cannot be
 *         opened or read, or is a directory; a seek fails); RPL_ERR_NOMEM; check_rest's or
 *         a callback's return. d is filled on every failure.
 * Allocates the decoder (its memory is capped by dp->max_memory) and one frame. */
int cli_stream_decode(const char *path, const rpl_decoder_params *dp, uint32_t first,
                      uint32_t count, cli_stream_check check_rest, const cli_decode_cb *cb,
                      rpl_diag *d);

/** Decodes the whole stream in data[0 .. size) (named `name` in messages) as
 * cli_stream_decode() decodes a whole file: every frame to cb, then END and nothing after it,
 * rpl_decoder_finish() agreeing. Same returns (no RPL_ERR_IO, no range: every frame). */
int cli_stream_decode_memory(const char *name, const void *data, size_t size,
                             const rpl_decoder_params *dp, const cli_decode_cb *cb, rpl_diag *d);

/** Opens path for reading a stream (a file descriptor in *fd: a pipe's reads return what
 * has arrived, so frames are decoded as they come): RPL_ERR_IO with d naming the file
 * ("cannot open: ...", "is a directory, not a .rpl stream") on failure. */
int cli_stream_open(const char *path, int *fd, rpl_diag *d);

/** The size of the reads of a stream file (and of their buffer). */
enum { CLI_READ_CHUNK = 1 << 16 };

/** Up to cap bytes from fd into buf: what is there (a pipe delivers what its writer wrote
 * so far), retried on EINTR; 0 at the end, -1 on an error (errno says). */
ssize_t cli_read_some(int fd, void *buf, size_t cap);

/** Fills d for an I/O failure on path ("path: what: strerror(err)"; err 0: "path: what")
 * and returns RPL_ERR_IO. */
int cli_io_fail(rpl_diag *d, const char *path, const char *what, int err);

#endif
