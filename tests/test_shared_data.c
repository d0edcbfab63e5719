/* The real sequences in ../shared/data: every one reads, its topology report matches the
 * counts in its report.json, it converts to MDD and back bit for bit, and it evaluates
 * against itself to exactly zero. Skips cleanly when ../shared/data is absent. The data is
 * read in place and never copied into the project. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "support.h"
#include "synth.h"

#include <ripple/metrics.h>

/* The number after "key": in a flat JSON text; -1e300 when absent. */
static double json_number(const char *text, const char *key)
{
    char pat[128];
    snprintf(pat, sizeof pat, "\"%s\":", key);
    const char *p = strstr(text, pat);
    if (!p)
        return -1e300;
    p += strlen(pat);
    while (*p == ' ')
        p++;
    if (!strncmp(p, "true", 4))
        return 1;
    if (!strncmp(p, "false", 5))
        return 0;
    return strtod(p, NULL);
}

/* Runs fn on every sequence (with the path of its anim.pc2); skips the test without data. */
static void for_each_sequence(void (*fn)(const test_seq *s, const char *pc2))
{
    int n;
    test_seq *s = test_list_sequences(&n);
    if (!n)
        skip();
    for (int i = 0; i < n; i++)
        fn(&s[i], s[i].pc2);
    free(s);
}

static void load(rpl_anim *a, const char *path)
{
    rpl_diag d;
    rpl_diag_clear(&d);
    if (rpl_anim_load(a, path, NULL, &d))
        fail_msg("%s", d.message);
}

/* Same counts, same triangles, same floats bit for bit. */
static void assert_same_anim(const rpl_anim *a, const rpl_anim *b)
{
    assert_int_equal(a->nframes, b->nframes);
    assert_int_equal(a->mesh.nverts, b->mesh.nverts);
    assert_int_equal(a->mesh.ntris, b->mesh.ntris);
    assert_memory_equal(a->mesh.tris, b->mesh.tris, 3 * sizeof(uint32_t) * a->mesh.ntris);
    assert_memory_equal(a->frames, b->frames,
                        3 * sizeof(float) * (size_t)a->mesh.nverts * a->nframes);
}

static void counts_match_report(const test_seq *s, const char *path)
{
    char rpath[4200];
    snprintf(rpath, sizeof rpath, "%s/report.json", s->dir);
    char *report = test_read_file(rpath, NULL);
    assert_non_null(report);
    rpl_anim a;
    load(&a, path);
    rpl_mesh_report r;
    assert_int_equal(rpl_mesh_analyze(a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames, &r),
                     RPL_OK);
    struct { const char *key; double have; } checks[] = {
        {"nverts", r.vertices},
        {"nfaces", r.triangles},
        {"nframes", a.nframes},
        {"edges", r.edges},
        {"boundary_edges", r.boundary_edges},
        {"boundary_loops", r.boundary_loops},
        {"connected_components", r.components},
        {"euler_characteristic", (double)r.euler},
        {"nonmanifold_edges", r.nonmanifold_edges},
        {"nonmanifold_vertices", r.nonmanifold_vertices},
        {"inconsistently_oriented_edge_pairs", r.inconsistent_edges},
        {"degenerate_faces", r.degenerate_triangles},
        {"duplicate_faces", r.duplicate_triangles},
        {"unreferenced_vertices", r.unreferenced_vertices},
        {"vertices_sharing_a_position_frame0", r.coincident_vertices},
    };
    for (size_t k = 0; k < sizeof checks / sizeof *checks; k++) {
        double want = json_number(report, checks[k].key);
        if (want == -1e300)
            continue; /* this report does not have the key */
        if (want != checks[k].have)
            fail_msg("%s: %s is %.0f, report.json says %.0f", s->name, checks[k].key,
                     checks[k].have, want);
    }
    /* and the human-readable README's "Counts:" line */
    char readme_path[4200];
    snprintf(readme_path, sizeof readme_path, "%s/README.txt", s->dir);
    char *readme = test_read_file(readme_path, NULL);
    if (readme) {
        const char *c = strstr(readme, "Counts:");
        unsigned v = 0, t = 0, f = 0;
        assert_non_null(c);
        assert_int_equal(sscanf(c, "Counts: %u vertices, %u triangles, %u frames", &v, &t, &f), 3);
        assert_int_equal(v, r.vertices);
        assert_int_equal(t, r.triangles);
        assert_int_equal(f, a.nframes);
        free(readme);
    }
    print_message("%s: %u vertices, %u triangles, %u frames: counts match report.json and README\n",
                  s->name, r.vertices, r.triangles, a.nframes);
    rpl_anim_free(&a);
    free(report);
}

