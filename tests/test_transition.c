/* Hierarchy transitions (common/transition.h, encode/transition_write.c): coding the
 * difference between two hierarchies of one mesh and decoding it back exactly, on a closed
 * sphere and an open grid; the identity transition's size; hostile payloads (every
 * truncation, byte flips) give an error or a structurally valid hierarchy, never a crash,
 * whose topology the decoder's checked pyramid build and rpl_hierarchy_validate() judge
 * alike. The target
 * hierarchies are rpl_decimate()'s on a strongly deformed frame, which share the level sizes
 * and differ almost everywhere (many removed and added representatives, escapes). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/io.h>

#include "common/hierarchy.h"
#include "common/pyramid.h"
#include "common/transition.h"
#include "encode/decimate.h"
#include "encode/payload_write.h"
#include "synth.h"

typedef struct pair {
    rpl_anim a;
    rpl_hierarchy h0, h1; /* on frame 0; on the deformed frame */
} pair;

/* Stretches x threefold and adds bumps: the decimation of the result clusters differently. */
static void deform(float *xyz, uint32_t nv)
{
    for (uint32_t v = 0; v < nv; v++) {
        float *p = xyz + 3 * (size_t)v;
        double b = 0.15 * sin(7.0 * p[0]) * cos(5.0 * p[1]);
        p[0] = (float)(3.0 * p[0] + b);
        p[2] = (float)(p[2] * (1.0 + b));
    }
}

static void make_pair(pair *P, int grid)
{
    memset(P, 0, sizeof *P);
    assert_int_equal(grid ? synth_grid(&P->a, 24, 24, 1) : synth_sphere(&P->a, 20, 28, 1),
                     RPL_OK);
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    const uint32_t nv = P->a.mesh.nverts, nt = P->a.mesh.ntris;
    assert_int_equal(rpl_decimate(&P->h0, P->a.mesh.tris, nt, nv, P->a.frames, &dp, NULL, NULL),
                     RPL_OK);
    float *x = malloc(sizeof(float) * 3 * nv);
    assert_non_null(x);
    memcpy(x, P->a.frames, sizeof(float) * 3 * nv);
    deform(x, nv);
    assert_int_equal(rpl_decimate(&P->h1, P->a.mesh.tris, nt, nv, x, &dp, NULL, NULL), RPL_OK);
    free(x);
    assert_int_equal(P->h0.nlevels, P->h1.nlevels);
    int differ = 0;
    for (uint32_t k = 0; k < P->h0.nlevels; k++) {
        assert_int_equal(P->h0.levels[k].nverts, P->h1.levels[k].nverts);
        if (k)
            differ |= memcmp(P->h0.levels[k].vid, P->h1.levels[k].vid,
                             sizeof(uint32_t) * P->h0.levels[k].nverts) != 0;
    }
    assert_true(differ); /* the test needs removed and added representatives */
}

static void free_pair(pair *P)
{
    rpl_hierarchy_free(&P->h0);
    rpl_hierarchy_free(&P->h1);
    rpl_anim_free(&P->a);
}

static void round_trip(const rpl_hierarchy *from, const rpl_hierarchy *to, size_t *bytes)
{
    uint8_t *buf = NULL;
    size_t n = 0;
    assert_int_equal(rpl_transition_write(from, to, &buf, &n), RPL_OK);
    rpl_hierarchy back;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    assert_int_equal(rpl_transition_decode(from, buf, n, &back, NULL, &dg), RPL_OK);
    assert_true(rpl_hierarchy_equal(&back, to));
    rpl_hierarchy_free(&back);
    free(buf);
    *bytes = n;
}

static void check_pair(int grid)
{
    pair P;
    make_pair(&P, grid);
    size_t fwd, bwd, same;
    round_trip(&P.h0, &P.h1, &fwd);
    round_trip(&P.h1, &P.h0, &bwd);
    round_trip(&P.h0, &P.h0, &same);
    print_message("# %s: %u vertices, %u levels: transition %zu / %zu bytes, identity %zu\n",
                  grid ? "grid" : "sphere", P.h0.levels[0].nverts, P.h0.nlevels, fwd, bwd, same);
    /* the identity costs a bin per level: a few bytes */
    assert_true(same <= 4);
    /* a full re-clustering is still below the explicit form (4 bytes per vertex and level) */
    assert_true(fwd < 4 * (size_t)P.h0.levels[0].nverts);
    free_pair(&P);
}

