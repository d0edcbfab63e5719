/* `ripple decode --level K` against the library: the coarse mesh it writes (OBJ, PC2, MDD,
 * OBJ sequence) has rpl_decoder_get_level()'s topology, its --level-ids are the level's input
 * vertex ids, and every position is, bit for bit, the full decode's position of the same
 * vertex (wavelet mode: the even vertices do not move below their level); with --first /
 * --count, beyond the coarsest level, on a renumbered stream (input and stream order), and on
 * an adaptive stream whose level meshes change with the blocks (an OBJ sequence follows them,
 * a PC2 refuses them naming the frame, each block's frames decode apart). `ripple info` lists
 * the levels. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/decoder.h>
#include <ripple/encoder.h>
#include <ripple/io.h>

#include "support.h"
#include "synth.h"

static char *dir;
static test_output io;

#define run(...) test_run_ripple(dir, &io, 1, __VA_ARGS__)
#define json_number(key) test_json_number(io.out, key)

/* A stream written to dir/name and what the library says of it. */
typedef struct stream {
    uint8_t *data;
    size_t size;
    uint32_t nv, nf, levels;
    float *rec; /* the full decode, every frame, in the input's vertex order */
} stream;

/* Encodes a (freed) with p into dir/name; the closed loop's reconstruction is the full
 * decode's positions (test_codec checks that). */
static void make_stream(stream *s, rpl_anim *a, rpl_encoder_params *p, const char *name)
{
    memset(s, 0, sizeof *s);
    s->nv = a->mesh.nverts;
    s->nf = a->nframes;
    s->rec = malloc(sizeof(float) * 3 * (size_t)s->nv * s->nf);
    assert_non_null(s->rec);
    p->reconstruction = s->rec;
    rpl_encode_stats es;
    assert_int_equal(rpl_encode_anim(a, p, &s->data, &s->size, &es, NULL), RPL_OK);
    s->levels = es.levels;
    char *path = test_join(dir, name);
    assert_int_equal(test_write_file(path, s->data, s->size), 0);
    free(path);
    rpl_anim_free(a);
}

static void stream_free(stream *s)
{
    free(s->data);
    free(s->rec);
}

/* The library's level `level` of every frame: one decoder pass, get_level after each frame. */
typedef struct lib_level {
    uint32_t nv; /* the stream's vertices (the frame buffer's) */
    rpl_decoder *d;
    rpl_in_buffer in;
    float *xyz;
    rpl_decoder_info info;
} lib_level;

static void lib_open(lib_level *l, const stream *s, uint32_t level)
{
    rpl_decoder_params dp;
    rpl_decoder_default_params(&dp);
    dp.level = level;
    assert_int_equal(rpl_decoder_create(&l->d, &dp), RPL_OK);
    l->in = (rpl_in_buffer){s->data, s->size, 0};
    l->nv = s->nv;
    l->xyz = malloc(12 * (size_t)s->nv);
}

/* The next frame at the decoder's level; li its level mesh (info filled too). */
static void lib_next(lib_level *l, uint32_t level, rpl_level_info *li)
{
    rpl_frame_out o = {.xyz = l->xyz, .xyz_stride = 12, .xyz_capacity = 12 * (size_t)l->nv};
    for (;;) {
        int st = rpl_decoder_read_frame(l->d, &o);
        if (st == RPL_OK)
            break;
        assert_int_equal(st, RPL_NEED_INPUT);
        assert_true(l->in.pos < l->in.size);
        assert_true(rpl_decoder_push(l->d, &l->in) >= 0);
    }
    assert_int_equal(rpl_decoder_get_info(l->d, &l->info), RPL_OK);
    assert_int_equal(rpl_decoder_get_level(l->d, level, li), RPL_OK);
    assert_int_equal(o.vertices, li->vertices);
}

static void lib_close(lib_level *l)
{
    rpl_decoder_destroy(&l->d);
    free(l->xyz);
}

/* Reads a --level-ids file: the '#' line, then n ids (n must match). */
static uint32_t *read_ids(const char *name, uint32_t n)
{
    char *path = test_join(dir, name);
    size_t len = 0;
    char *t = test_read_file(path, &len);
    free(path);
    assert_non_null(t);
    assert_true(t[0] == '#');
    char *p = strchr(t, '\n');
    assert_non_null(p);
    uint32_t *ids = malloc(sizeof(uint32_t) * (n ? n : 1)), k = 0;
    for (char *e; *++p; p = e) {
        unsigned long v = strtoul(p, &e, 10);
        assert_true(e > p && *e == '\n');
        assert_true(k < n);
        ids[k++] = (uint32_t)v;
    }
    assert_int_equal(k, n);
    free(t);
    return ids;
}

