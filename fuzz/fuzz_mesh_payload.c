/* Fuzz target: the MESH chunk payload (src/common/payload_mesh.h) on raw bytes, with tight
 * limits. A failure must be a documented code with a "MESH: ..." message; a success must
 * hold only indices < the vertex count and no texture coordinates, and re-encoding it
 * (src/encode/payload_write.h) must be deterministic and decode to the same triangles.
 * Seed corpus (fuzz/corpus/mesh_payload/): writer output for a few small meshes (one
 * triangle, a grid, a fan, no triangles, repeated and degenerate triangles). */
#include "fuzz.h"

#include "common/payload_mesh.h"
#include "encode/payload_write.h"

static rpl_limits limits(void)
{
    rpl_limits l = fuzz_limits();
    l.max_vertices = 4096;
    l.max_triangles = 8192;
    return l;
}

static int read_copy(rpl_mesh *m, const uint8_t *p, size_t n, rpl_diag *d)
{
    uint8_t *q = fuzz_copy(p, n);
    rpl_limits lim = limits();
    int st = rpl_payload_mesh_read(m, NULL, q, n, &lim, d);
    free(q);
    return st;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    rpl_mesh m;
    rpl_diag d;
    int st = read_copy(&m, data, size, &d);
    if (st) {
        FUZZ_CHECK(st == RPL_ERR_TRUNCATED || st == RPL_ERR_LIMIT || st == RPL_ERR_FORMAT ||
                   st == RPL_ERR_UNSUPPORTED);
        fuzz_check_diag(&d, st, "MESH: ");
        FUZZ_CHECK(m.tris == NULL && m.ntris == 0 && m.nverts == 0); /* holds nothing */
        return 0;
    }
    rpl_limits lim = limits();
    FUZZ_CHECK(m.nverts <= lim.max_vertices && m.ntris <= lim.max_triangles);
    FUZZ_CHECK(m.ntris == 0 || m.tris != NULL);
    FUZZ_CHECK(m.uvs == NULL && m.tri_uvs == NULL && m.nuvs == 0);
    for (size_t i = 0; i < 3 * (size_t)m.ntris; i++)
        FUZZ_CHECK(m.tris[i] < m.nverts);

    uint8_t *w = NULL, *w2 = NULL;
    size_t wn = 0, wn2 = 0;
    FUZZ_CHECK(rpl_payload_mesh_write(m.tris, m.ntris, m.nverts, &w, &wn) == RPL_OK);
    FUZZ_CHECK(rpl_payload_mesh_write(m.tris, m.ntris, m.nverts, &w2, &wn2) == RPL_OK);
    FUZZ_CHECK(wn == wn2 && !memcmp(w, w2, wn)); /* deterministic */
    rpl_mesh m2;
    st = read_copy(&m2, w, wn, &d);
    if (st)
        fprintf(stderr, "re-read: %s\n", d.message);
    FUZZ_CHECK(st == RPL_OK);
    FUZZ_CHECK(m2.nverts == m.nverts && m2.ntris == m.ntris);
    FUZZ_CHECK(m.ntris == 0 || !memcmp(m.tris, m2.tris, sizeof(uint32_t) * 3 * m.ntris));
    rpl_mesh_free(&m2);
    rpl_mesh_free(&m);
    free(w);
    free(w2);
    return 0;
}
