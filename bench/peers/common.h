/* Helpers shared by the peers: a growable byte buffer, the uniform quantisation grid of the
 * quantising peers, zstd one-shot calls and the common connectivity block. */
#ifndef BENCH_PEERS_COMMON_H
#define BENCH_PEERS_COMMON_H

#include <stddef.h>
#include <stdint.h>

#include "peers.h"

/** A growable byte buffer; data malloc'd, NULL when empty. put() returns -1 on NOMEM. */
typedef struct bp_buf {
    uint8_t *data;
    size_t size, cap;
} bp_buf;
int bp_buf_put(bp_buf *b, const void *p, size_t n);
int bp_buf_u32(bp_buf *b, uint32_t v);
/** Reads a u32 at *off of in[0..size) (little endian); -1 when past the end. */
int bp_get_u32(const uint8_t *in, size_t size, size_t *off, uint32_t *v);

/** The isotropic grid of the quantising peers (as ../shared/bench): one step for x, y, z =
 * largest extent of the whole sequence / (2^bits - 1), origin at the box's low corner. The
 * rounding error per vertex is at most sqrt(3)/2 step. */
typedef struct bp_grid {
    double lo[3];
    double step;
    uint32_t bits;
} bp_grid;
void bp_grid_init(bp_grid *g, const bp_seq *s, uint32_t bits);
uint32_t bp_grid_q(const bp_grid *g, int c, float x);
float bp_grid_dq(const bp_grid *g, int c, uint32_t q);
/** Writes / reads the grid (36 bytes). */
int bp_grid_put(bp_buf *b, const bp_grid *g);
int bp_grid_get(bp_grid *g, const uint8_t *in, size_t size, size_t *off);

/** zstd one-shot at level (single thread), appended to b as [u32 size][frame]. */
int bp_zstd_put(bp_buf *b, const void *src, size_t n, int level);
/** Reads a bp_zstd_put() block at *off into a malloc'd *dst of *n bytes. */
int bp_zstd_get(const uint8_t *in, size_t size, size_t *off, uint8_t **dst, size_t *n);

/** The connectivity block of the peers that keep the original vertex numbering (quant +
 * delta + zstd): triangles in vertex-cache order through meshopt's index codec, then zstd,
 * as ../shared/bench does; without meshoptimizer, the u32 triangles through zstd. Appended
 * to b as [u32 size][block]; returns its size in *bytes. */
int bp_conn_put(bp_buf *b, const bp_seq *s, int level, size_t *bytes);
/** Decodes a connectivity block and checks it against the sequence's triangles (up to the
 * vertex-cache reordering of triangles and the rotation inside a triangle): 0 equal. */
int bp_conn_check(const uint8_t *in, size_t size, size_t *off, const bp_seq *s, char *msg,
                  size_t len);

/** 1 when triangles a and b (3 indices each) are equal up to rotation. */
int bp_same_tri(const uint32_t *a, const uint32_t *b);

/** Fills every vertex never written by a decoder (marked by NaN in x) from the original and
 * returns how many there were: a codec that drops vertices must not crash the metrics, and
 * the count is reported. */
uint32_t bp_fill_missing(const bp_seq *s, float *frames);

#endif
