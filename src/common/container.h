/* Internal: the .rpl container, decoder side (docs/bitstream.md, "Container"): the stream
 * header and the chunk sequence, parsed by a push-style incremental reader that never reads
 * past the bytes it is given and allocates only what the stream's header says it needs,
 * when the header arrives.
 *
 * Stream = header, then chunks, the last one END. Every multi-byte field is little-endian.
 *
 *   header   magic[8] = 89 'R' 'P' 'L' 0D 0A 1A 0A      offset  0
 *            u8 format_major (1), u8 format_minor (0)           8, 9
 *            u16 header_size (bytes up to the first chunk)     10
 *            u32 required_features, u32 optional_features      12, 16
 *            u32 vertices, triangles, frames                    20, 24, 28
 *            u32 rate_num, rate_den (0/0 = unknown)             32, 36
 *            f64 offset[3], f64 scale                           40, 64
 *            u16 coder_size, coder bytes[coder_size]            72, 74
 *            u32 largest_chunk (format 1.1)                     74 + coder_size
 *            sizes: u32 L, L x 11 u32 (format 1.2, sizes.h)     78 + coder_size
 *            (fields of later minors, skipped by this reader)
 *            u32 CRC-32C of the header_size - 4 bytes before it header_size - 4
 *   chunk    tag[4], u32 length, payload[length], u32 CRC-32C of tag + length + payload
 *
 * Events are the same, in the same order, with the same offsets and payload bytes, however
 * the input is split between calls (a payload pointer may differ: it points into the caller's
 * buffer when the payload and its CRC arrived in one piece, else into the reader's buffer).
 * Errors are sticky and carry the absolute byte offset of the field that failed. */
#ifndef RPL_COMMON_CONTAINER_H
#define RPL_COMMON_CONTAINER_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/common.h>

#include "common/mem.h"

#define RPL_FORMAT_MAJOR 1
#define RPL_FORMAT_MINOR 2

#define RPL_MAGIC_SIZE 8
/** Bytes of the fixed header fields before the coder block's bytes (magic .. coder_size). */
#define RPL_HEADER_FIXED_SIZE 74
/** Smallest header: the fixed fields, an empty coder block and the CRC. */
#define RPL_HEADER_MIN_SIZE (RPL_HEADER_FIXED_SIZE + 4)
/** Largest coder block a format-1.0 header can hold (header_size is a u16). */
#define RPL_CODER_PARAMS_MAX (UINT16_MAX - RPL_HEADER_MIN_SIZE)
/** Bytes a chunk adds around its payload: tag, length, CRC. */
#define RPL_CHUNK_OVERHEAD 12
/** Bytes format 1.1 appends to the header after the coder block: u32 largest_chunk. */
#define RPL_HEADER_EXT_1_1 4
/** Bytes format 1.2 appends after largest_chunk: the size announcement of L levels
 * (common/sizes.h: RPL_SIZES_BYTES(L), its first u32 L). */
#define RPL_HEADER_SIZES_AT(coder_size) (RPL_HEADER_FIXED_SIZE + (coder_size) + RPL_HEADER_EXT_1_1)
/** largest_chunk of a stream that does not announce it (format 1.0). */
#define RPL_LARGEST_CHUNK_UNKNOWN UINT32_MAX

/** required_features bits this reader implements (none yet): any other bit set is
 * RPL_ERR_UNSUPPORTED. optional_features bits are reported and otherwise ignored. */
#define RPL_REQUIRED_FEATURES_KNOWN 0u

/** A tag as a u32 in stream byte order (first character in the low byte). */
#define RPL_TAG(a, b, c, d)                                                                    \
    ((uint32_t)(uint8_t)(a) | (uint32_t)(uint8_t)(b) << 8 | (uint32_t)(uint8_t)(c) << 16 |     \
     (uint32_t)(uint8_t)(d) << 24)
#define RPL_TAG_MESH RPL_TAG('M', 'E', 'S', 'H') /**< connectivity */
#define RPL_TAG_HIER RPL_TAG('H', 'I', 'E', 'R') /**< the first block's hierarchy */
#define RPL_TAG_BLCK RPL_TAG('B', 'L', 'C', 'K') /**< start of a block: its parameters */
#define RPL_TAG_FRAM RPL_TAG('F', 'R', 'A', 'M') /**< one frame's coded data */
#define RPL_TAG_INDX RPL_TAG('I', 'N', 'D', 'X') /**< seek index */
#define RPL_TAG_META RPL_TAG('m', 'e', 't', 'a') /**< optional user metadata */
#define RPL_TAG_END RPL_TAG('E', 'N', 'D', ' ')  /**< end of stream, empty */

/** The parsed header. Version differences are resolved here, once: code after the header
 * reads this struct, never format_minor. */
