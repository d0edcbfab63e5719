/* Fuzz target: the OBJ text parser on raw bytes. On success the mesh must be consistent, the
 * positions finite and round-trippable through the writer's number format, and the same bytes
 * must parse as a later frame of themselves with identical positions.
 * An input holding "~~~" is two files: the bytes before it are the first file of a sequence
 * and the bytes after it a later frame, which exercises the face comparison. */
#include <math.h>

#include "fuzz.h"
#include "io/number.h"
#include "io/obj.h"

static const char separator[] = "~~~";

static void check_frame(const rpl_obj *o, const uint8_t *data, size_t size)
{
    char *buf = (char *)fuzz_copy(data, size);
    float *xyz = malloc(sizeof(float) * 3 * (size_t)o->mesh.nverts);
    FUZZ_CHECK(xyz != NULL);
    rpl_diag d;
    rpl_diag_clear(&d);
    int st = rpl_obj_parse_frame(o, "first.obj", buf, size, "later.obj", 1, xyz, &d);
    if (st == RPL_OK) {
        for (size_t i = 0; i < 3 * (size_t)o->mesh.nverts; i++)
            FUZZ_CHECK(isfinite(xyz[i]));
    } else {
        fuzz_check_diag(&d, st, "later.obj");
        FUZZ_CHECK(d.frame == 1);
    }
    free(xyz);
    free(buf);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint8_t *sep = NULL;
    for (size_t i = 0; i + 3 <= size && !sep; i++)
        if (!memcmp(data + i, separator, 3))
            sep = data + i;
    const uint8_t *later = NULL;
    size_t later_size = 0;
    if (sep) {
        later = sep + 3;
        later_size = size - (size_t)(later - data);
        size = (size_t)(sep - data);
    }
    char *buf = (char *)fuzz_copy(data, size);
    rpl_limits lim = fuzz_limits();
    rpl_obj o;
    rpl_diag d;
    rpl_diag_clear(&d);
    int st = rpl_obj_parse(&o, buf, size, "fuzz.obj", -1, &lim, &d);
    if (st != RPL_OK) {
        fuzz_check_diag(&d, st, "fuzz.obj");
        free(buf);
        return 0;
    }
    const rpl_mesh *m = &o.mesh;
    FUZZ_CHECK(m->nverts > 0 && m->nverts <= lim.max_vertices);
    FUZZ_CHECK(m->ntris > 0 && m->ntris <= lim.max_triangles);
    FUZZ_CHECK(m->npolys > 0 && m->npolys <= m->ntris && m->nfanned <= m->npolys);
    FUZZ_CHECK(o.mesh.poly_start[0] == 1);
    uint32_t starts = 0;
    for (uint32_t t = 0; t < m->ntris; t++) {
        starts += o.mesh.poly_start[t];
        for (int c = 0; c < 3; c++)
            FUZZ_CHECK(m->tris[3 * (size_t)t + c] < m->nverts);
    }
    FUZZ_CHECK(starts == m->npolys);
    if (m->tri_uvs) {
        FUZZ_CHECK(m->uvs != NULL && m->nuvs > 0);
        for (size_t i = 0; i < 3 * (size_t)m->ntris; i++)
            FUZZ_CHECK(m->tri_uvs[i] < m->nuvs);
        for (size_t i = 0; i < 2 * (size_t)m->nuvs; i++)
            FUZZ_CHECK(isfinite(m->uvs[i]));
    } else {
        FUZZ_CHECK(m->uvs == NULL && m->nuvs == 0);
    }
    for (size_t i = 0; i < 3 * (size_t)m->nverts; i++) {
        FUZZ_CHECK(isfinite(o.xyz[i]));
        if (i < 64) {
            char s[48];
            float back;
            int n = rpl_format_float(s, sizeof s, o.xyz[i]);
            FUZZ_CHECK(rpl_parse_float(s, (size_t)n, &back) == RPL_NUM_OK);
            FUZZ_CHECK(!memcmp(&back, &o.xyz[i], sizeof back));
        }
    }
    if (later)
        check_frame(&o, later, later_size);
    float *xyz = malloc(sizeof(float) * 3 * (size_t)m->nverts);
    FUZZ_CHECK(xyz != NULL);
    st = rpl_obj_parse_frame(&o, "fuzz.obj", buf, size, "fuzz.obj", 1, xyz, &d);
    FUZZ_CHECK(st == RPL_OK);
    FUZZ_CHECK(!memcmp(xyz, o.xyz, sizeof(float) * 3 * (size_t)m->nverts));
    free(xyz);
    rpl_obj_free(&o);
    free(buf);
    return 0;
}