/* The input id of the level's vertex i (li's order). */
static uint32_t input_id(const lib_level *l, const rpl_level_info *li, uint32_t i)
{
    const uint32_t s = li->vids ? li->vids[i] : i;
    return l->info.vertex_ids ? l->info.vertex_ids[s] : s;
}

/* Checks frame f of an output (mesh m, positions xyz, ids) against the library's level mesh
 * li and the full decode: the same triangles in input ids, the level's vertices in the input's
 * order (input_order) or the stream's, each at the full decode's position bit for bit. */
static void check_frame(const stream *s, const lib_level *l, const rpl_level_info *li,
                        const rpl_mesh *m, const float *xyz, const uint32_t *ids, uint32_t f,
                        int input_order)
{
    assert_int_equal(m->nverts, li->vertices);
    assert_int_equal(m->ntris, li->triangles);
    for (uint32_t j = 0; j < m->nverts; j++) {
        assert_true(ids[j] < s->nv);
        if (input_order)
            assert_true(j == 0 || ids[j - 1] < ids[j]);
        else
            assert_int_equal(ids[j], input_id(l, li, j));
        assert_memory_equal(xyz + 3 * (size_t)j, s->rec + 3 * ((size_t)s->nv * f + ids[j]), 12);
    }
    for (size_t k = 0; k < 3 * (size_t)m->ntris; k++) {
        assert_true(m->tris[k] < m->nverts);
        assert_int_equal(ids[m->tris[k]], input_id(l, li, li->tris[k]));
    }
}

/* Checks a PC2 / MDD output (its sibling OBJ, the ids file) of frames first .. first + n - 1
 * at level `level` (the library clamps it to the coarsest); hold: every frame has frame
 * first's level mesh (a one-mesh output of a level mesh that changes). */
static void check_cache_held(const stream *s, uint32_t level, const char *cache,
                             const char *obj, const char *ids_name, uint32_t first, uint32_t n,
                             int input_order, int hold)
{
    char *path = test_join(dir, cache), *mesh = test_join(dir, obj);
    rpl_read_opts ro;
    memset(&ro, 0, sizeof ro);
    ro.mesh_path = mesh;
    rpl_anim a;
    rpl_diag dg;
    assert_int_equal(rpl_anim_load(&a, path, &ro, &dg), RPL_OK);
    assert_int_equal(a.nframes, n);
    const uint32_t want = level < s->levels ? level : s->levels - 1;
    uint32_t *ids = read_ids(ids_name, a.mesh.nverts);
    lib_level l;
    lib_open(&l, s, want);
    rpl_level_info held;
    uint32_t *vids = NULL, *tris = NULL;
    for (uint32_t f = 0; f < first + n; f++) {
        rpl_level_info li;
        lib_next(&l, want, &li);
        if (hold && f == first) { /* a copy: li's arrays live until the next push */
            held = li;
            vids = malloc(sizeof(uint32_t) * li.vertices);
            tris = malloc(sizeof(uint32_t) * 3 * li.triangles);
            for (uint32_t i = 0; i < li.vertices; i++)
                vids[i] = li.vids ? li.vids[i] : i;
            memcpy(tris, li.tris, sizeof(uint32_t) * 3 * li.triangles);
            held.vids = vids;
            held.tris = tris;
        }
        if (f >= first)
            check_frame(s, &l, hold ? &held : &li, &a.mesh,
                        a.frames + 3 * (size_t)a.mesh.nverts * (f - first), ids, f, input_order);
    }
    lib_close(&l);
    free(vids);
    free(tris);
    free(ids);
    rpl_anim_free(&a);
    free(path);
    free(mesh);
}

/* A static hierarchy with keyframes: every level to PC2 and its ids; beyond the coarsest the
 * coarsest's bytes; a range to MDD; a single frame to OBJ; ripple info's levels. */
static void check_cache(const stream *s, uint32_t level, const char *cache, const char *obj,
                        const char *ids_name, uint32_t first, uint32_t n, int input_order)
{
    check_cache_held(s, level, cache, obj, ids_name, first, n, input_order, 0);
}

