/* Internal: CRC-32C (Castagnoli), the checksum of the .rpl container (docs/bitstream.md).
 * Parameters: reflected polynomial 0x82F63B78, initial value 0xFFFFFFFF, final XOR
 * 0xFFFFFFFF; CRC-32C("123456789") = 0xE3069283 (the iSCSI / ext4 / SSE4.2 crc32 variant). */
#ifndef RPL_COMMON_CRC32C_H
#define RPL_COMMON_CRC32C_H

#include <stddef.h>
#include <stdint.h>

/** CRC-32C of size bytes at data, continuing from crc: pass 0 for the first piece and the
 * previous result for the next, so rpl_crc32c(rpl_crc32c(0, a, n), b, m) is the CRC of a
 * followed by b. size 0 returns crc unchanged (data may then be NULL). Pure, thread-safe. */
uint32_t rpl_crc32c(uint32_t crc, const void *data, size_t size);

#endif
