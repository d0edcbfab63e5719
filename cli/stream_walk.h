/* A walk over the chunks of a .rpl stream with the library's internal container reader
 * (common/container.h): for `ripple info` (what the stream holds, chunk by chunk) and for
 * the rest of a partial `ripple decode` (stream_read.h: every checksum, the chunk framing,
 * END last and nothing after it, so that damage anywhere is found without decoding the
 * frames it does not need). Part of ripple, not of ripple-edit: internal headers.
 *
 * Messages name the file and the byte: "FILE: byte N: what (status)". Single-threaded. */
#ifndef RPL_CLI_STREAM_WALK_H
#define RPL_CLI_STREAM_WALK_H

#include <stdint.h>

#include <ripple/decoder.h>

#include "common/container.h"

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

/** The check of the rest of a partial cli_stream_decode() (a cli_stream_check): the walk
 * above with the limits of dp. */
int cli_stream_check_rest(const char *path, const rpl_decoder_params *dp, rpl_diag *d);

#endif
