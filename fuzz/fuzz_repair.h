/* Shared by the fuzz targets that mutate .rpl streams (fuzz_container, fuzz_decode_stream):
 * recomputing the CRCs where the framing puts them, so that mutations reach the code behind
 * the checksums. */
#ifndef RPL_FUZZ_FUZZ_REPAIR_H
#define RPL_FUZZ_FUZZ_REPAIR_H

#include <stddef.h>
#include <stdint.h>

#include "common/bytes.h"
#include "common/container.h"
#include "common/crc32c.h"

/* Rewrites the header CRC and the CRC of every complete chunk where the framing puts them. */
static inline void fuzz_repair_crcs(uint8_t *s, size_t n)
{
    if (n < 12)
        return;
    size_t hs = (size_t)(s[10] | s[11] << 8);
    if (hs < RPL_HEADER_MIN_SIZE || hs > n)
        return;
    rpl_store_le32(s + hs - 4, rpl_crc32c(0, s, hs - 4));
    for (size_t off = hs; n - off >= RPL_CHUNK_OVERHEAD;) {
        size_t len = rpl_load_le32(s + off + 4);
        if (len > n - off - RPL_CHUNK_OVERHEAD)
            break;
        rpl_store_le32(s + off + 8 + len, rpl_crc32c(0, s + off, 8 + len));
        off += RPL_CHUNK_OVERHEAD + len;
    }
}

#endif