static void test_counts_match_reports(void **state)
{
    (void)state;
    for_each_sequence(counts_match_report);
}

static char *convert_dir;

static void convert_round_trip(const test_seq *s, const char *path)
{
    rpl_anim a, b;
    load(&a, path);
    char *mdd = test_join(convert_dir, "x.mdd"), *obj = test_join(convert_dir, "x.obj");
    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    wo.force = 1;
    rpl_diag d;
    rpl_diag_clear(&d);
    if (rpl_anim_save(&a, mdd, &wo, &d) || rpl_obj_write_mesh(obj, &a.mesh, a.frames, 1, &d))
        fail_msg("%s: %s", s->name, d.message);
    load(&b, mdd);
    assert_same_anim(&a, &b);
    rpl_anim_free(&a);
    rpl_anim_free(&b);
    free(mdd);
    free(obj);
}

static void test_convert_round_trip(void **state)
{
    (void)state;
    convert_dir = test_scratch_dir("shared-convert");
    for_each_sequence(convert_round_trip);
    test_remove_tree(convert_dir);
    free(convert_dir);
}

static void eval_self_is_zero(const test_seq *s, const char *path)
{
    rpl_reader *r = NULL;
    rpl_diag d;
    rpl_diag_clear(&d);
    assert_int_equal(rpl_reader_open(&r, path, NULL, &d), RPL_OK);
    const rpl_mesh *m = rpl_reader_mesh(r);
    float *xyz = malloc(sizeof(float) * 3 * m->nverts);
    assert_non_null(xyz);
    rpl_metrics *mt = NULL;
    assert_int_equal(rpl_metrics_create(&mt, m, 0), RPL_OK);
    int st;
    while ((st = rpl_reader_read_frame(r, xyz, &d)) == RPL_OK)
        assert_int_equal(rpl_metrics_add_reference(mt, xyz), RPL_OK);
    assert_int_equal(st, RPL_END);
    assert_int_equal(rpl_reader_rewind(r, &d), RPL_OK);
    while ((st = rpl_reader_read_frame(r, xyz, &d)) == RPL_OK)
        assert_int_equal(rpl_metrics_add_frame(mt, xyz, xyz), RPL_OK);
    assert_int_equal(st, RPL_END);
    rpl_metrics_result res;
    assert_int_equal(rpl_metrics_finish(mt, &res), RPL_OK);
    double all[] = {res.rms, res.max_error, res.kg, res.normal_mean_deg,
                    res.normal_rms_deg, res.normal_p95_deg, res.sted, res.sted_s,
                    res.sted_t};
    for (size_t k = 0; k < sizeof all / sizeof *all; k++)
        if (all[k] != 0.0)
            fail_msg("%s: metric %zu of the sequence against itself is %g, not 0",
                     s->name, k, all[k]);
    assert_true(res.normal_count > 0);
    rpl_metrics_destroy(&mt);
    rpl_reader_close(&r);
    free(xyz);
}

static void test_eval_self_is_zero(void **state)
{
    (void)state;
    for_each_sequence(eval_self_is_zero);
}

/* walking-cat ships its original polygon OBJ sequence: reading it (fan-triangulated) must
 * give exactly the triangles and positions of the converted PC2. */
static void test_walking_cat_obj_sequence(void **state)
{
    (void)state;
    const char *root = test_shared_data();
    char seqdir[4200], pc2[4200];
    struct stat st;
    if (!root)
        skip();
    snprintf(seqdir, sizeof seqdir, "%s/walking-cat/original_OBJ", root);
    snprintf(pc2, sizeof pc2, "%s/walking-cat/anim.pc2", root);
    if (stat(seqdir, &st) != 0)
        skip();
    rpl_anim a, b;
    load(&a, seqdir);
    load(&b, pc2);
    assert_int_equal(a.nframes, 35);
    assert_int_equal(a.mesh.npolys, 59 + 1175 + 37 + 14);
    assert_int_equal(a.mesh.nfanned, 1175 + 37 + 14);
    assert_non_null(a.mesh.uvs);
    assert_same_anim(&a, &b);
    rpl_anim_free(&a);
    rpl_anim_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_counts_match_reports),
        cmocka_unit_test(test_convert_round_trip),
        cmocka_unit_test(test_eval_self_is_zero),
        cmocka_unit_test(test_walking_cat_obj_sequence),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
