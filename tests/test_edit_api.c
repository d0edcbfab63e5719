/* The public editing API (include/ripple/edit.h), used as a program would (public headers
 * only): edits built in code equal the same edits parsed from a script, a decoded stream's
 * block hierarchies, and the errors (codes, messages, places, the set left unchanged). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/ripple.h>

#include "synth.h"

typedef struct api_fx {
    rpl_anim a;
    rpl_edit_blocks *b;
    rpl_editor *ed;
    rpl_diag d;
} api_fx;

/* The waving grid (texture coordinates: the rest grid) on one static hierarchy. */
static void setup_api(api_fx *x, const rpl_mesh *mesh_override)
{
    memset(x, 0, sizeof *x);
    assert_int_equal(synth_grid(&x->a, 16, 12, 8), RPL_OK);
    rpl_edit_hierarchy_params hp;
    rpl_edit_hierarchy_default_params(&hp);
    hp.min_vertices = 8;
    const rpl_mesh *m = mesh_override ? mesh_override : &x->a.mesh;
    if (rpl_edit_blocks_build(&x->b, m, x->a.frames, x->a.nframes, &hp, &x->d))
        fail_msg("blocks: %s", x->d.message);
    assert_int_equal(rpl_edit_blocks_count(x->b), 1);
    if (rpl_editor_create(&x->ed, m, x->a.frames, x->a.nframes, x->b, NULL, &x->d))
        fail_msg("editor: %s", x->d.message);
}

static void teardown_api(api_fx *x)
{
    rpl_editor_destroy(&x->ed);
    assert_null(x->ed);
    rpl_edit_blocks_destroy(&x->b);
    rpl_anim_free(&x->a);
}

static float *edit_all(api_fx *x, const rpl_edit_set *s)
{
    float *out = malloc(sizeof(float) * 3 * (size_t)x->a.mesh.nverts * x->a.nframes);
    assert_non_null(out);
    if (rpl_editor_edit_all(x->ed, s, out, NULL, NULL, &x->d))
        fail_msg("edit: %s", x->d.message);
    return out;
}