static void test_static_levels(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 24, 40, 9), RPL_OK);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = 2e-3;
    p.keyframe_interval = 4;
    stream s;
    make_stream(&s, &a, &p, "ball.rpl");
    assert_true(s.levels >= 3);
    for (uint32_t k = 1; k <= s.levels; k++) {
        assert_int_equal(run("decode ball.rpl --level %u -o l%u.pc2 --level-ids l%u.ids -f -q",
                             k, k, k), 0);
        char cache[32], obj[32], ids[32];
        snprintf(cache, sizeof cache, "l%u.pc2", k);
        snprintf(obj, sizeof obj, "l%u.obj", k);
        snprintf(ids, sizeof ids, "l%u.ids", k);
        check_cache(&s, k, cache, obj, ids, 0, s.nf, 1);
    }
    /* beyond the coarsest: the coarsest (the library's rule), byte for byte */
    assert_int_equal(run("decode ball.rpl --level 99 -o l99.pc2 --level-ids l99.ids -f --json"),
                     0);
    assert_int_equal((uint32_t)json_number("level"), s.levels - 1);
    assert_int_equal((uint32_t)json_number("levels"), s.levels);
    char name[32];
    snprintf(name, sizeof name, "l%u.pc2", s.levels - 1);
    test_assert_same_files(dir, "l99.pc2", name);
    snprintf(name, sizeof name, "l%u.obj", s.levels - 1);
    test_assert_same_files(dir, "l99.obj", name);
    /* a range across a keyframe, to MDD, under a memory cap; one frame to a single OBJ */
    assert_int_equal(run("decode ball.rpl --level 1 --first 3 --count 4 -o r.mdd "
                         "--level-ids r.ids --max-memory 64M -q"), 0);
    check_cache(&s, 1, "r.mdd", "r.obj", "r.ids", 3, 4, 1);
    assert_int_equal(run("decode ball.rpl --level 2 --first 6 --count 1 -o one.obj "
                         "--level-ids one.ids -q"), 0);
    check_cache(&s, 2, "one.obj", "one.obj", "one.ids", 6, 1, 1);
    /* --level 0 is the full decode; its ids are the identity */
    assert_int_equal(run("decode ball.rpl -o full.pc2 -q"), 0);
    assert_int_equal(run("decode ball.rpl --level 0 -o l0.pc2 --level-ids l0.ids -q"), 0);
    test_assert_same_files(dir, "l0.pc2", "full.pc2");
    uint32_t *ids = read_ids("l0.ids", s.nv);
    for (uint32_t v = 0; v < s.nv; v++)
        assert_int_equal(ids[v], v);
    free(ids);
    /* ripple info lists every level as the library has it */
    assert_int_equal(run("info ball.rpl --json"), 0);
    assert_int_equal((uint32_t)json_number("levels"), s.levels);
    lib_level l;
    lib_open(&l, &s, 0);
    rpl_level_info li;
    lib_next(&l, 0, &li);
    const char *at = strstr(io.out, "\"level_list\"");
    assert_non_null(at);
    for (uint32_t k = 0; k < s.levels; k++) {
        assert_int_equal(rpl_decoder_get_level(l.d, k, &li), RPL_OK);
        char want[96];
        snprintf(want, sizeof want, "\"level\":%u,\"vertices\":%u,\"triangles\":%u,", k,
                 li.vertices, li.triangles);
        at = strstr(at, want);
        if (!at)
            fail_msg("info --json does not say %s: %s", want, io.out);
    }
    lib_close(&l);
    assert_int_equal(run("info ball.rpl"), 0);
    assert_non_null(strstr(io.out, "level of detail"));
    stream_free(&s);
}

/* A renumbered stream: the level's vertices in the input's order (default) or the stream's
 * (--stream-order), the ids the input's either way. */
static void test_renumbered(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 16, 24, 5), RPL_OK);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = 2e-3;
    p.mesh_order = RPL_MESH_ORDER_RENUMBER;
    stream s;
    make_stream(&s, &a, &p, "renum.rpl");
    assert_int_equal(run("info renum.rpl --json"), 0);
    assert_true(strstr(io.out, "\"renumbered\":true") != NULL);
    assert_int_equal(run("decode renum.rpl --level 1 -o in.pc2 --level-ids in.ids -q"), 0);
    check_cache(&s, 1, "in.pc2", "in.obj", "in.ids", 0, s.nf, 1);
    assert_int_equal(run("decode renum.rpl --level 1 --stream-order -o st.pc2 "
                         "--level-ids st.ids -q"), 0);
    check_cache(&s, 1, "st.pc2", "st.obj", "st.ids", 0, s.nf, 0);
    stream_free(&s);
}

/* An adaptive hierarchy whose level meshes change with the blocks: an OBJ sequence has each
 * frame's level mesh; a PC2 (one mesh) holds the first frame's level mesh over every frame,
 * from full decodes, bit for bit (also from a --first inside the stream); the frames of each
 * mesh decode to PC2 apart as well. */