typedef struct rpl_stream_header {
    uint8_t format_major, format_minor;
    uint16_t header_size;       /**< bytes from the start of the stream to the first chunk */
    uint32_t required_features; /**< a subset of RPL_REQUIRED_FEATURES_KNOWN */
    uint32_t optional_features; /**< any bits; ignorable */
    uint32_t vertices, triangles, frames;
    uint32_t rate_num, rate_den; /**< frames per second as a fraction; 0/0 = unknown */
    double offset[3];            /**< global quantisation frame: finite */
    double scale;                /**< finite and > 0 */
    /** The codec's opaque parameter block. Reader: points into the reader (valid until its
     * reset or free) or, for rpl_container_parse(), into the caller's buffer. Writer: read
     * only during rpl_container_write_header(). NULL when coder_params_size is 0 is fine. */
    const uint8_t *coder_params;
    uint16_t coder_params_size;
    /** The largest chunk payload of the stream, END's included (format 1.1: a header field,
     * which a reader checks every chunk against); RPL_LARGEST_CHUNK_UNKNOWN for format 1.0.
     * Writer: ignored (the writer computes it). */
    uint32_t largest_chunk;
    /** The size announcement (format 1.2, common/sizes.h): its bytes, which the reader has
     * checked only for their length (RPL_SIZES_BYTES of their first u32), where the header
     * is (as coder_params); NULL with sizes_size 0 before 1.2. Writer: sizes_levels levels
     * are reserved, written as zeros (rpl_container_patch_header_sizes() fills them). */
    const uint8_t *sizes;
    uint32_t sizes_size;
    uint32_t sizes_levels; /**< writer only: 0 writes a format-1.1 header */
} rpl_stream_header;

/** Caps applied before anything is allocated from stream data. */
typedef struct rpl_container_limits {
    rpl_limits counts;        /**< vertices, triangles, frames of the header */
    uint32_t max_chunk_size;  /**< largest payload accepted; the reader's buffer size */
    uint32_t max_header_size; /**< largest header_size accepted (<= 65535) */
} rpl_container_limits;

#define RPL_CONTAINER_DEFAULT_MAX_CHUNK (16u << 20)
#define RPL_CONTAINER_DEFAULT_MAX_HEADER 4096u

/** Fills l with rpl_limits_default() and the defaults above. */
void rpl_container_limits_default(rpl_container_limits *l);

/** One verified chunk (its CRC matched). */
typedef struct rpl_container_chunk {
    uint32_t id;            /**< the tag as RPL_TAG() */
    char tag[5];            /**< the tag, NUL-terminated */
    int known;              /**< 1 for the tags above; 0: an unknown optional chunk (skip it) */
    uint64_t offset;        /**< absolute offset of the tag's first byte */
    uint32_t size;          /**< payload length */
    const uint8_t *payload; /**< size bytes; valid until the next call on the reader (and
                                 while the caller's buffer is unchanged); NULL when size 0 */
} rpl_container_chunk;

enum rpl_container_event_kind {
    RPL_CONTAINER_EV_NONE = 0,
    RPL_CONTAINER_EV_HEADER = 1, /**< ev->header is valid */
    RPL_CONTAINER_EV_CHUNK = 2,  /**< ev->chunk: a chunk other than END */
    RPL_CONTAINER_EV_END = 3,    /**< the END chunk: the stream is complete (ev->chunk set) */
};

typedef struct rpl_container_event {
    int kind;                         /**< enum rpl_container_event_kind */
    const rpl_stream_header *header; /**< HEADER: the reader's copy, valid until reset/free */
    rpl_container_chunk chunk;        /**< CHUNK, END */
} rpl_container_event;

/** Caller-owned input window, as zstd's ZSTD_inBuffer: the reader consumes src[pos..size). */
typedef struct rpl_container_input {
    const uint8_t *src;
    size_t size;
    size_t pos;
} rpl_container_input;

/** The incremental reader. Caller-owned storage; fields are private. Memory: two buffers
 * from mem, allocated once per stream (until a reset): the header's header_size bytes
 * (kept: the coder block points into it) at its byte 12, and, as the first chunk's head
 * arrives (after the header event), the chunk buffer of min(largest_chunk, max_chunk_size)
 * bytes (1.0 streams: max_chunk_size). Nothing per chunk. */