/* One edit of every kind but emboss (PNG files: test_edit.c), in a script and in code. */
static void test_code_equals_script(void **state)
{
    (void)state;
    api_fx x;
    setup_api(&x, NULL);
    uint32_t levels = 0;
    assert_int_equal(rpl_editor_levels(x.ed, 0, &levels, &x.d), RPL_OK);
    assert_true(levels >= 3);
    static const char script[] =
        "{\"semantics\": \"cumulative\", \"edits\": ["
        "{\"type\": \"band\", \"gains\": [0.5, 1.5], \"normal_gains\": [0.2],"
        " \"keys\": [[0, 0], [6, 1]]},"
        "{\"type\": \"drag\", \"vertex\": 40, \"level\": 1, \"frame\": 2,"
        " \"offset\": [0, 0, 0.05]},"
        "{\"type\": \"brush\", \"vertex\": 100, \"radius\": 0.3, \"amount\": 0.02,"
        " \"falloff\": \"linear\", \"frame\": 1},"
        "{\"type\": \"brush\", \"uv\": [0.1, 0.1, 0.4, 0.5], \"offset\": [0.01, 0, 0]},"
        "{\"type\": \"constraint\", \"vertex\": 7, \"level\": 1, \"target\": [0, 0, 0.1],"
        " \"keys\": [[0, 1], [7, 0]]},"
        "{\"type\": \"constraint\", \"vertex\": 9, \"hard\": false, \"weight\": 0.3,"
        " \"target\": [0.1, 0, 0]}]}";
    rpl_edit_set *sj = NULL, *sc = NULL;
    assert_int_equal(rpl_edit_set_create(&sj), RPL_OK);
    assert_int_equal(rpl_edit_set_create(&sc), RPL_OK);
    if (rpl_edit_set_parse(sj, x.ed, script, strlen(script), "inline.json", &x.d))
        fail_msg("parse: %s", x.d.message);

    assert_int_equal(rpl_edit_set_set_semantics(sc, RPL_EDIT_CUMULATIVE), RPL_OK);
    const double gn[2] = {0.2, 1.5}, gt[2] = {0.5, 1.5}, bk[4] = {0, 0, 6, 1};
    const rpl_band_edit band = {2, gn, gt, bk, 2};
    assert_int_equal(rpl_editor_add_band(x.ed, sc, &band, &x.d), RPL_OK);
    const rpl_drag_edit drag = {2, 40, 1, {0, 0, 0.05}, NULL, 0};
    assert_int_equal(rpl_editor_add_drag(x.ed, sc, &drag, &x.d), RPL_OK);
    rpl_brush_edit br;
    memset(&br, 0, sizeof br);
    br.frame = 1;
    br.area.vertex = 100;
    br.area.radius = 0.3;
    br.along_normal = 1;
    br.amount = 0.02;
    br.falloff = RPL_FALLOFF_LINEAR;
    assert_int_equal(rpl_editor_add_brush(x.ed, sc, &br, &x.d), RPL_OK);
    memset(&br, 0, sizeof br);
    br.area.use_uv = 1;
    const double uv[4] = {0.1, 0.1, 0.4, 0.5};
    memcpy(br.area.uv, uv, sizeof uv);
    br.offset[0] = 0.01;
    assert_int_equal(rpl_editor_add_brush(x.ed, sc, &br, &x.d), RPL_OK);
    const double ck[4] = {0, 1, 7, 0};
    const rpl_constraint_edit c1 = {7, 1, 1.0, {0, 0, 0.1}, NULL, 0, ck, 2};
    const rpl_constraint_edit c2 = {9, 0, 0.3, {0.1, 0, 0}, NULL, 0, NULL, 0};
    assert_int_equal(rpl_editor_add_constraint(x.ed, sc, &c1, &x.d), RPL_OK);
    assert_int_equal(rpl_editor_add_constraint(x.ed, sc, &c2, &x.d), RPL_OK);

    uint32_t nb[2], ng[2], nc[2];
    rpl_edit_set_counts(sj, &nb[0], &ng[0], &nc[0]);
    rpl_edit_set_counts(sc, &nb[1], &ng[1], &nc[1]);
    assert_int_equal(nb[0], 1);
    assert_int_equal(ng[0], 3);
    assert_int_equal(nc[0], 2);
    assert_int_equal(nb[1], nb[0]);
    assert_int_equal(ng[1], ng[0]);
    assert_int_equal(nc[1], nc[0]);
    float *oj = edit_all(&x, sj), *oc = edit_all(&x, sc);
    const size_t n = 3 * (size_t)x.a.mesh.nverts * x.a.nframes;
    assert_memory_equal(oj, oc, sizeof(float) * n);
    /* and the edits did something */
    double moved = 0;
    for (size_t i = 0; i < n; i++)
        moved = fmax(moved, fabs(oj[i] - x.a.frames[i]));
    assert_true(moved > 0.01);
    rpl_editor_stats es;
    rpl_editor_get_stats(x.ed, &es);
    assert_int_equal(es.frames_edited, 2 * x.a.nframes);
    assert_int_equal(es.bases_used, 2 * x.a.nframes);
    assert_true(es.pyramids_built >= x.a.nframes);
    free(oj);
    free(oc);
    rpl_edit_set_destroy(&sj);
    rpl_edit_set_destroy(&sc);
    assert_null(sc);
    teardown_api(&x);
}

