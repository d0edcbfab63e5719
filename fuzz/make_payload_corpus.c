/* Writes the coded-form seeds of fuzz_mesh_payload and fuzz_hier_payload
 * (fuzz/corpus/mesh_payload/coded_*, fuzz/corpus/hier_payload/coded_*): MESH payloads of
 * small meshes in every order the writer offers, with and without texture coordinates and
 * polygons (a grid with its vertices shuffled, a sphere, a fan, repeated corners), and HIER
 * payloads of decimated grids behind the four mesh-choosing bytes of fuzz_hier_payload. Run
 * after a format change:
 *     build/fuzz/make_payload_corpus fuzz/corpus
 * The output is checked in. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/encoder.h>
#include <ripple/io.h>

#include "encode/decimate.h"
#include "encode/payload_write.h"
#include "synth.h"

static int put(const char *dir, const char *kind, const char *name, const uint8_t *pre,
               size_t npre, const uint8_t *d, size_t n)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s/%s", dir, kind, name);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(pre, 1, npre, f) != npre || fwrite(d, 1, n, f) != n || fclose(f)) {
        fprintf(stderr, "cannot write %s\n", path);
        return 1;
    }
    return 0;
}

/* The grid's vertex ids reversed, its texture coordinates decimal (thousandths), its quads
 * marked as faces of two triangles. */
static void decorate(rpl_mesh *m)
{
    for (size_t c = 0; c < 3 * (size_t)m->ntris; c++)
        m->tris[c] = m->nverts - 1 - m->tris[c];
    for (uint32_t i = 0; i < 2 * m->nuvs; i++)
        m->uvs[i] = (float)((i * 37 % 1000) / 1e3);
    m->poly_start = malloc(m->ntris);
    for (uint32_t t = 0; m->poly_start && t < m->ntris; t++)
        m->poly_start[t] = t % 2 == 0;
    m->npolys = m->ntris / 2;
    m->nfanned = m->ntris / 2;
}

static int mesh_seeds(const char *dir)
{
    static const char *const orders[] = {"keep", "vertices", "renumber", "nomap"};
    int bad = 0;
    for (int w = 0; w < 4; w++) {
        rpl_anim a;
        rpl_mesh *m = &a.mesh;
        const char *name = w == 0 ? "grid" : w == 1 ? "grid_uv_polys" : w == 2 ? "sphere" : "fan";
        if (w <= 1) {
            if (synth_grid(&a, 5, 4, 1))
                return 1;
            if (w == 1)
                decorate(m);
            else {
                free(m->uvs);
                free(m->tri_uvs);
                m->uvs = NULL;
                m->tri_uvs = NULL;
                m->nuvs = 0;
            }
        } else if (w == 2) {
            if (synth_sphere(&a, 4, 6, 1))
                return 1;
        } else { /* a closed fan of 9 triangles, one with a repeated corner, a spare vertex */
            memset(&a, 0, sizeof a);
            m->nverts = 12;
            m->ntris = 9;
            m->npolys = 9;
            m->tris = malloc(sizeof(uint32_t) * 27);
            for (uint32_t i = 0; i < 8; i++) {
                m->tris[3 * i] = 0;
                m->tris[3 * i + 1] = 1 + i;
                m->tris[3 * i + 2] = 1 + (i + 1) % 8;
            }
            m->tris[24] = 3;
            m->tris[25] = 3;
            m->tris[26] = 10;
        }
        for (unsigned o = 0; o < 4; o++) {
            uint8_t *p = NULL;
            size_t n = 0;
            if (rpl_payload_mesh_write(m, o, &p, &n, NULL)) {
                fprintf(stderr, "%s: cannot write order %u\n", name, o);
                bad = 1;
                continue;
            }
            char file[128];
            snprintf(file, sizeof file, "coded_%s_%s", name, orders[o]);
            bad |= p[8] ? put(dir, "mesh_payload", file, NULL, 0, p, n) : 0;
            free(p);
        }
        rpl_anim_free(&a);
    }
    return bad;
}

/* fuzz_hier_payload reads its mesh from 4 bytes (fuzz_grid.h): a (2 + (b0 & 15)) x
 * (2 + (b1 & 15)) grid, no holes, no unreferenced vertices, no damage here. */
static int hier_seeds(const char *dir)
{
    static const unsigned sizes[][2] = {{6, 5}, {10, 9}, {17, 13}};
    int bad = 0;
    for (size_t i = 0; i < sizeof sizes / sizeof *sizes; i++) {
        rpl_anim a;
        const unsigned w = sizes[i][0], h = sizes[i][1];
        if (synth_grid(&a, w - 1, h - 1, 1))
            return 1;
        rpl_decimate_params dp;
        rpl_decimate_default_params(&dp);
        dp.min_vertices = 4;
        rpl_hierarchy hi;
        uint8_t *p = NULL;
        size_t n = 0;
        if (rpl_decimate(&hi, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames, &dp, NULL,
                         NULL) ||
            rpl_payload_hier_write(&hi, &p, &n)) {
            fprintf(stderr, "grid %ux%u: no hierarchy\n", w, h);
            bad = 1;
        } else {
            const uint8_t pre[4] = {(uint8_t)(w - 2), (uint8_t)(h - 2), 0, 0};
            char file[64];
            snprintf(file, sizeof file, "coded_grid%ux%u", w, h);
            bad |= p[1] ? put(dir, "hier_payload", file, pre, 4, p, n) : 0;
            free(p);
            rpl_hierarchy_free(&hi);
        }
        rpl_anim_free(&a);
    }
    return bad;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
        return 2;
    }
    return mesh_seeds(argv[1]) | hier_seeds(argv[1]);
}
