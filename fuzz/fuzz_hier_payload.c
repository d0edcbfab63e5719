/* Fuzz target: the HIER chunk payload (src/common/payload_hier.h, both forms: the zstd one
 * and the range-coded one of common/hiercode.h) and what the decoder does with the hierarchy
 * it reads. The first 4 input bytes choose the connectivity it is read against
 * (fuzz_grid.h): a grid of (2 + (b0 & 15)) x (2 + (b1 & 15)) vertices, two triangles per
 * cell, less b1 >> 4 triangles spread over it (holes), plus (b0 >> 4) & 3 unreferenced
 * vertices after the grid, and when b2 | b3 << 8 is not 0 damaged as a MESH byte damages it
 * (fuzz_grid_edit: a mesh that is not the one the hierarchy was written for); the rest is the
 * payload. A failure must be a documented code with a "HIER: ..." message. A success must
 * satisfy every structural invariant of common/hierarchy.h (the reader builds levels with
 * rpl_hierarchy_push_level and promises the canonical form; only topology is left to
 * rpl_hierarchy_validate), so validate may only fail on a topological check; re-encoding
 * must be deterministic and decode to an equal hierarchy; and the decoder's later stages
 * (fuzz_stages.h: the checked I-frame and block pyramid builds, the closed loop, the
 * coefficient model) must hold on it, with parameters from a CRC of the payload: the checked
 * build refuses exactly the hierarchies validate refuses. Seed corpus
 * (fuzz/corpus/hier_payload/): 4 mesh bytes + writer output of rpl_decimate() hierarchies of
 * a few grids (make_decode_corpus.c, "_raw": the zstd frame stored; coded_*: the coded form,
 * make_payload_corpus.c), and a 1-level payload. */
#include "fuzz.h"

#include "common/crc32c.h"
#include "common/hierarchy.h"
#include "common/payload_hier.h"
#include "encode/payload_write.h"
#include "fuzz_grid.h"
#include "fuzz_stages.h"

/* The checks of rpl_hierarchy_validate() that come after the structural ones (their
 * messages): the only ones a hierarchy the reader accepted may fail. */
static int topological(const char *msg)
{
    static const char *const what[] = {"topology failed", "Euler characteristic",
                                       "boundary loops", "components", "non-manifold and",
                                       "(input vertex"};
    for (size_t i = 0; i < sizeof what / sizeof *what; i++)
        if (strstr(msg, what[i]))
            return 1;
    return 0;
}

static int read_copy(rpl_hierarchy *h, const uint8_t *p, size_t n, const uint32_t *tris,
                     uint32_t ntris, uint32_t nverts, rpl_diag *d)
{
    uint8_t *q = fuzz_copy(p, n);
    int st = rpl_payload_hier_read(h, NULL, q, n, tris, ntris, nverts, d);
    free(q);
    return st;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 4)
        return 0;
    uint32_t w = 2 + (data[0] & 15), gh = 2 + (data[1] & 15), extra = (data[0] >> 4) & 3;
    uint32_t nverts = w * gh + extra;
    uint32_t *tris = malloc(sizeof(uint32_t) * 6 * (w - 1) * (gh - 1));
    FUZZ_CHECK(tris != NULL);
    uint32_t ntris = fuzz_grid_tris(tris, w, gh, data[1] >> 4);
    fuzz_grid_edit(tris, ntris, nverts, data[2] | (uint32_t)data[3] << 8);
    data += 4;
    size -= 4;

    rpl_hierarchy h;
    rpl_diag d;
    int st = read_copy(&h, data, size, tris, ntris, nverts, &d);
    if (st) {
        FUZZ_CHECK(st == RPL_ERR_TRUNCATED || st == RPL_ERR_FORMAT);
        fuzz_check_diag(&d, st, "HIER: ");
        FUZZ_CHECK(h.nlevels == 0 && h.levels == NULL); /* holds nothing */
        free(tris);
        return 0;
    }
    FUZZ_CHECK(h.nlevels >= 1 && h.nlevels <= RPL_HIER_MAX_LEVELS && h.levels != NULL);
    /* level 0: the mesh's triangles, those degenerate by index (an edit's) dropped */
    uint32_t kept = 0;
    for (uint32_t t = 0; t < ntris; t++) {
        const uint32_t *p = tris + 3 * (size_t)t;
        if (p[0] != p[1] && p[1] != p[2] && p[0] != p[2]) {
            FUZZ_CHECK(kept < h.levels[0].ntris);
            FUZZ_CHECK(!memcmp(h.levels[0].tris + 3 * (size_t)kept++, p, sizeof(uint32_t) * 3));
        }
    }
    FUZZ_CHECK(h.levels[0].nverts == nverts && h.levels[0].ntris == kept);
    st = rpl_hierarchy_validate(&h, &d);
    if (st) {
        if (!topological(d.message))
            fprintf(stderr, "validate: %s\n", d.message);
        FUZZ_CHECK(st == RPL_ERR_FORMAT && topological(d.message));
    }

    float *xyz = malloc(sizeof(float) * 3 * nverts);
    FUZZ_CHECK(xyz != NULL);
    fuzz_grid_positions(xyz, w, nverts);
    fuzz_hier_stages(&h, xyz, rpl_crc32c(0, data, size));
    free(xyz);

    uint8_t *out = NULL, *out2 = NULL;
    size_t n = 0, n2 = 0;
    FUZZ_CHECK(rpl_payload_hier_write(&h, &out, &n) == RPL_OK);
    FUZZ_CHECK(rpl_payload_hier_write(&h, &out2, &n2) == RPL_OK);
    FUZZ_CHECK(n == n2 && !memcmp(out, out2, n)); /* deterministic */
    rpl_hierarchy h2;
    st = read_copy(&h2, out, n, tris, ntris, nverts, &d);
    if (st)
        fprintf(stderr, "re-read: %s\n", d.message);
    FUZZ_CHECK(st == RPL_OK);
    FUZZ_CHECK(rpl_hierarchy_equal(&h, &h2));
    rpl_hierarchy_free(&h2);
    rpl_hierarchy_free(&h);
    free(out);
    free(out2);
    free(tris);
    return 0;
}