typedef struct rpl_container_reader {
    rpl_container_limits lim;
    rpl_mem *mem;
    int buffered;      /**< 0: one-shot parsing (every unit contiguous in the one input) */
    uint8_t *hdrbuf;   /**< the header bytes, NULL before byte 12 and one-shot */
    uint8_t *chunkbuf; /**< a payload split across calls (chunkbuf_size), NULL one-shot */
    uint32_t chunkbuf_size;
    int chunkbuf_ready; /**< chunkbuf allocated (or not needed) for this stream */
    int state;
    int status;        /**< 0, or the sticky error */
    uint64_t pos;      /**< absolute offset of the next byte to consume */
    uint32_t have;     /**< bytes of the current unit (header, chunk head, payload, CRC) */
    uint32_t header_size;
    uint8_t fixed[12]; /**< magic, versions, header_size */
    uint8_t head[8];   /**< tag + length of the current chunk */
    uint8_t crcb[4];
    uint32_t crc;      /**< running CRC-32C of the current chunk */
    rpl_container_chunk cur;
    rpl_stream_header header;
    int64_t err_offset;
    rpl_diag diag;
} rpl_container_reader;

/** Starts a reader (lim NULL = defaults) whose buffers will come from mem (NULL: the C heap);
 * allocates nothing. RPL_ERR_INVALID_ARG (max_header_size outside [78, 65535]). */
int rpl_container_reader_init(rpl_container_reader *r, rpl_mem *mem,
                              const rpl_container_limits *lim);

/** Frees the buffers; r may be NULL or already freed. */
void rpl_container_reader_free(rpl_container_reader *r);

/** Forgets the stream (and a sticky error) and frees its buffers: ready for a new stream. */
void rpl_container_reader_reset(rpl_container_reader *r);

/** Consumes bytes of in (in->pos advances) until an event happens or the input is used up.
 * @return 1 with *ev filled: an event (the bytes after it are still in in); 0: in is used up
 *         and no event is complete (push more); < 0: an error, sticky (every later call
 *         returns it); bytes after END are an error (RPL_ERR_FORMAT) as soon as one arrives;
 *         RPL_ERR_NOMEM (sticky) when a buffer cannot be allocated.
 *         RPL_ERR_INVALID_ARG for NULL arguments or pos > size is returned, not stuck. */
int rpl_container_push(rpl_container_reader *r, rpl_container_input *in,
                       rpl_container_event *ev);

/** Repositions the reader at absolute stream offset `offset`, where a chunk's tag must
 * start (a seek index entry): the next byte pushed is taken as that byte. Only after the
 * header has been read and without a sticky error (after END too): RPL_OK, else
 * RPL_ERR_INVALID_ARG (nothing changes). Whatever was half-read is dropped. */
int rpl_container_reader_seek(rpl_container_reader *r, uint64_t offset);

/** The input has ended: 0 when END was read, else RPL_ERR_TRUNCATED (sticky) saying where. */
int rpl_container_finish(rpl_container_reader *r);

/** Absolute offset of the byte the sticky error is about, or -1 without an error. */
int64_t rpl_container_error_offset(const rpl_container_reader *r);

/** The error's message ("byte N: ..."), "" without an error. Never NULL. */
const char *rpl_container_error_message(const rpl_container_reader *r);

/** Called by rpl_container_parse() for each chunk other than END, in order; a negative
 * return stops the walk and is returned. */
typedef int (*rpl_container_chunk_fn)(void *ctx, const rpl_container_chunk *c);

/** One-shot: parses a whole stream in data[0..size) without allocating. Fills *hdr (its
 * coder_params points into data) when the header is valid, calls fn (may be NULL) for each
 * chunk, and requires END as the last bytes. Same checks, codes and offsets as the reader
 * fed the same bytes and then finished; diag (may be NULL) gets the code, byte and message.
 * @return 0, or a negative code. */
int rpl_container_parse(const uint8_t *data, size_t size, const rpl_container_limits *lim,
                        rpl_stream_header *hdr, rpl_container_chunk_fn fn, void *ctx,
                        rpl_diag *diag);

/** One-shot, the header only: parses the header at the start of data[0..size) (what
 * follows it is not read) into *hdr (its coder_params pointing into data), without
 * allocating, with the checks, codes and offsets of the reader. RPL_OK; RPL_NEED_INPUT when
 * data ends inside the header; a negative code (diag, may be NULL, says what). */
int rpl_container_parse_header(const uint8_t *data, size_t size, const rpl_container_limits *lim,
                               rpl_stream_header *hdr, rpl_diag *diag);

/** 1 when the 4 bytes form a valid tag: an ASCII letter, then letters, digits or spaces. */
int rpl_container_tag_valid(const uint8_t tag[4]);

/** 1 for the tags this version knows (MESH HIER BLCK FRAM INDX meta END). */
int rpl_container_tag_known(uint32_t id);

/** 1 when a tag is required (its first letter is uppercase): a reader that does not know it
 * must refuse the stream. */
static inline int rpl_container_tag_required(uint32_t id)
{
    return (id & 0xffu) >= 'A' && (id & 0xffu) <= 'Z';
}

#endif