static void test_adaptive(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_morph(&a, 16, 24, 14), RPL_OK);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = 2e-3;
    p.hierarchy = RPL_HIERARCHY_ADAPTIVE;
    p.block_trial = 0; /* every proposed block: the level meshes change */
    p.block_threshold = 0.01;
    p.min_block = 2;
    p.adapt_first_level = 0;
    stream s;
    make_stream(&s, &a, &p, "morph.rpl");
    assert_true(s.levels >= 2);
    /* the frames where level 1's mesh changes, from the library */
    uint32_t change = 0, next = s.nf;
    {
        lib_level l;
        lib_open(&l, &s, 1);
        rpl_level_info li;
        uint32_t gen = 0;
        for (uint32_t f = 0; f < s.nf; f++) {
            lib_next(&l, 1, &li);
            if (f > 0 && li.generation != gen) {
                if (!change)
                    change = f;
                else if (next == s.nf)
                    next = f;
            }
            gen = li.generation;
        }
        lib_close(&l);
    }
    print_message("# adaptive: %u levels, level 1 changes at frames %u and %u\n", s.levels,
                  change, next);
    assert_true(change > 0);
    /* one mesh per output: frame 0's level mesh held over every frame */
    assert_int_equal(run("decode morph.rpl --level 1 -o m.pc2 --level-ids m.ids --json"), 0);
    assert_int_equal((uint32_t)json_number("held_from"), change);
    check_cache_held(&s, 1, "m.pc2", "m.obj", "m.ids", 0, s.nf, 1, 1);
    assert_int_equal(run("decode morph.rpl --level 1 --first 1 -o m1.mdd --level-ids m1.ids -q"),
                     0);
    check_cache_held(&s, 1, "m1.mdd", "m1.obj", "m1.ids", 1, s.nf - 1, 1, 1);
    /* an OBJ sequence: each frame's own level mesh */
    assert_int_equal(run("decode morph.rpl --level 1 -o 'seq_%%03d.obj' --json"), 0);
    assert_true(json_number("mesh_changes") >= 1);
    lib_level l;
    lib_open(&l, &s, 1);
    for (uint32_t f = 0; f < s.nf; f++) {
        rpl_level_info li;
        lib_next(&l, 1, &li);
        char name[32];
        snprintf(name, sizeof name, "seq_%03u.obj", f);
        char *path = test_join(dir, name);
        rpl_anim fa;
        rpl_diag dg;
        assert_int_equal(rpl_anim_load(&fa, path, NULL, &dg), RPL_OK);
        uint32_t *ids = malloc(sizeof(uint32_t) * li.vertices);
        for (uint32_t i = 0; i < li.vertices; i++) /* the input's order: sorted input ids */
            ids[i] = input_id(&l, &li, i);
        check_frame(&s, &l, &li, &fa.mesh, fa.frames, ids, f, 1);
        free(ids);
        rpl_anim_free(&fa);
        free(path);
    }
    lib_close(&l);
    /* the frames of each mesh apart, to PC2 with their ids */
    assert_int_equal(run("decode morph.rpl --level 1 --count %u -o a.pc2 --level-ids a.ids -q",
                         change), 0);
    check_cache(&s, 1, "a.pc2", "a.obj", "a.ids", 0, change, 1);
    assert_int_equal(run("decode morph.rpl --level 1 --first %u --count %u -o b.pc2 "
                         "--level-ids b.ids -q", change, next - change), 0);
    check_cache(&s, 1, "b.pc2", "b.obj", "b.ids", change, next - change, 1);
    /* the info lists the levels over the meshes */
    assert_int_equal(run("info morph.rpl --json"), 0);
    assert_true(json_number("level_meshes") >= 2);
    stream_free(&s);
}

/* Bad --level values and --level-ids names are usage errors (exit 2), before any output. */
static void test_usage(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 8, 12, 2), RPL_OK);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    stream s;
    make_stream(&s, &a, &p, "small.rpl");
    assert_int_equal(test_run_ripple(dir, &io, 0, "decode small.rpl --level -1 -o u.pc2"), 2);
    assert_non_null(strstr(io.err, "--level needs a level"));
    assert_int_equal(test_run_ripple(dir, &io, 0, "decode small.rpl --level 2x -o u.pc2"), 2);
    assert_int_equal(test_run_ripple(dir, &io, 0,
                                     "decode small.rpl --level 1 -o u.pc2 --level-ids u.obj"),
                     2);
    assert_non_null(strstr(io.err, "is also the animation's output"));
    assert_int_equal(test_run_ripple(dir, &io, 0,
                                     "decode small.rpl --level 1 -o u.pc2 --level-ids small.rpl"),
                     2);
    assert_false(test_exists(dir, "u.pc2"));
    /* an existing ids file is kept without --force, before any work */
    char *keep = test_join(dir, "keep.ids");
    assert_int_equal(test_write_text(keep, "x\n"), 0);
    free(keep);
    assert_int_equal(test_run_ripple(dir, &io, 0,
                                     "decode small.rpl --level 1 -o u.pc2 --level-ids keep.ids"),
                     3);
    assert_false(test_exists(dir, "u.pc2"));
    stream_free(&s);
}

static int setup(void **state)
{
    (void)state;
    dir = test_scratch_dir("cli_level");
    return dir ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    test_remove_tree(dir);
    free(dir);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_static_levels),
        cmocka_unit_test(test_renumbered),
        cmocka_unit_test(test_adaptive),
        cmocka_unit_test(test_usage),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
