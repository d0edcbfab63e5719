/* The read side of the commands that take a .rpl stream (ripple decode, info, edit): a file
 * decoded frame by frame through a rpl_decoder, and a walk over its chunks.
 *
 * The rule: a stream is accepted only when the library finishes it cleanly. A whole decode
 * reads every byte of the file through the decoder: every frame decoded, the END chunk read,
 * nothing after it, rpl_decoder_finish() agreeing. A partial decode (frames first ..
 * first + count - 1, by a seek through the index) decodes the blocks holding those frames and
 * walks the whole file with the container reader: every checksum, the chunk framing, END last
 * and nothing after it (damage anywhere changes a checksum), so a damaged stream is never
 * accepted; only the payloads of the frames it does not need are not decoded.
 *
 * Messages name the file and the byte: "FILE: byte N: what (status)". Single-threaded. */
#ifndef RPL_CLI_STREAM_READ_H
#define RPL_CLI_STREAM_READ_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/decoder.h>

#include "common/container.h"

/** What cli_stream_decode() calls. Either function may be NULL. A negative return stops the
 * decode and is returned, with d filled by the callback. */
typedef struct cli_decode_cb {
    /** Once the stream's MESH, HIER and INDX chunks have been read, before any frame: what
     * the stream holds, and the frames that will be delivered (first, count: already
     * clamped to the stream). */
    int (*info)(void *user, const rpl_decoder_info *info, uint32_t first, uint32_t count,
                rpl_diag *d);
    /** Frame `index` (first .. first + count - 1, in order): 3 floats per vertex, valid
     * during the call; dec for rpl_decoder_frame_hierarchy() and the like. */
    int (*frame)(void *user, const rpl_decoder *dec, uint32_t index, const float *xyz,
                 rpl_diag *d);
    void *user;
} cli_decode_cb;

/** Decodes frames first .. first + count - 1 of the stream in the file at path (count
 * UINT32_MAX: to the end) with a decoder made from dp, calling cb; then verifies the rest
 * of the stream as the header comment says.
 * @return RPL_OK; RPL_ERR_RANGE (first >= the stream's frames); the decoder's errors (d says
 *         "path: byte N: ... (status)", d->byte the offset); RPL_ERR_IO (path cannot be
 *         opened or read, or is a directory; a seek fails); RPL_ERR_NOMEM; or a callback's
 *         return. d is filled on every failure.
 * Allocates the decoder (its memory is capped by dp->max_memory) and one frame. */
int cli_stream_decode(const char *path, const rpl_decoder_params *dp, uint32_t first,
                      uint32_t count, const cli_decode_cb *cb, rpl_diag *d);

/** Called by cli_stream_walk() for the header (h valid during the call) and for each chunk
 * but END, in stream order; a negative return stops the walk and is returned. */
typedef struct cli_walk_cb {
    int (*header)(void *user, const rpl_stream_header *h);
    int (*chunk)(void *user, const rpl_container_chunk *c);
    void *user;
} cli_walk_cb;

/** The container limits of a decoder with params dp (NULL: defaults): its counts and its
 * largest chunk, for a walk that accepts what the decoder would. */
void cli_stream_limits(const rpl_decoder_params *dp, rpl_container_limits *lim);

/** Walks every chunk of the stream in the file at path with the container reader (limits
 * lim; NULL: defaults): the header's and each chunk's checksum, the framing, END as the last
 * bytes. *bytes (may be NULL) receives the stream's size.
 * @return RPL_OK, the container's error (d: "path: byte N: ..."), RPL_ERR_IO, RPL_ERR_NOMEM,
 *         or a callback's return. Allocates the container reader's buffers
 *         (lim->max_chunk_size bytes); reads the file 64 KiB at a time. */
int cli_stream_walk(const char *path, const rpl_container_limits *lim, const cli_walk_cb *cb,
                    uint64_t *bytes, rpl_diag *d);

/** Opens path for reading a stream (a file descriptor in *fd: a pipe's reads return what
 * has arrived, so frames are decoded as they come): RPL_ERR_IO with d naming the file
 * ("cannot open: ...", "is a directory, not a .rpl stream") on failure. */
int cli_stream_open(const char *path, int *fd, rpl_diag *d);

#endif