static void test_sphere(void **state)
{
    (void)state;
    check_pair(0);
}

static void test_grid(void **state)
{
    (void)state;
    check_pair(1);
}

/* Decodes a damaged payload: an error, or a structurally valid hierarchy with from's level
 * sizes, whose topology rpl_hierarchy_validate() and the decoder's check
 * (rpl_pyramid_build_checked()) judge alike: valid (accepted), or RPL_ERR_FORMAT with the
 * same message (invalid). */
static void decode_hostile(const rpl_hierarchy *from, const uint8_t *buf, size_t n,
                           unsigned *accepted, unsigned *invalid, unsigned *refused)
{
    rpl_hierarchy h;
    int st = rpl_transition_decode(from, buf, n, &h, NULL, NULL);
    if (st == RPL_OK) {
        assert_int_equal(rpl_hierarchy_check_structure(&h, NULL), RPL_OK);
        assert_int_equal(h.nlevels, from->nlevels);
        for (uint32_t k = 0; k < h.nlevels; k++)
            assert_int_equal(h.levels[k].nverts, from->levels[k].nverts);
        rpl_diag dv, dp;
        rpl_diag_clear(&dv);
        rpl_diag_clear(&dp);
        int sv = rpl_hierarchy_validate(&h, &dv);
        rpl_pyramid_params pp;
        rpl_pyramid_default_params(&pp);
        pp.wavelet_only = 1;
        float *ref = calloc(3 * (size_t)h.levels[0].nverts, sizeof(float));
        assert_non_null(ref);
        rpl_pyramid p;
        int sp = rpl_pyramid_build_checked(&p, NULL, &h, ref, &pp, &dp);
        assert_int_equal(sv, sp);
        assert_string_equal(dv.message, dp.message);
        if (sv == RPL_OK) {
            ++*accepted;
            rpl_pyramid_free(&p);
        } else {
            assert_int_equal(sv, RPL_ERR_FORMAT);
            ++*invalid;
        }
        free(ref);
        rpl_hierarchy_free(&h);
    } else {
        assert_true(st == RPL_ERR_FORMAT || st == RPL_ERR_TRUNCATED);
        ++*refused;
    }
}

/* Every truncation and a flip of every byte (three patterns): an error, or a hierarchy that
 * passes rpl_hierarchy_validate(). */
static void test_hostile(void **state)
{
    (void)state;
    pair P;
    make_pair(&P, 0);
    uint8_t *buf = NULL;
    size_t n = 0;
    assert_int_equal(rpl_transition_write(&P.h0, &P.h1, &buf, &n), RPL_OK);
    uint8_t *c = malloc(n);
    assert_non_null(c);
    unsigned accepted = 0, invalid = 0, refused = 0;
    for (size_t len = 0; len < n; len++)
        decode_hostile(&P.h0, buf, len, &accepted, &invalid, &refused);
    static const uint8_t pat[3] = {0x01, 0x80, 0xff};
    for (size_t i = 0; i < n; i++)
        for (int p = 0; p < 3; p++) {
            memcpy(c, buf, n);
            c[i] ^= pat[p];
            decode_hostile(&P.h0, c, n, &accepted, &invalid, &refused);
        }
    print_message("# hostile: %u refused, %u decoded to an invalid topology, %u accepted "
                  "(valid)\n", refused, invalid, accepted);
    assert_true(refused > 0);
    free(c);
    free(buf);
    free_pair(&P);
}

static void test_args(void **state)
{
    (void)state;
    pair P;
    make_pair(&P, 1);
    uint8_t *buf;
    size_t n;
    assert_int_equal(rpl_transition_write(NULL, &P.h1, &buf, &n), RPL_ERR_INVALID_ARG);
    /* a hierarchy with other level sizes is not a transition target */
    rpl_hierarchy other;
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    dp.remove_fraction = 0.5;
    assert_int_equal(rpl_decimate(&other, P.a.mesh.tris, P.a.mesh.ntris, P.a.mesh.nverts,
                                  P.a.frames, &dp, NULL, NULL),
                     RPL_OK);
    assert_int_equal(rpl_transition_write(&P.h0, &other, &buf, &n), RPL_ERR_INVALID_ARG);
    rpl_hierarchy_free(&other);
    free_pair(&P);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere),
        cmocka_unit_test(test_grid),
        cmocka_unit_test(test_hostile),
        cmocka_unit_test(test_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
