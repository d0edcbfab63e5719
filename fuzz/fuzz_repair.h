/* Shared by everything that mutates .rpl streams (the decode fuzz targets, fuzz_container,
 * fuzz_mutate.h, tests/test_mutation.c): the stream's framing as far as it holds, and the
 * repairs that keep a mutated stream's framing consistent, so that a mutation reaches the
 * code behind the checksums and the index instead of failing there:
 * - the header CRC and the CRC of every complete chunk, recomputed where the framing puts
 *   them (docs/bitstream.md, "Header" and "Chunks");
 * - the INDX chunk's block offsets, moved with the bytes they point at when a chunk before
 *   them grows, shrinks, appears or goes.
 * Nothing here judges the payloads: a repaired stream is any stream whose framing the
 * decoder's container reader gets through as far as the bytes allow. */
#ifndef RPL_FUZZ_FUZZ_REPAIR_H
#define RPL_FUZZ_FUZZ_REPAIR_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "common/bytes.h"
#include "common/container.h"
#include "common/crc32c.h"

/* The header's size when s[0..n) holds a header that frames (its size field in range), else
 * 0. */
static inline size_t fuzz_header_size(const uint8_t *s, size_t n)
{
    if (n < 12)
        return 0;
    size_t hs = (size_t)(s[10] | s[11] << 8);
    return hs >= RPL_HEADER_MIN_SIZE && hs <= n ? hs : 0;
}

/* The chunk at s[off..n): its payload length in *len and 1 when its tag, length, payload and
 * CRC all lie inside the bytes; 0 where the framing stops. */
static inline int fuzz_chunk_at(const uint8_t *s, size_t n, size_t off, size_t *len)
{
    if (off > n || n - off < RPL_CHUNK_OVERHEAD)
        return 0;
    *len = rpl_load_le32(s + off + 4);
    return *len <= n - off - RPL_CHUNK_OVERHEAD;
}

/* Rewrites the header CRC and the CRC of every complete chunk where the framing puts them. */
static inline void fuzz_repair_crcs(uint8_t *s, size_t n)
{
    size_t hs = fuzz_header_size(s, n), len;
    if (!hs)
        return;
    rpl_store_le32(s + hs - 4, rpl_crc32c(0, s, hs - 4));
    for (size_t off = hs; fuzz_chunk_at(s, n, off, &len); off += RPL_CHUNK_OVERHEAD + len)
        rpl_store_le32(s + off + 8 + len, rpl_crc32c(0, s + off, 8 + len));
}

/* The bytes at and after stream offset `from` moved by delta (a chunk before them grew or
 * shrank by delta, or one was inserted or removed there): every INDX block offset >= from
 * follows them. Only an INDX chunk whose size matches its block count is touched; call
 * fuzz_repair_crcs() after. */
static inline void fuzz_shift_index(uint8_t *s, size_t n, uint64_t from, int64_t delta)
{
    size_t hs = fuzz_header_size(s, n), len;
    if (!hs || !delta)
        return;
    for (size_t off = hs; fuzz_chunk_at(s, n, off, &len); off += RPL_CHUNK_OVERHEAD + len) {
        if (memcmp(s + off, "INDX", 4))
            continue;
        uint8_t *p = s + off + 8;
        if (len < 4 || (len - 4) % 16 || rpl_load_le32(p) != (len - 4) / 16)
            continue;
        for (size_t e = 4; e < len; e += 16) {
            uint64_t at = rpl_load_le64(p + e + 8);
            if (at >= from)
                rpl_store_le64(p + e + 8, at + (uint64_t)delta);
        }
    }
}

#endif
