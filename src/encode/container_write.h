/* Internal: writing the .rpl container (docs/bitstream.md, "Container"): a header, chunks
 * (whole, or built in pieces), then END, into one growable buffer. The writer computes
 * header_size and every CRC; the bytes it produces are exactly what rpl_container_parse()
 * accepts. */
#ifndef RPL_ENCODE_CONTAINER_WRITE_H
#define RPL_ENCODE_CONTAINER_WRITE_H

#include <stddef.h>
#include <stdint.h>

#include "common/container.h"
#include "common/sizes.h"

/** The stream built so far is data[0..size). Fields are read-only for the caller; the
 * buffer belongs to the writer until rpl_container_writer_take(). */
typedef struct rpl_container_writer {
    uint8_t *data;
    size_t size, cap;
    int state;          /**< private: nothing yet, header written, in a chunk, ended */
    int status;         /**< 0 or the sticky error of an earlier call */
    size_t chunk_start; /**< private: offset of the open chunk's tag */
    uint32_t largest;   /**< private: the largest payload written, for the header */
} rpl_container_writer;

/** An empty writer (no allocation yet). */
void rpl_container_writer_init(rpl_container_writer *w);

/** Frees the buffer; w may be NULL. */
void rpl_container_writer_free(rpl_container_writer *w);

/** Hands the buffer (data, *size bytes; free() it) to the caller and empties w. Returns NULL
 * (and frees) when the writer is in error or END has not been written. */
uint8_t *rpl_container_writer_take(rpl_container_writer *w, size_t *size);

/** Writes the header, first: format RPL_FORMAT_MAJOR.RPL_FORMAT_MINOR whatever h's
 * format_*, header_size and largest_chunk say (they are computed: the largest chunk is
 * written into the header by rpl_container_write_end()). RPL_ERR_INVALID_ARG: a second header,
 * unknown required feature bits, a coder block over RPL_CODER_PARAMS_MAX or NULL with a
 * size, a frame rate with one side 0, a non-finite offset, a scale that is not finite and
 * > 0. RPL_ERR_NOMEM. Errors are sticky. */
int rpl_container_write_header(rpl_container_writer *w, const rpl_stream_header *h);

/** Appends a whole chunk (tag: 4 characters, rpl_container_tag_valid(); not END: see
 * rpl_container_write_end()). RPL_ERR_INVALID_ARG: no header yet, a chunk open, bad tag,
 * payload NULL with a size, size over UINT32_MAX. */
int rpl_container_write_chunk(rpl_container_writer *w, const char *tag, const void *payload,
                              size_t size);

/** Builds a chunk in pieces: begin, any number of appends, end (which writes the length and
 * the CRC). Same errors as rpl_container_write_chunk(). */
int rpl_container_chunk_begin(rpl_container_writer *w, const char *tag);
int rpl_container_chunk_append(rpl_container_writer *w, const void *data, size_t size);
int rpl_container_chunk_end(rpl_container_writer *w);

/** Overwrites the payload of the complete chunk whose tag starts at byte `offset` of the
 * stream with `size` new bytes (exactly its length) and recomputes its CRC: for a seek index
 * written before the chunks it points to. RPL_ERR_INVALID_ARG when no such chunk lies there
 * (the offset and length are checked against the bytes written, not re-parsed). */
int rpl_container_patch_chunk(rpl_container_writer *w, size_t offset, const void *payload,
                              size_t size);

/** Writes a whole chunk at byte `offset` (the start of a complete chunk, or the end of what
 * was written), moving everything from there on back by its size (12 + size bytes): for a
 * chunk that must come before others but whose size is only known after them (the seek
 * index of a stream whose blocks are planned while they are coded). Not while a chunk is
 * open, not after END. RPL_OK, RPL_ERR_INVALID_ARG, RPL_ERR_NOMEM (the sticky error). */
int rpl_container_insert_chunk(rpl_container_writer *w, size_t offset, const char *tag,
                               const void *payload, size_t size);

/** Overwrites the header's coder parameters (size bytes, the size the header was written
 * with) and its CRC: for counts known only at the end. RPL_OK or RPL_ERR_INVALID_ARG. */
int rpl_container_patch_header_coder(rpl_container_writer *w, const void *coder, size_t size);

/** Overwrites the header's size announcement (format 1.2: written with s->nlevels levels
 * reserved, rpl_stream_header.sizes_levels) with s, and its CRC: the counts are known only
 * once every block is coded. RPL_OK or RPL_ERR_INVALID_ARG (no announcement reserved, or
 * of another level count). */
int rpl_container_patch_header_sizes(rpl_container_writer *w, const rpl_sizes *s);

/** Appends the END chunk, then writes the largest chunk payload of the stream into the
 * header (and its CRC again); nothing can follow. */
int rpl_container_write_end(rpl_container_writer *w);

#endif
