/* The connectivity fuzz_hier_payload reads its payload against, shared with the seed writer
 * (make_decode_corpus.c), which must build hierarchies of exactly these meshes: a grid of
 * w x h vertices (row-major), two triangles per cell, less `holes` of them, and `extra`
 * unreferenced vertices after it, optionally damaged as a MESH byte damages it (one corner
 * moved to another vertex, or, since the MESH payload codes indices as deltas, every corner
 * from one on shifted); and its positions, a wavy sheet. */
#ifndef RPL_FUZZ_FUZZ_GRID_H
#define RPL_FUZZ_FUZZ_GRID_H

#include <stdint.h>
#include <string.h>

/* Writes the triangles into t (room for 6 (w - 1) (h - 1) indices); returns their count. */
static inline uint32_t fuzz_grid_tris(uint32_t *t, uint32_t w, uint32_t h, uint32_t holes)
{
    uint32_t n = 0;
    for (uint32_t y = 0; y + 1 < h; y++)
        for (uint32_t x = 0; x + 1 < w; x++) {
            uint32_t v = y * w + x;
            uint32_t *p = t + 3 * (size_t)n;
            p[0] = v, p[1] = v + 1, p[2] = v + w + 1;
            p[3] = v, p[4] = v + w + 1, p[5] = v + w;
            n += 2;
        }
    for (uint32_t i = 0; i < holes && n > 1; i++) { /* the (37 i mod n)-th goes */
        uint32_t k = 37 * i % n;
        memmove(t + 3 * (size_t)k, t + 3 * (size_t)k + 3, sizeof(uint32_t) * 3 * (n - k - 1));
        n--;
    }
    return n;
}

/* edit (16 bits) != 0: with c = (edit & 4095) % (3 ntris) and d = edit >> 12, corner c
 * becomes the next vertex (d = 0), or every corner from c on moves d vertices on (mod
 * nverts). */
static inline void fuzz_grid_edit(uint32_t *t, uint32_t ntris, uint32_t nverts, uint32_t edit)
{
    if (!edit || !ntris)
        return;
    const uint32_t c = (edit & 4095) % (3 * ntris), d = edit >> 12;
    for (uint32_t i = c; i < (d ? 3 * ntris : c + 1); i++)
        t[i] = (t[i] + (d ? d : 1)) % nverts;
}

/* Positions of the w-wide grid's vertices and the unreferenced ones after them (nverts). */
static inline void fuzz_grid_positions(float *xyz, uint32_t w, uint32_t nverts)
{
    for (uint32_t v = 0; v < nverts; v++) {
        float *p = xyz + 3 * (size_t)v;
        uint32_t x = v % w, y = v / w;
        p[0] = (float)x;
        p[1] = (float)y;
        p[2] = 0.3f * (float)((x * 7 + y * 13) % 5);
    }
}

#endif
