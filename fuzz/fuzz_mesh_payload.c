/* Fuzz target: the MESH chunk payload (src/common/payload_mesh.h, both forms: the zstd one
 * and the range-coded one of common/meshcode.h) on raw bytes, with tight limits. A failure
 * must be a documented code with a "MESH: ..." message and leave nothing allocated; a
 * success must hold only indices in range (vertices, texture coordinates, the input ids of a
 * renumbered stream as a permutation) and polygon counts that fit, and re-encoding it in the
 * order it came in (src/encode/payload_write.h) must be deterministic and decode to the same
 * mesh. Then, for a mesh of at most FUZZ_STAGE_VERTICES vertices with triangles, the stages
 * of a stream on this connectivity, whatever it is (degenerate, repeated, non-manifold
 * triangles, unreferenced vertices): its vertex normals; the hierarchy the encoder builds on
 * it (rpl_decimate, positions from the vertex index), which must satisfy
 * rpl_hierarchy_validate(), written as a HIER payload and read back against the parsed mesh
 * as the decoder does, equal; and the decoder's stages on that hierarchy (fuzz_stages.h,
 * parameters from a CRC of the input). Seed corpus (fuzz/corpus/mesh_payload/): writer
 * output for a few small meshes in every order, with and without texture coordinates and
 * polygons (coded_*: make_payload_corpus.c, make_corpus.py), and the MESH payloads of the
 * decode seeds (make_decode_corpus.c), some with their zstd frame stored, so that mutations
 * reach the triangle codes directly. */
#include "fuzz.h"

#include <math.h>

#include <ripple/encoder.h>

#include "common/crc32c.h"
#include "common/normals.h"
#include "common/payload_hier.h"
#include "common/payload_mesh.h"
#include "encode/decimate.h"
#include "encode/payload_write.h"
#include "fuzz_stages.h"

#define FUZZ_STAGE_VERTICES 512u

static rpl_limits limits(void)
{
    rpl_limits l = fuzz_limits();
    l.max_vertices = 4096;
    l.max_triangles = 8192;
    return l;
}

static int read_copy(rpl_stream_mesh *m, const uint8_t *p, size_t n, rpl_diag *d)
{
    uint8_t *q = fuzz_copy(p, n);
    rpl_limits lim = limits();
    int st = rpl_payload_mesh_read(m, NULL, q, n, &lim, d);
    free(q);
    return st;
}

static int same_mesh(const rpl_mesh *a, const rpl_mesh *b)
{
    const size_t nc = 3 * (size_t)a->ntris;
    if (a->nverts != b->nverts || a->ntris != b->ntris || !a->tri_uvs != !b->tri_uvs ||
        (nc && memcmp(a->tris, b->tris, 4 * nc)))
        return 0;
    if (a->tri_uvs && (a->nuvs != b->nuvs || (nc && memcmp(a->tri_uvs, b->tri_uvs, 4 * nc)) ||
                       (a->nuvs && memcmp(a->uvs, b->uvs, 8 * (size_t)a->nuvs))))
        return 0;
    return 1;
}

/* Positions from the vertex index alone: scattered in the unit cube, none repeated. */
static void positions(float *xyz, uint32_t n)
{
    for (uint32_t v = 0; v < n; v++)
        for (int c = 0; c < 3; c++)
            xyz[3 * (size_t)v + c] = (float)((v * 2654435761u >> (8 * c)) & 1023) / 1023.0f;
}

