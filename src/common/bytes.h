/* Internal: byte order. Every multi-byte field of the .rpl stream is little-endian (PC2 too;
 * MDD is big-endian); these are the one place loads and stores of them are written. */
#ifndef RPL_COMMON_BYTES_H
#define RPL_COMMON_BYTES_H

#include <stdint.h>
#include <string.h>

static inline uint32_t rpl_load_le32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline uint32_t rpl_load_be32(const uint8_t *p)
{
    return (uint32_t)p[3] | (uint32_t)p[2] << 8 | (uint32_t)p[1] << 16 | (uint32_t)p[0] << 24;
}
static inline void rpl_store_le32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}
static inline void rpl_store_be32(uint8_t *p, uint32_t v)
{
    p[3] = (uint8_t)v;
    p[2] = (uint8_t)(v >> 8);
    p[1] = (uint8_t)(v >> 16);
    p[0] = (uint8_t)(v >> 24);
}
static inline uint64_t rpl_load_le64(const uint8_t *p)
{
    return (uint64_t)rpl_load_le32(p) | (uint64_t)rpl_load_le32(p + 4) << 32;
}
static inline void rpl_store_le64(uint8_t *p, uint64_t v)
{
    rpl_store_le32(p, (uint32_t)v);
    rpl_store_le32(p + 4, (uint32_t)(v >> 32));
}
/** An IEEE 754 binary64 in little-endian byte order. */
static inline double rpl_load_f64(const uint8_t *p)
{
    uint64_t u = rpl_load_le64(p);
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}
static inline void rpl_store_f64(uint8_t *p, double d)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    rpl_store_le64(p, u);
}

#endif