/* Failures name the field and leave the set as it was. */
static void test_errors(void **state)
{
    (void)state;
    api_fx x;
    setup_api(&x, NULL);
    rpl_edit_set *s = NULL;
    assert_int_equal(rpl_edit_set_create(&s), RPL_OK);
    const rpl_drag_edit far = {0, 3, 40, {0, 0, 1}, NULL, 0};
    assert_int_equal(rpl_editor_add_drag(x.ed, s, &far, &x.d), RPL_ERR_RANGE);
    assert_non_null(strstr(x.d.message, "level 40 out of range"));
    const rpl_drag_edit late = {99, 3, 0, {0, 0, 1}, NULL, 0};
    assert_int_equal(rpl_editor_add_drag(x.ed, s, &late, &x.d), RPL_ERR_RANGE);
    assert_non_null(strstr(x.d.message, "frame 99"));
    const double bad_keys[4] = {3, 1, 2, 0};
    const rpl_drag_edit back = {0, 3, 0, {0, 0, 1}, bad_keys, 2};
    assert_int_equal(rpl_editor_add_drag(x.ed, s, &back, &x.d), RPL_ERR_INVALID_ARG);
    assert_non_null(strstr(x.d.message, "keys[1]"));
    const double g[1] = {NAN};
    const rpl_band_edit nanband = {1, g, NULL, NULL, 0};
    assert_int_equal(rpl_editor_add_band(x.ed, s, &nanband, &x.d), RPL_ERR_INVALID_ARG);
    const rpl_band_edit wide = {40, NULL, NULL, NULL, 0};
    assert_int_equal(rpl_editor_add_band(x.ed, s, &wide, &x.d), RPL_ERR_RANGE);
    rpl_emboss_edit em;
    memset(&em, 0, sizeof em);
    em.area.vertex = 3;
    em.area.radius = 0.2;
    assert_int_equal(rpl_editor_add_emboss(x.ed, s, &em, &x.d), RPL_ERR_INVALID_ARG);
    assert_non_null(strstr(x.d.message, "image"));
    const rpl_constraint_edit soft = {3, 0, 1.5, {0, 0, 0}, NULL, 0, NULL, 0};
    assert_int_equal(rpl_editor_add_constraint(x.ed, s, &soft, &x.d), RPL_ERR_INVALID_ARG);
    uint32_t nb, ng, nc;
    rpl_edit_set_counts(s, &nb, &ng, &nc);
    assert_int_equal(nb + ng + nc, 0);
    /* a script error names the script, the edit and the member */
    static const char bad[] = "{\"edits\": [{\"type\": \"drag\", \"vertex\": 1, \"level\": 40,"
                              " \"offset\": [0, 0, 1]}]}";
    assert_int_equal(rpl_edit_set_parse(s, x.ed, bad, strlen(bad), "e.json", &x.d),
                     RPL_ERR_FORMAT);
    assert_non_null(strstr(x.d.message, "e.json: edits[0] (drag): 'level' 40 out of range"));
    static const char syntax[] = "{\"edits\": [\n  {\"type\": \"band\" \"gains\": [1]}]}";
    assert_int_equal(rpl_edit_set_parse(s, x.ed, syntax, strlen(syntax), "e.json", &x.d),
                     RPL_ERR_FORMAT);
    assert_int_equal(x.d.line, 2);
    /* an edit that leaves the float range names the frame and the vertex */
    const rpl_drag_edit huge = {0, 5, 0, {0, 0, 1e300}, NULL, 0};
    assert_int_equal(rpl_editor_add_drag(x.ed, s, &huge, &x.d), RPL_OK);
    float *out = malloc(sizeof(float) * 3 * x.a.mesh.nverts);
    assert_non_null(out);
    assert_int_equal(rpl_editor_edit_frame(x.ed, s, 2, out, &x.d), RPL_ERR_NONFINITE);
    assert_int_equal(x.d.frame, 2);
    assert_true(x.d.vertex >= 0);
    assert_non_null(strstr(x.d.message, "frame 2, vertex"));
    assert_int_equal(rpl_editor_edit_frame(x.ed, s, 8, out, &x.d), RPL_ERR_RANGE);
    free(out);
    rpl_edit_set_destroy(&s);
    teardown_api(&x);

    /* texture-coordinate areas need texture coordinates */
    rpl_anim g2;
    assert_int_equal(synth_grid(&g2, 16, 12, 8), RPL_OK);
    rpl_mesh bare = g2.mesh;
    bare.uvs = NULL;
    bare.tri_uvs = NULL;
    bare.nuvs = 0;
    setup_api(&x, &bare);
    assert_int_equal(rpl_edit_set_create(&s), RPL_OK);
    rpl_brush_edit br;
    memset(&br, 0, sizeof br);
    br.area.use_uv = 1;
    br.area.uv[2] = br.area.uv[3] = 1;
    br.along_normal = 1;
    br.amount = 0.1;
    assert_int_equal(rpl_editor_add_brush(x.ed, s, &br, &x.d), RPL_ERR_UNSUPPORTED);
    assert_non_null(strstr(x.d.message, "texture coordinates"));
    rpl_edit_set_destroy(&s);
    teardown_api(&x);
    rpl_anim_free(&g2);
    /* blocks of another mesh */
    setup_api(&x, NULL);
    rpl_anim other;
    assert_int_equal(synth_grid(&other, 8, 8, 8), RPL_OK);
    rpl_editor *ed2 = NULL;
    assert_int_equal(rpl_editor_create(&ed2, &other.mesh, other.frames, other.nframes, x.b,
                                       NULL, &x.d), RPL_ERR_MISMATCH);
    assert_null(ed2);
    rpl_anim_free(&other);
    teardown_api(&x);
}