static void stages(const rpl_mesh *m, uint32_t ctl)
{
    float *xyz = malloc(sizeof(float) * 3 * m->nverts);
    double *vn = malloc(sizeof(double) * 3 * m->nverts);
    FUZZ_CHECK(xyz && vn);
    positions(xyz, m->nverts);
    rpl_vertex_normals(m->tris, m->ntris, m->nverts, xyz, vn);
    for (size_t i = 0; i < 3 * (size_t)m->nverts; i++)
        FUZZ_CHECK(isfinite(vn[i]));
    rpl_hierarchy h, h2;
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    dp.min_vertices = 4;
    rpl_diag d;
    int st = rpl_decimate(&h, m->tris, m->ntris, m->nverts, xyz, &dp, NULL, &d);
    FUZZ_CHECK(st == RPL_OK || st == RPL_ERR_NOMEM);
    if (st == RPL_OK) {
        st = rpl_hierarchy_validate(&h, &d);
        if (st)
            fprintf(stderr, "decimate: %s\n", d.message);
        FUZZ_CHECK(st == RPL_OK);
        uint8_t *hp = NULL;
        size_t hn = 0;
        FUZZ_CHECK(rpl_payload_hier_write(&h, &hp, &hn) == RPL_OK);
        st = rpl_payload_hier_read(&h2, NULL, hp, hn, m->tris, m->ntris, m->nverts, &d);
        if (st)
            fprintf(stderr, "HIER re-read: %s\n", d.message);
        FUZZ_CHECK(st == RPL_OK && rpl_hierarchy_equal(&h, &h2));
        fuzz_hier_stages(&h2, xyz, ctl);
        rpl_hierarchy_free(&h2);
        rpl_hierarchy_free(&h);
        free(hp);
    }
    free(vn);
    free(xyz);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    rpl_stream_mesh sm;
    rpl_diag d;
    int st = read_copy(&sm, data, size, &d);
    rpl_mesh *m = &sm.mesh;
    if (st) {
        FUZZ_CHECK(st == RPL_ERR_TRUNCATED || st == RPL_ERR_LIMIT || st == RPL_ERR_FORMAT);
        fuzz_check_diag(&d, st, "MESH: ");
        FUZZ_CHECK(m->tris == NULL && m->ntris == 0 && m->nverts == 0 && !sm.vertex_ids &&
                   !m->uvs && !m->tri_uvs && !m->poly_start); /* holds nothing */
        return 0;
    }
    rpl_limits lim = limits();
    FUZZ_CHECK(m->nverts <= lim.max_vertices && m->ntris <= lim.max_triangles);
    FUZZ_CHECK(m->ntris == 0 || m->tris != NULL);
    for (size_t i = 0; i < 3 * (size_t)m->ntris; i++) {
        FUZZ_CHECK(m->tris[i] < m->nverts);
        FUZZ_CHECK(!m->tri_uvs || m->tri_uvs[i] < m->nuvs);
    }
    FUZZ_CHECK(m->npolys <= m->ntris && m->nfanned <= m->npolys);
    if (sm.vertex_ids) {
        uint8_t *seen = calloc(m->nverts + 1, 1);
        FUZZ_CHECK(seen != NULL);
        for (uint32_t v = 0; v < m->nverts; v++) {
            FUZZ_CHECK(sm.vertex_ids[v] < m->nverts && !seen[sm.vertex_ids[v]]);
            seen[sm.vertex_ids[v]] = 1;
        }
        free(seen);
    }

    /* the decoded mesh, re-encoded as it stands */
    uint8_t *w = NULL, *w2 = NULL;
    size_t wn = 0, wn2 = 0;
    FUZZ_CHECK(rpl_payload_mesh_write(m, RPL_MESH_ORDER_KEEP, &w, &wn, NULL) == RPL_OK);
    FUZZ_CHECK(rpl_payload_mesh_write(m, RPL_MESH_ORDER_KEEP, &w2, &wn2, NULL) == RPL_OK);
    FUZZ_CHECK(wn == wn2 && !memcmp(w, w2, wn)); /* deterministic */
    rpl_stream_mesh m2;
    st = read_copy(&m2, w, wn, &d);
    if (st)
        fprintf(stderr, "re-read: %s\n", d.message);
    FUZZ_CHECK(st == RPL_OK);
    FUZZ_CHECK(same_mesh(m, &m2.mesh));
    rpl_stream_mesh_free(&m2);
    if (m->ntris && m->nverts <= FUZZ_STAGE_VERTICES)
        stages(m, rpl_crc32c(0, data, size));
    rpl_stream_mesh_free(&sm);
    free(w);
    free(w2);
    return 0;
}