/* Decodes stream into a (frames, connectivity) and its block hierarchies into b. */
static void decode_with_blocks(const uint8_t *stream, size_t size, rpl_anim *a,
                               rpl_edit_blocks *b)
{
    rpl_decoder *dec = NULL;
    assert_int_equal(rpl_decoder_create(&dec, NULL), RPL_OK);
    rpl_in_buffer in = {stream, size, 0};
    assert_int_equal(rpl_decoder_push(dec, &in), RPL_OK);
    rpl_decoder_info info;
    assert_int_equal(rpl_decoder_get_info(dec, &info), RPL_OK);
    memset(a, 0, sizeof *a);
    a->mesh.nverts = info.vertices;
    a->mesh.ntris = info.triangles;
    a->mesh.tris = malloc(sizeof(uint32_t) * 3 * info.triangles);
    a->frames = malloc(sizeof(float) * 3 * (size_t)info.vertices * info.frames);
    assert_non_null(a->mesh.tris);
    assert_non_null(a->frames);
    memcpy(a->mesh.tris, info.tris, sizeof(uint32_t) * 3 * info.triangles);
    const size_t fs = 3 * (size_t)info.vertices;
    for (uint32_t f = 0; f < info.frames; f++) {
        int st;
        while ((st = rpl_decoder_decode_frame(dec, a->frames + fs * f, 12, fs * 4)) ==
               RPL_NEED_INPUT)
            assert_true(rpl_decoder_push(dec, &in) >= 0);
        assert_int_equal(st, RPL_OK);
        rpl_diag d;
        assert_int_equal(rpl_edit_blocks_add_decoded(b, dec, &d), RPL_OK);
    }
    a->nframes = info.frames;
    rpl_decoder_destroy(&dec);
}

/* A stream coded on the time-varying hierarchy: its blocks are the plan's, and an identity
 * edit on them gives the decoded frames back. */
static void test_decoded_blocks(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_morph(&a, 12, 24, 16), RPL_OK);
    rpl_edit_hierarchy_params hp;
    rpl_edit_hierarchy_default_params(&hp);
    hp.adapt.hierarchy = RPL_HIERARCHY_ADAPTIVE;
    hp.adapt.block_threshold = 0.001;
    hp.adapt.min_block = 2;
    hp.adapt.adapt_first_level = 0;
    hp.adapt.block_trial = 0; /* the stream takes every planned block */
    rpl_diag d;
    rpl_edit_blocks *planned = NULL, *decoded = NULL;
    if (rpl_edit_blocks_build(&planned, &a.mesh, a.frames, a.nframes, &hp, &d))
        fail_msg("blocks: %s", d.message);
    assert_true(rpl_edit_blocks_count(planned) > 1);
    uint8_t *stream = NULL;
    size_t size = 0;
    if (rpl_encode_anim(&a, &hp.adapt, &stream, &size, NULL, &d))
        fail_msg("encode: %s", d.message);
    assert_int_equal(rpl_edit_blocks_create(&decoded), RPL_OK);
    rpl_anim dec;
    decode_with_blocks(stream, size, &dec, decoded);
    assert_int_equal(rpl_edit_blocks_count(decoded), rpl_edit_blocks_count(planned));
    for (uint32_t i = 0; i < rpl_edit_blocks_count(decoded); i++) {
        uint32_t f0, f1, l0, l1;
        assert_int_equal(rpl_edit_blocks_get(planned, i, &f0, &l0), RPL_OK);
        assert_int_equal(rpl_edit_blocks_get(decoded, i, &f1, &l1), RPL_OK);
        assert_int_equal(f0, f1);
        assert_int_equal(l0, l1);
    }
    assert_int_equal(rpl_edit_blocks_get(decoded, 999, NULL, NULL), RPL_ERR_RANGE);
    rpl_editor *ed = NULL;
    rpl_editor_params ep;
    rpl_editor_default_params(&ep);
    ep.basis_smoothing = 2;
    if (rpl_editor_create(&ed, &dec.mesh, dec.frames, dec.nframes, decoded, &ep, &d))
        fail_msg("editor: %s", d.message);
    rpl_edit_set *s = NULL;
    assert_int_equal(rpl_edit_set_create(&s), RPL_OK);
    float *out = malloc(sizeof(float) * 3 * (size_t)dec.mesh.nverts * dec.nframes);
    assert_non_null(out);
    assert_int_equal(rpl_editor_edit_all(ed, s, out, NULL, NULL, &d), RPL_OK);
    double err = 0;
    for (size_t i = 0; i < 3 * (size_t)dec.mesh.nverts * dec.nframes; i++)
        err = fmax(err, fabs(out[i] - dec.frames[i]));
    assert_true(err < 1e-5);
    rpl_editor_stats es;
    rpl_editor_get_stats(ed, &es);
    assert_true(es.bases_used > es.frames_edited); /* smoothing over the block starts */
    free(out);
    free(stream);
    rpl_edit_set_destroy(&s);
    rpl_editor_destroy(&ed);
    rpl_edit_blocks_destroy(&planned);
    rpl_edit_blocks_destroy(&decoded);
    rpl_anim_free(&dec);
    rpl_anim_free(&a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_code_equals_script),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_decoded_blocks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
