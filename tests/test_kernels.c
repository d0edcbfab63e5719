/* The kernel table (src/common/kernels.h), checkasm style: every kernel set this machine runs
 * (the C reference, the vector extensions at the baseline instruction set, AVX2) on the same
 * random inputs, compared bit for bit: the sweeps (with and without fixed parts, every
 * relaxation step kind), the start rows, the cluster copy, the detail add, the float
 * conversion with non-finite values, the frames and dequantised details of random vertex
 * subsets of several meshes with degenerate geometry that takes every fallback, whole
 * wavelet_only pyramids (analysis and synthesis, the codec's closed loop) and the decoder's
 * unit normals; the window encoder's forward transforms (encode/winforward.h) against
 * common/wintransform.h's rpl_win_forward() at every window length, and the window
 * decoder's residual trajectories and frame values (rpl_win_residual(), rpl_win_frame()
 * with each set's table) against their reference. The stride-4 C reference is also
 * compared with the stride-3 one, and the fourth double of every vertex must stay 0. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/frames.h"
#include "common/kernels.h"
#include "common/normals.h"
#include "common/pyramid.h"
#include "common/quant.h"
#include "common/sweep.h"
#include "common/topology.h"
#include "common/winmodel.h"
#include "common/coefmodel.h"
#include "encode/decimate.h"
#include "encode/encoder_internal.h"
#include "encode/measure.h"
#include "encode/rangeenc.h"
#include "encode/winforward.h"
#include "encode/winklt.h"
#include "synth.h"

/* The kernel sets to compare with the C reference: each one alone, then all (what the
 * library picks), restricted to what this CPU runs. */
static unsigned sets[4];
static unsigned nsets;

static void find_sets(void)
{
    nsets = 0;
    const unsigned have = rpl_cpu_flags();
    const unsigned want[] = {RPL_CPU_VEC, RPL_CPU_VEC | RPL_CPU_AVX2};
    for (unsigned i = 0; i < sizeof want / sizeof want[0]; i++)
        if ((want[i] & have) == want[i])
            sets[nsets++] = want[i];
}

static uint64_t rng_state;

static uint64_t rnd(void)
{
    /* xorshift64*: deterministic across platforms */
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 2685821657736338717ull;
}

static uint32_t rnd_below(uint32_t n)
{
    return (uint32_t)(rnd() % n);
}

/* A double in [-1, 1) times a power of two in [2^-e, 2^e]: varied exponents and signs. */
static double rnd_double(int e)
{
    double u = (double)(rnd() >> 11) / 9007199254740992.0 * 2.0 - 1.0;
    return ldexp(u, (int)rnd_below(2 * (uint32_t)e + 1) - e);
}

/* Positions in both layouts: 3 and 4 doubles per vertex (the fourth 0). */
static void fill_positions(double *x3, double *x4, uint32_t n, int e)
{
    for (uint32_t v = 0; v < n; v++) {
        for (int c = 0; c < 3; c++)
            x3[3 * (size_t)v + c] = x4[4 * (size_t)v + c] = rnd_double(e);
        x4[4 * (size_t)v + 3] = 0.0;
    }
}

/* x4 (stride 4) holds exactly x3 (stride 3), and every fourth double is 0. */
static void assert_same_layout(const double *x3, const double *x4, uint32_t n, const char *what)
{
    for (uint32_t v = 0; v < n; v++) {
        if (memcmp(x3 + 3 * (size_t)v, x4 + 4 * (size_t)v, 3 * sizeof(double)))
            fail_msg("%s: vertex %u differs (%.17g %.17g %.17g against %.17g %.17g %.17g)", what, v,
                     x3[3 * v], x3[3 * v + 1], x3[3 * v + 2], x4[4 * v], x4[4 * v + 1], x4[4 * v + 2]);
        if (x4[4 * (size_t)v + 3] != 0.0)
            fail_msg("%s: vertex %u's fourth double is %g", what, v, x4[4 * v + 3]);
    }
}

static void test_cpu_flags(void **state)
{
    (void)state;
    find_sets();
    unsigned f = rpl_cpu_flags();
    assert_int_equal(f & ~(unsigned)RPL_CPU_ALL, 0);
    printf("# kernel sets on this machine:%s%s\n", f & RPL_CPU_VEC ? " vec" : "",
           f & RPL_CPU_AVX2 ? " avx2" : "");
    /* a set the CPU has is installed: the table differs from the reference */
    rpl_kernels c, k;
    rpl_kernels_init(&c, 4, 0);
    for (unsigned i = 0; i < nsets; i++) {
        rpl_kernels_init(&k, 4, sets[i]);
        assert_true(k.frames_details != c.frames_details && k.to_float != c.to_float);
        /* σ's kernels only with AVX2 (the baseline vector set keeps the C sweeps) */
        if (sets[i] & RPL_CPU_AVX2)
            assert_true(k.sweep_run != c.sweep_run && k.start_run != c.start_run &&
                        k.win_residual != c.win_residual && k.win_values != c.win_values);
    }
    /* stride 3 has only the reference for positions; the window kernels any stride */
    rpl_kernels_init(&k, 3, RPL_CPU_ALL);
    assert_ptr_equal(k.sweep_run, rpl_sweep_run);
    assert_ptr_equal(k.frames_details, rpl_frames_details);
    rpl_kernels_init(&c, 4, RPL_CPU_ALL);
    assert_ptr_equal(k.win_residual, c.win_residual);
    assert_ptr_equal(k.win_values, c.win_values);
}

/* Random relaxation rows over nv vertices: each row 1..16 distinct other vertices in
 * increasing order, weights of varied sign and size. */
static void random_rows(rpl_relax_rows *r, uint32_t nv)
{
    r->start = malloc(sizeof(uint32_t) * (nv + 1));
    r->nbr = malloc(sizeof(uint32_t) * 17 * nv);
    r->w = malloc(sizeof(double) * 17 * nv);
    assert_true(r->start && r->nbr && r->w);
    uint32_t at = 0;
    uint8_t *in = calloc(nv, 1);
    assert_non_null(in);
    for (uint32_t v = 0; v < nv; v++) {
        r->start[v] = at;
        uint32_t len = 1 + rnd_below(16);
        in[(v + 1 + rnd_below(nv - 1)) % nv] = 1;
        for (uint32_t k = 1; k < len; k++) {
            uint32_t u = rnd_below(nv);
            if (u != v)
                in[u] = 1;
        }
        for (uint32_t u = 0; u < nv; u++)
            if (in[u]) {
                r->nbr[at] = u;
                r->w[at++] = rnd_double(3);
                in[u] = 0;
            }
    }
    r->start[nv] = at;
    free(in);
}

static void free_rows(rpl_relax_rows *r)
{
    free(r->start);
    free(r->nbr);
    free(r->w);
}

static void test_sweep_kernels(void **state)
{
    (void)state;
    find_sets();
    rng_state = 0x9E3779B97F4A7C15ull;
    for (int trial = 0; trial < 24; trial++) {
        const uint32_t nv = 5 + rnd_below(300);
        rpl_relax_rows rows;
        random_rows(&rows, nv);
        uint32_t *odd = malloc(sizeof(uint32_t) * nv), nodd = 0;
        uint8_t *fixed = malloc(nv);
        assert_true(odd && fixed);
        for (uint32_t v = 0; v < nv; v++) {
            fixed[v] = rnd_below(4) == 0;
            if (!fixed[v])
                odd[nodd++] = v;
        }
        const int with_fixed = trial % 2;
        rpl_sweep_plan p3, p4;
        assert_int_equal(rpl_sweep_plan_build(&p3, NULL, &rows, nv, odd, nodd, with_fixed ? fixed : NULL), RPL_OK);
        assert_int_equal(rpl_sweep_plan_build(&p4, NULL, &rows, nv, odd, nodd, with_fixed ? fixed : NULL), RPL_OK);
        assert_int_equal(rpl_sweep_plan_set_stride(&p4, 4), RPL_OK);
        assert_int_equal(rpl_sweep_plan_set_stride(&p4, 5), RPL_ERR_INVALID_ARG);
        {
            /* built at stride 4 (the pyramid's way): every array as built-then-set */
            rpl_sweep_plan pa;
            assert_int_equal(rpl_sweep_plan_build_at(&pa, NULL, &rows, nv, odd, nodd,
                                                     with_fixed ? fixed : NULL, 5),
                             RPL_ERR_INVALID_ARG);
            assert_int_equal(rpl_sweep_plan_build_at(&pa, NULL, &rows, nv, odd, nodd,
                                                     with_fixed ? fixed : NULL, 4),
                             RPL_OK);
            assert_int_equal(pa.stride, 4);
            assert_int_equal(pa.ngroups, p4.ngroups);
            assert_int_equal(pa.nwaves, p4.nwaves);
            assert_int_equal(pa.nbase, p4.nbase);
            const size_t ng = p4.ngroups, ne = (size_t)p4.gstart[ng] * RPL_SWEEP_LANES;
            assert_memory_equal(pa.gstart, p4.gstart, sizeof(uint32_t) * (ng + 1));
            if (ng) {
                assert_memory_equal(pa.vert, p4.vert, sizeof(uint32_t) * RPL_SWEEP_LANES * ng);
                assert_memory_equal(pa.voff, p4.voff, sizeof(uint32_t) * RPL_SWEEP_LANES * ng);
            }
            if (ne) {
                assert_memory_equal(pa.nbr, p4.nbr, sizeof(uint32_t) * ne);
                assert_memory_equal(pa.w, p4.w, sizeof(double) * ne);
            }
            if (p4.nbase) {
                const size_t nb = p4.bstart[p4.nbase];
                assert_memory_equal(pa.bvert, p4.bvert, sizeof(uint32_t) * p4.nbase);
                assert_memory_equal(pa.bstart, p4.bstart, sizeof(uint32_t) * (p4.nbase + 1));
                if (nb) {
                    assert_memory_equal(pa.bnbr, p4.bnbr, sizeof(uint32_t) * nb);
                    assert_memory_equal(pa.bw, p4.bw, sizeof(double) * nb);
                }
            }
            rpl_sweep_plan_free(&pa);
        }
        const double step = trial % 3 == 0 ? 1.0 : trial % 3 == 1 ? 1.3 : 0.7;
        double *x3 = malloc(sizeof(double) * 3 * nv), *b3 = malloc(sizeof(double) * 3 * nv);
        double *x4 = malloc(sizeof(double) * 4 * nv), *b4 = malloc(sizeof(double) * 4 * nv);
        double *y4 = malloc(sizeof(double) * 4 * nv), *c4 = malloc(sizeof(double) * 4 * nv);
        assert_true(x3 && b3 && x4 && b4 && y4 && c4);
        fill_positions(x3, x4, nv, 4);
        memset(b4, 0, sizeof(double) * 4 * nv);
        /* the reference at stride 3 and 4 */
        rpl_kernels ref;
        rpl_kernels_init(&ref, 4, 0);
        if (with_fixed) {
            rpl_sweep_base(&p3, x3, b3);
            ref.sweep_base(&p4, x4, b4);
        }
        memcpy(y4, x4, sizeof(double) * 4 * nv);
        for (int it = 0; it < 3; it++) {
            rpl_sweep_run(&p3, step, x3, with_fixed ? b3 : NULL);
            ref.sweep_run(&p4, step, x4, with_fixed ? b4 : NULL);
        }
        assert_same_layout(x3, x4, nv, "sweep, C stride 4");
        for (unsigned s = 0; s < nsets; s++) {
            rpl_kernels k;
            rpl_kernels_init(&k, 4, sets[s]);
            memcpy(c4, y4, sizeof(double) * 4 * nv);
            double *kb = b4 + 0; /* the base, recomputed by the set */
            double *kb2 = malloc(sizeof(double) * 4 * nv);
            assert_non_null(kb2);
            memset(kb2, 0, sizeof(double) * 4 * nv);
            if (with_fixed) {
                k.sweep_base(&p4, c4, kb2);
                for (uint32_t v = 0; v < nv; v++)
                    if (memcmp(kb + 4 * (size_t)v, kb2 + 4 * (size_t)v, 3 * sizeof(double)))
                        fail_msg("set %u: sweep base of vertex %u differs", sets[s], v);
            }
            for (int it = 0; it < 3; it++)
                k.sweep_run(&p4, step, c4, with_fixed ? kb2 : NULL);
            assert_same_layout(x3, c4, nv, "sweep, vector set");
            free(kb2);
        }
        rpl_sweep_plan_free(&p3);
        rpl_sweep_plan_free(&p4);
        free(x3);
        free(b3);
        free(x4);
        free(b4);
        free(y4);
        free(c4);
        free(odd);
        free(fixed);
        free_rows(&rows);
    }
}

static void test_start_kernels(void **state)
{
    (void)state;
    find_sets();
    rng_state = 12345;
    for (int trial = 0; trial < 16; trial++) {
        const uint32_t nv = 3 + rnd_below(200);
        rpl_relax_rows rows;
        random_rows(&rows, nv);
        /* a start plan of a random selection of the rows, in a random order: rows read
         * vertices moved before them */
        rpl_start_plan s;
        memset(&s, 0, sizeof s);
        s.stride = 3;
        s.vert = malloc(sizeof(uint32_t) * nv);
        s.start = malloc(sizeof(uint32_t) * (nv + 1));
        s.nbr = malloc(sizeof(uint32_t) * 16 * nv); /* rows repeat */
        s.w = malloc(sizeof(double) * 16 * nv);
        assert_true(s.vert && s.start && s.nbr && s.w);
        uint32_t at = 0;
        for (uint32_t i = 0; i < nv; i++) {
            uint32_t v = rnd_below(nv);
            if (rows.start[v] == rows.start[v + 1] || rnd_below(3) == 0)
                continue;
            s.vert[s.n] = v;
            s.start[s.n++] = at;
            for (uint32_t j = rows.start[v]; j < rows.start[v + 1]; j++) {
                s.nbr[at] = rows.nbr[j];
                s.w[at++] = rows.w[j];
            }
        }
        s.start[s.n] = at;
        double *x3 = malloc(sizeof(double) * 3 * nv), *x4 = malloc(sizeof(double) * 4 * nv);
        double *y4 = malloc(sizeof(double) * 4 * nv);
        assert_true(x3 && x4 && y4);
        fill_positions(x3, x4, nv, 2);
        memcpy(y4, x4, sizeof(double) * 4 * nv);
        rpl_start_run(&s, x3);
        s.stride = 4;
        rpl_kernels k;
        rpl_kernels_init(&k, 4, 0);
        k.start_run(&s, x4);
        assert_same_layout(x3, x4, nv, "start rows, C stride 4");
        for (unsigned i = 0; i < nsets; i++) {
            rpl_kernels_init(&k, 4, sets[i]);
            memcpy(x4, y4, sizeof(double) * 4 * nv);
            k.start_run(&s, x4);
            assert_same_layout(x3, x4, nv, "start rows, vector set");
        }
        rpl_start_plan_free(&s);
        free(x3);
        free(x4);
        free(y4);
        free_rows(&rows);
    }
}

/* The cluster copy (of every vertex, and of a list's), the detail add and the float
 * conversion (non-finite values included: the first bad vertex is the reference's). */
static void test_small_kernels(void **state)
{
    (void)state;
    find_sets();
    rng_state = 777;
    for (int trial = 0; trial < 20; trial++) {
        const uint32_t nc = 1 + rnd_below(50), nf = 1 + rnd_below(200);
        double *c3 = malloc(sizeof(double) * 3 * nc), *c4 = malloc(sizeof(double) * 4 * nc);
        double *f3 = malloc(sizeof(double) * 3 * nf), *f4 = malloc(sizeof(double) * 4 * nf);
        double *g3 = malloc(sizeof(double) * 3 * nf), *g4 = malloc(sizeof(double) * 4 * nf);
        double *h4 = malloc(sizeof(double) * 4 * nf);
        float *o3 = malloc(sizeof(float) * 3 * nf), *o4 = malloc(sizeof(float) * 3 * nf);
        uint32_t *parent = malloc(sizeof(uint32_t) * nf), *odd = malloc(sizeof(uint32_t) * nf);
        assert_true(c3 && c4 && f3 && f4 && g3 && g4 && h4 && o3 && o4 && parent && odd);
        fill_positions(c3, c4, nc, 130); /* large: some overflow float */
        fill_positions(g3, g4, nf, 130);
        uint32_t nodd = 0;
        for (uint32_t v = 0; v < nf; v++) {
            parent[v] = rnd_below(nc);
            if (rnd_below(2))
                odd[nodd++] = v;
        }
        if (trial % 4 == 1) /* a NaN, an infinity */
            c3[3 * rnd_below(nc) + rnd_below(3)] = NAN;
        if (trial % 4 == 2)
            c3[3 * rnd_below(nc) + rnd_below(3)] = -INFINITY;
        for (uint32_t v = 0; v < nc; v++)
            for (int c = 0; c < 3; c++)
                c4[4 * (size_t)v + c] = c3[3 * (size_t)v + c];
        const int small = trial % 2 == 0; /* within float range: the conversions are exact */
        if (small)
            for (uint32_t v = 0; v < nc; v++)
                for (int c = 0; c < 3; c++)
                    if (isfinite(c3[3 * (size_t)v + c])) {
                        c3[3 * (size_t)v + c] = ldexp(c3[3 * (size_t)v + c], -100);
                        c4[4 * (size_t)v + c] = c3[3 * (size_t)v + c];
                    }
        rpl_kernels r3, k;
        rpl_kernels_init(&r3, 3, 0);
        memset(f4, 0xFF, sizeof(double) * 4 * nf); /* the copy writes all four */
        r3.cluster(f3, c3, parent, NULL, nf);
        r3.add_details(f3, odd, nodd, g3);
        uint32_t bad3 = r3.to_float(f3, nf, o3);
        for (int pass = -1; pass < (int)nsets; pass++) {
            rpl_kernels_init(&k, 4, pass < 0 ? 0 : sets[pass]);
            memcpy(h4, f4, sizeof(double) * 4 * nf);
            k.cluster(h4, c4, parent, NULL, nf);
            k.add_details(h4, odd, nodd, g4);
            assert_same_layout(f3, h4, nf, pass < 0 ? "cluster + details, C stride 4" : "cluster + details, vector set");
            memset(o4, 0, sizeof(float) * 3 * nf);
            assert_int_equal(k.to_float(h4, nf, o4), bad3);
            assert_memory_equal(o3, o4, sizeof(float) * 3 * nf);
        }
        /* with a cluster list (rpl_start_plan's, increasing): its vertices copied, every
         * other byte untouched, by every set */
        for (int pass = -1; pass < (int)nsets; pass++) {
            rpl_kernels_init(&k, 4, pass < 0 ? 0 : sets[pass]);
            for (size_t i = 0; i < 4 * (size_t)nf; i++)
                h4[i] = -1.0 - (double)i;
            k.cluster(h4, c4, parent, odd, nodd);
            uint32_t j = 0;
            for (uint32_t v = 0; v < nf; v++) {
                const int listed = j < nodd && odd[j] == v;
                for (int c = 0; c < 4; c++) {
                    const double want = listed ? c4[4 * (size_t)parent[v] + c]
                                               : -1.0 - (double)(4 * (size_t)v + c);
                    assert_memory_equal(&h4[4 * (size_t)v + c], &want, sizeof want);
                }
                j += listed;
            }
        }
        free(c3);
        free(c4);
        free(f3);
        free(f4);
        free(g3);
        free(g4);
        free(h4);
        free(o3);
        free(o4);
        free(parent);
        free(odd);
    }
}

/* Frames and dequantised details of random vertex subsets: the batches (one kind and ring
 * length, four at a time) and the rest against the reference, on meshes whose geometry is
 * randomly perturbed, partly collapsed (normal fallbacks), flattened onto a line (tangent
 * fallbacks) or non-finite. */
static void check_frames(const rpl_topology *t, const double *x3, const double *x4, uint32_t *sel,
                         uint32_t nsel)
{
    rpl_frame_stencil s3, s4;
    assert_int_equal(rpl_frame_stencil_build(&s3, NULL, t, sel, nsel), RPL_OK);
    assert_int_equal(rpl_frame_stencil_build(&s4, NULL, t, sel, nsel), RPL_OK);
    assert_int_equal(rpl_frame_stencil_set_stride(&s4, 5), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_frame_stencil_set_stride(&s4, 4), RPL_OK);
    nsel = s3.nverts; /* (every vertex when sel is NULL) */
    /* every entry once in the batch order; batches of one kind and ring length */
    uint8_t *seen = calloc(nsel ? nsel : 1, 1);
    assert_non_null(seen);
    for (uint32_t i = 0; i < nsel; i++) {
        assert_true(s4.order[i] < nsel && !seen[s4.order[i]]);
        seen[s4.order[i]] = 1;
    }
    /* the batches, then the tail batches: each of one class; a tail batch's entries are the
     * next of order[4 nbatch .. nbatched), its last one repeated in the lanes after them */
    uint32_t at = 4 * s4.nbatch;
    for (uint32_t b = 0; b < s4.nbatch + s4.ntail; b++) {
        const uint32_t *e = b < s4.nbatch ? s4.order + 4 * b : s4.tail + 4 * (b - s4.nbatch);
        for (int l = 0; l < 4; l++) {
            assert_int_equal(s4.flags[e[l]], s4.flags[e[0]]);
            assert_true(s4.flags[e[0]] == RPL_FRAME_INTERIOR || s4.flags[e[0]] == RPL_FRAME_BOUNDARY);
            assert_int_equal(s4.start[e[l] + 1] - s4.start[e[l]], s4.start[e[0] + 1] - s4.start[e[0]]);
            if (b >= s4.nbatch && (l == 0 || e[l] != e[l - 1]))
                assert_int_equal(e[l], s4.order[at++]);
        }
    }
    assert_int_equal(at, s4.nbatched);
    assert_true(s4.nbatched <= nsel && s4.ntail <= RPL_FRAME_BATCH_CLASSES);
    free(seen);
    const size_t n = nsel ? nsel : 1;
    double *f3 = malloc(sizeof(double) * 9 * n), *f4 = malloc(sizeof(double) * 9 * n);
    double *g3 = malloc(sizeof(double) * 3 * n), *g4 = malloc(sizeof(double) * 4 * n);
    int32_t *q = malloc(sizeof(int32_t) * 3 * n);
    assert_true(f3 && f4 && g3 && g4 && q);
    for (uint32_t i = 0; i < 3 * nsel; i++)
        q[i] = (int32_t)rnd_below(2001) - 1000;
    const double sn = 1e-3 * (1.0 + rnd_double(0)), st = 1.5 * sn;
    /* per-vertex step scales (codec v8) on the even calls of this function, the tangential
     * steps scaled too on every fourth */
    static unsigned calls;
    const unsigned call = calls++;
    double *scale = call % 2 ? NULL : malloc(sizeof(double) * n);
    const int tangent = call % 4 == 0;
    for (uint32_t i = 0; scale && i < nsel; i++)
        scale[i] = 0.25 + 1.875 * (1.0 + rnd_double(0)); /* [0.25, 4) */
    rpl_frames_compute(&s3, x3, f3);
    rpl_frames_details(&s3, x3, q, sn, st, scale, tangent, g3);
    for (int pass = -1; pass < (int)nsets; pass++) {
        rpl_kernels k;
        rpl_kernels_init(&k, 4, pass < 0 ? 0 : sets[pass]);
        memset(f4, 0, sizeof(double) * 9 * n);
        k.frames_compute(&s4, x4, f4);
        if (memcmp(f3, f4, sizeof(double) * 9 * nsel)) {
            for (uint32_t i = 0; i < 9 * nsel; i++)
                if (memcmp(f3 + i, f4 + i, sizeof(double)))
                    fail_msg("pass %d: frame of entry %u (kind %u) differs at %u: %.17g against %.17g", pass,
                             i / 9, s3.flags[i / 9], i % 9, f3[i], f4[i]);
        }
        /* a chunk at a time (quant.c's fused band): chunks of 4 .. 64 entries, breaking
         * at the batches' end, each entry's frame the reference's */
        const uint32_t *off = s4.boff, nb = 4 * s4.nbatch, chunk = 4u << (pass + 1 < 4 ? pass + 1 : 4);
        for (uint32_t j0 = 0, cnt = 0; j0 < nsel; j0 += cnt) {
            const uint32_t end = j0 < nb ? nb : nsel;
            cnt = end - j0 < chunk ? end - j0 : chunk;
            memset(f4, 0xFF, sizeof(double) * 9 * cnt);
            k.frames_chunk(&s4, x4, j0, cnt, &off, f4);
            for (uint32_t j = 0; j < cnt; j++)
                if (memcmp(f3 + 9 * (size_t)s4.order[j0 + j], f4 + 9 * (size_t)j,
                           9 * sizeof(double)))
                    fail_msg("pass %d: chunk frame of entry %u differs", pass, s4.order[j0 + j]);
        }
        memset(g4, 0xFF, sizeof(double) * 4 * n);
        k.frames_details(&s4, x4, q, sn, st, scale, tangent, g4);
        for (uint32_t i = 0; i < nsel; i++)
            if (memcmp(g3 + 3 * (size_t)i, g4 + 4 * (size_t)i, 3 * sizeof(double)) ||
                g4[4 * (size_t)i + 3] != 0.0)
                fail_msg("pass %d: detail of entry %u differs", pass, i);
    }
    free(f3);
    free(f4);
    free(g3);
    free(g4);
    free(q);
    free(scale);
    rpl_frame_stencil_free(&s3);
    rpl_frame_stencil_free(&s4);
}

static void test_frame_kernels(void **state)
{
    (void)state;
    find_sets();
    rng_state = 4242;
    for (int which = 0; which < 4; which++) {
        rpl_anim a;
        int st = which == 0   ? synth_grid(&a, 13, 11, 1)
                 : which == 1 ? synth_sphere(&a, 12, 17, 1)
                 : which == 2 ? synth_two_components(&a, 9, 1)
                              : synth_morph(&a, 9, 14, 1);
        assert_int_equal(st, RPL_OK);
        const uint32_t nv = a.mesh.nverts;
        rpl_topology t;
        assert_int_equal(rpl_topology_build(&t, NULL, a.mesh.tris, a.mesh.ntris, nv, NULL), RPL_OK);
        double *x3 = malloc(sizeof(double) * 3 * nv), *x4 = malloc(sizeof(double) * 4 * nv);
        uint32_t *sel = malloc(sizeof(uint32_t) * nv);
        assert_true(x3 && x4 && sel);
        for (int trial = 0; trial < 11; trial++) {
            for (uint32_t v = 0; v < nv; v++)
                for (int c = 0; c < 3; c++)
                    x3[3 * (size_t)v + c] = a.frames[3 * (size_t)v + c] + 0.01 * rnd_double(0);
            if (trial >= 2) /* some vertices on their first neighbour (degenerate fans) */
                for (uint32_t v = 0; v < nv; v++)
                    if (rnd_below(6) == 0) {
                        uint32_t m;
                        const uint32_t *ring = rpl_topology_ring(&t, v, &m);
                        if (m)
                            memcpy(x3 + 3 * (size_t)v, x3 + 3 * (size_t)ring[0], 3 * sizeof(double));
                    }
            if (trial == 3 || trial == 10) /* boundary fans whose end neighbours (nearly) meet:
                                               no Loop tangent, or one near the threshold */
                for (uint32_t v = 0; v < nv; v++) {
                    uint32_t m;
                    const uint32_t *ring = rpl_topology_ring(&t, v, &m);
                    if (m > 2 && (t.vflags[v] & RPL_VF_BOUNDARY) && !(t.vflags[v] & RPL_VF_NONMANIFOLD))
                        for (int c = 0; c < 3; c++)
                            x3[3 * (size_t)ring[m - 1] + c] = x3[3 * (size_t)ring[0] + c] +
                                                               (trial == 10 ? 1e-11 * rnd_double(2) : 0.0);
                }
            if (trial == 4) /* all on a line: no normal, then no tangent */
                for (uint32_t v = 0; v < nv; v++)
                    x3[3 * (size_t)v + 1] = x3[3 * (size_t)v + 2] = 0.0;
            if (trial == 5) /* one point: every fallback */
                for (uint32_t v = 0; v < 3 * nv; v++)
                    x3[v] = 0.25;
            if (trial == 6)
                x3[3 * rnd_below(nv)] = NAN;
            if (trial == 8 || trial == 9) /* nearly on a line: normals near the threshold */
                for (uint32_t v = 0; v < nv; v++)
                    for (int c = 1; c < 3; c++)
                        x3[3 * (size_t)v + c] *= trial == 8 ? 1e-6 : 1e-10 * (1.0 + rnd_double(0));
            for (uint32_t v = 0; v < nv; v++) {
                memcpy(x4 + 4 * (size_t)v, x3 + 3 * (size_t)v, 3 * sizeof(double));
                x4[4 * (size_t)v + 3] = 0.0;
            }
            uint32_t nsel = 0;
            for (uint32_t v = 0; v < nv; v++)
                if (trial == 7 || trial >= 8 || rnd_below(4) != 0)
                    sel[nsel++] = v;
            check_frames(&t, x3, x4, sel, nsel);
        }
        check_frames(&t, x3, x4, NULL, 0); /* every vertex (verts NULL) */
        free(x3);
        free(x4);
        free(sel);
        rpl_topology_free(&t);
        rpl_anim_free(&a);
    }
}

/* Whole wavelet_only pyramids: the closed-loop analysis (with and without the frame array)
 * and the decoder's synthesis give the same integers and bits with every kernel set; a full
 * pyramid (stride 3, the reference) agrees too. */
static void test_pyramid_kernels(void **state)
{
    (void)state;
    find_sets();
    for (int which = 0; which < 2; which++) {
        rpl_anim a;
        assert_int_equal(which ? synth_morph(&a, 10, 16, 4) : synth_grid(&a, 21, 15, 4), RPL_OK);
        rpl_decimate_params dp;
        rpl_decimate_default_params(&dp);
        dp.min_vertices = 8;
        rpl_hierarchy h;
        assert_int_equal(rpl_decimate(&h, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames, &dp,
                                      NULL, NULL), RPL_OK);
        const uint32_t nv = a.mesh.nverts;
        rpl_pyramid_params pp;
        rpl_pyramid_default_params(&pp);
        pp.gs_sweeps = 9;
        pp.gs_step = 1.3;
        pp.start = RPL_START_EVEN_MEAN;
        pp.even_first = 1;
        pp.relax.rule = RPL_RELAX_BILATERAL;
        double steps[64];
        assert_true(h.nlevels <= 64);
        for (uint32_t k = 0; k + 1 < h.nlevels; k++)
            steps[k] = 2e-3 * (double)(k + 1);
        rpl_quantizer q = {.coarse_step = 1e-3, .step = steps, .tangent_ratio = 1.5};
        rpl_pyramid pf;
        rpl_pyramid_work wf;
        assert_int_equal(rpl_pyramid_build(&pf, NULL, &h, a.frames, &pp), RPL_OK); /* full: stride 3 */
        assert_int_equal(rpl_pyramid_work_init(&wf, NULL, &pf), RPL_OK);
        assert_int_equal(pf.stride, 3);
        const size_t nc = rpl_pyramid_ncoef(&pf, RPL_MODE_WAVELET);
        int32_t *q0 = malloc(sizeof(int32_t) * 3 * nc), *q1 = malloc(sizeof(int32_t) * 3 * nc);
        double *r0 = malloc(sizeof(double) * 3 * nv), *r1 = malloc(sizeof(double) * 3 * nv);
        float *o0 = malloc(sizeof(float) * 3 * nv), *o1 = malloc(sizeof(float) * 3 * nv);
        assert_true(q0 && q1 && r0 && r1 && o0 && o1);
        pp.wavelet_only = 1;
        for (int pass = -1; pass < (int)nsets; pass++) {
            pp.kernels_off = RPL_CPU_ALL & ~(pass < 0 ? 0u : sets[pass]);
            rpl_pyramid p;
            rpl_pyramid_work w;
            assert_int_equal(rpl_pyramid_build(&p, NULL, &h, a.frames, &pp), RPL_OK);
            assert_int_equal(rpl_pyramid_work_init(&w, NULL, &p), RPL_OK);
            assert_int_equal(p.stride, 4);
            for (int frames = 0; frames < 2; frames++) {
                if (frames)
                    assert_int_equal(rpl_pyramid_work_add_frames(&w, &p), RPL_OK);
                for (uint32_t f = 0; f < a.nframes; f++) {
                    const float *x = a.frames + 3 * (size_t)nv * f;
                    rpl_pyramid_analyze_quantized(&pf, &wf, &q, 0.2, x, q0, r0);
                    rpl_pyramid_analyze_quantized(&p, &w, &q, 0.2, x, q1, r1);
                    assert_memory_equal(q0, q1, sizeof(int32_t) * 3 * nc);
                    assert_memory_equal(r0, r1, sizeof(double) * 3 * nv);
                    rpl_pyramid_synthesize_quantized(&p, &w, &q, q1, r1);
                    assert_memory_equal(r0, r1, sizeof(double) * 3 * nv);
                    assert_int_equal(rpl_pyramid_synthesize_quantized_float(&p, &w, &q, q1, o1), nv);
                    for (uint32_t i = 0; i < 3 * nv; i++)
                        o0[i] = (float)r0[i];
                    assert_memory_equal(o0, o1, sizeof(float) * 3 * nv);
                }
            }
            rpl_pyramid_work_free(&w);
            rpl_pyramid_free(&p);
        }
        free(q0);
        free(q1);
        free(r0);
        free(r1);
        free(o0);
        free(o1);
        rpl_pyramid_work_free(&wf);
        rpl_pyramid_free(&pf);
        rpl_hierarchy_free(&h);
        rpl_anim_free(&a);
    }
}

/* The decoder's unit normals: the AVX2 version (when the CPU has it) against the C reference,
 * on synthetic meshes and random triangle soups with repeated corners, unused vertices,
 * coincident points and large coordinates; output strides 3 and 4. */
static void test_normal_kernels(void **state)
{
    (void)state;
    find_sets();
    rng_state = 99;
    for (int trial = 0; trial < 12; trial++) {
        rpl_anim a;
        memset(&a, 0, sizeof a);
        uint32_t nv, nt;
        uint32_t *tris;
        float *pos;
        if (trial < 4) {
            assert_int_equal(trial % 2 ? synth_sphere(&a, 9, 13, 1) : synth_grid(&a, 11, 7, 1), RPL_OK);
            nv = a.mesh.nverts;
            nt = a.mesh.ntris;
            tris = a.mesh.tris;
            pos = a.frames;
        } else {
            nv = 1 + rnd_below(300);
            nt = rnd_below(600);
            tris = malloc(sizeof(uint32_t) * 3 * (nt + 1));
            pos = malloc(sizeof(float) * 3 * nv);
            assert_true(tris && pos);
            for (uint32_t i = 0; i < 3 * nt; i++)
                tris[i] = rnd_below(nv < 250 ? nv : 250); /* some vertices unused */
            for (uint32_t i = 0; i < 3 * nv; i++)
                pos[i] = (float)rnd_double(trial % 3 ? 3 : 60);
            if (trial % 4 == 0 && nv > 2) /* coincident points */
                memcpy(pos + 3, pos, 3 * sizeof(float));
        }
        double *scratch = malloc(sizeof(double) * 4 * nv);
        float *o1 = malloc(sizeof(float) * 4 * nv), *o2 = malloc(sizeof(float) * 4 * nv);
        assert_true(scratch && o1 && o2);
        for (size_t stride = 3; stride <= 4; stride++) {
            memset(o1, 0, sizeof(float) * 4 * nv);
            memset(o2, 0, sizeof(float) * 4 * nv);
            rpl_vertex_normals_unit_c(tris, nt, nv, pos, scratch, o1, stride);
            rpl_vertex_normals_unit(tris, nt, nv, pos, scratch, o2, stride);
            assert_memory_equal(o1, o2, sizeof(float) * 4 * nv);
#if RPL_KERNELS_AVX2
            if (rpl_cpu_flags() & RPL_CPU_AVX2) {
                /* the double sums too (the float rounding hides most differences): the AVX2
                 * version leaves them in scratch, 4 per vertex */
                double *sums = malloc(sizeof(double) * 3 * nv);
                assert_non_null(sums);
                rpl_vertex_normals(tris, nt, nv, pos, sums);
                rpl_vertex_normals_unit_avx2(tris, nt, nv, pos, scratch, o2, stride);
                for (uint32_t v = 0; v < nv; v++)
                    assert_memory_equal(sums + 3 * (size_t)v, scratch + 4 * (size_t)v, 3 * sizeof(double));
                free(sums);
            }
#endif
        }
        free(scratch);
        free(o1);
        free(o2);
        if (trial < 4) {
            rpl_anim_free(&a);
        } else {
            free(tris);
            free(pos);
        }
    }
}

/* Table `kind` of L frames: a fixed basis, or (RPL_WIN_LEARNED) a learned one from r
 * random quantised vectors, among them ones at the entries' bound +-2^RPL_WIN_LEARN_BITS
 * (the largest table entries a stream can give), completed by DCT-II or DST-VII. */
static void make_basis(rpl_win_basis *b, uint32_t L, unsigned kind)
{
    if (kind < RPL_WIN_KINDS) {
        rpl_win_basis_init(b, L, kind);
        return;
    }
    const int32_t qmax = 1 << RPL_WIN_LEARN_BITS;
    for (;;) {
        const uint32_t r = 1 + rnd_below(L < RPL_WIN_LEARN_MAX ? L : RPL_WIN_LEARN_MAX);
        int32_t q[RPL_WIN_LEARN_MAX * RPL_WIN_MAX];
        for (uint32_t i = 0; i < r * L; i++)
            q[i] = i % 5 == 0 ? (rnd_below(2) ? qmax : -qmax)
                              : (int32_t)rnd_below(2 * qmax + 1) - qmax;
        if (rpl_win_basis_learned(b, L, q, r, rnd_below(2)) == 0)
            return;
    }
}

/* The window encoder's three-entry forward transforms, every version (the C reference, then
 * each set) against rpl_win_forward() entry by entry, bit for bit: both bases at every L,
 * and a learned one (make_basis()), trajectories of mixed magnitudes, zeros and signs (a -0 too). The frequencies from L to
 * the next multiple of 4 must be written as 0. */
static void test_winforward_kernels(void **state)
{
    (void)state;
    find_sets();
    rng_state = 0x9e3779b97f4a7c15ull;
    static rpl_win_basis basis;
    static rpl_win_ftable ft;
    for (unsigned kind = 0; kind < RPL_WIN_TABLES; kind++)
        for (uint32_t L = 1; L <= RPL_WIN_MAX; L++) {
            make_basis(&basis, L, kind);
            rpl_win_ftable_init(&ft, &basis);
            for (int trial = 0; trial < 8; trial++) {
                rpl_win_traj3 d;
                memset(&d, 0, sizeof d);
                for (unsigned c = 0; c < 3; c++)
                    for (uint32_t t = 0; t < L; t++)
                        d.v[c][t] = trial == 0 && t % 3 == 0 ? (t % 2 ? -0.0 : 0.0)
                                                             : rnd_double(trial % 2 ? 4 : 24);
                double ref[3][RPL_WIN_MAX];
                for (unsigned c = 0; c < 3; c++)
                    rpl_win_forward(&basis, d.v[c], ref[c]);
                for (unsigned s = 0; s <= nsets; s++) {
                    rpl_win_traj3 D;
                    for (unsigned c = 0; c < 3; c++)
                        for (uint32_t k = 0; k < RPL_WIN_MAX; k++)
                            D.v[c][k] = 1234.5; /* must be overwritten up to 4 * ceil(L / 4) */
                    rpl_win_forward3_get(s ? sets[s - 1] : 0)(&ft, &d, &D);
                    for (unsigned c = 0; c < 3; c++) {
                        assert_memory_equal(D.v[c], ref[c], sizeof(double) * L);
                        for (uint32_t k = L; k < (L + 3) / 4 * 4; k++)
                            assert_true(D.v[c][k] == 0.0);
                    }
                }
            }
        }
}

/* The window decoder's residual trajectories (common/wintransform.h), every set against the
 * C reference (flags 0), bit for bit: both fixed bases and a learned one at every L, every nk, coefficients of sum
 * |c| on either side of the 32-bit path's 2^16 bound (and at it), zeros among them, up to
 * +-2^30 (the 64-bit path and its saturation), written with a row stride; what lies between
 * the rows must stay untouched. */
static void test_winresidual_kernels(void **state)
{
    (void)state;
    find_sets();
    rng_state = 0x243f6a8885a308d3ull;
    static rpl_win_basis basis;
    enum { STRIDE = 3 };
    rpl_kernels k0, ks[4], kall;
    rpl_kernels_init(&k0, 4, 0);
    rpl_kernels_init(&kall, 4, RPL_CPU_ALL);
    for (unsigned set = 0; set < nsets; set++)
        rpl_kernels_init(&ks[set], 4, sets[set]);
    for (unsigned kind = 0; kind < RPL_WIN_TABLES; kind++)
        for (uint32_t L = 1; L <= RPL_WIN_MAX; L++) {
            make_basis(&basis, L, kind);
            for (uint32_t nk = 0; nk <= L + 1; nk++)
                for (int trial = 0; trial < 6; trial++) {
                    int32_t c[RPL_WIN_MAX + 1];
                    /* trial 0: small; 1: near the bound; 2: exactly 2^16 in total; 3: wide;
                     * 4: +-2^30; 5: sparse */
                    const uint32_t span[] = {64, 8192, 0, 1u << 20, 0, 4096};
                    uint32_t left = 65536;
                    for (uint32_t k = 0; k < RPL_WIN_MAX + 1; k++) {
                        int32_t v;
                        if (trial == 2) {
                            v = (int32_t)(k + 1 < nk ? rnd_below(left / 2 + 1) : left);
                            left -= (uint32_t)v;
                        } else if (trial == 4) {
                            v = (int32_t)(1 << 30) - (int32_t)rnd_below(3);
                        } else {
                            v = (int32_t)rnd_below(span[trial]);
                            if (trial == 5 && rnd_below(3))
                                v = 0;
                        }
                        c[k] = rnd_below(2) ? -v : v;
                    }
                    int32_t ref[RPL_WIN_MAX * STRIDE];
                    for (uint32_t i = 0; i < RPL_WIN_MAX * STRIDE; i++)
                        ref[i] = 0x5a5a5a5a;
                    rpl_win_residual(&k0, &basis, c, nk, ref, STRIDE);
                    for (unsigned set = 0; set < nsets; set++) {
                        int32_t got[RPL_WIN_MAX * STRIDE];
                        for (uint32_t i = 0; i < RPL_WIN_MAX * STRIDE; i++)
                            got[i] = 0x5a5a5a5a;
                        rpl_win_residual(&ks[set], &basis, c, nk, got, STRIDE);
                        assert_memory_equal(got, ref, sizeof got);
                    }
                    int32_t lib[RPL_WIN_MAX * STRIDE];
                    for (uint32_t i = 0; i < RPL_WIN_MAX * STRIDE; i++)
                        lib[i] = 0x5a5a5a5a;
                    rpl_win_residual(&kall, &basis, c, nk, lib, STRIDE);
                    assert_memory_equal(lib, ref, sizeof lib);
                    for (uint32_t i = 0; i < RPL_WIN_MAX * STRIDE; i++)
                        if (i % STRIDE || i / STRIDE >= L)
                            assert_int_equal(ref[i], 0x5a5a5a5a);
                }
        }
}

/* Band 0's learned basis (rpl_win_basis_learned()): from random quantised vectors at every
 * L and r, the table is orthonormal within its rounding (|B B^T / 2^28 - I| < 2e-3), its
 * first r rows span the vectors (each vector's remainder outside them below its rounding),
 * every entry within +-2^14, and the same twice; a zero vector and a vector repeated (or
 * nearly: more than half its norm in the earlier ones' span) are refused with their index
 * + 1. */
static void test_win_learned_basis(void **state)
{
    (void)state;
    rng_state = 0xa4093822299f31d0ull;
    static rpl_win_basis b, b2;
    const int32_t qmax = 1 << RPL_WIN_LEARN_BITS;
    const double one = (double)(1 << RPL_WIN_BASIS_BITS);
    for (uint32_t L = 1; L <= RPL_WIN_MAX; L++)
        for (uint32_t r = 1; r <= L && r <= RPL_WIN_LEARN_MAX; r++) {
            int32_t q[RPL_WIN_LEARN_MAX * RPL_WIN_MAX];
            int ok;
            do {
                for (uint32_t i = 0; i < r * L; i++)
                    q[i] = (int32_t)rnd_below(2 * qmax + 1) - qmax;
                ok = rpl_win_basis_learned(&b, L, q, r, r % 2) == 0;
            } while (!ok);
            assert_int_equal(b.len, L);
            assert_int_equal(b.kind, RPL_WIN_LEARNED);
            assert_int_equal(rpl_win_basis_learned(&b2, L, q, r, r % 2), 0);
            assert_memory_equal(b.b, b2.b, sizeof b.b);
            for (uint32_t k = 0; k < RPL_WIN_MAX; k++)
                for (uint32_t t = 0; t < RPL_WIN_MAX; t++) {
                    assert_true(b.b[k][t] <= (1 << 14) && b.b[k][t] >= -(1 << 14));
                    if (k >= L || t >= L)
                        assert_int_equal(b.b[k][t], 0);
                }
            for (uint32_t k = 0; k < L; k++)
                for (uint32_t l = 0; l < L; l++) {
                    double s = 0;
                    for (uint32_t t = 0; t < L; t++)
                        s += (double)b.b[k][t] * b.b[l][t];
                    assert_true(fabs(s / (one * one) - (k == l)) < 2e-3);
                }
            for (uint32_t k = 0; k < r; k++) {
                double x[RPL_WIN_MAX], n = 0;
                for (uint32_t t = 0; t < L; t++)
                    x[t] = q[k * L + t];
                for (uint32_t i = 0; i < r; i++) {
                    double p = 0;
                    for (uint32_t t = 0; t < L; t++)
                        p += x[t] * b.f[i][t];
                    for (uint32_t t = 0; t < L; t++)
                        x[t] -= p * b.f[i][t];
                }
                for (uint32_t t = 0; t < L; t++)
                    n += x[t] * x[t];
                assert_true(sqrt(n) < 0.05 * qmax);
            }
        }
    int32_t q[3 * 8] = {0};
    assert_int_equal(rpl_win_basis_learned(&b, 8, q, 1, RPL_WIN_DCT), 1); /* zero */
    for (uint32_t t = 0; t < 8; t++)
        q[t] = q[8 + t] = (int32_t)t - 3, q[16 + t] = t == 2 ? qmax : 0;
    assert_int_equal(rpl_win_basis_learned(&b, 8, q, 3, RPL_WIN_DCT), 2); /* repeated */
    q[8] += 1; /* nearly repeated: still mostly in the first's span */
    assert_int_equal(rpl_win_basis_learned(&b, 8, q, 3, RPL_WIN_DST), 2);
    for (uint32_t t = 0; t < 8; t++)
        q[8 + t] = t == 7 ? -qmax : 0;
    assert_int_equal(rpl_win_basis_learned(&b, 8, q, 3, RPL_WIN_DST), 0);
}

/* The learned basis with every kernel set (rpl_win_basis_learned_with(): the completion's
 * candidates four a vector, plain vectors and AVX2) against the scalar loop, bit for bit:
 * the return, the orthonormal rows before scaling and the table, at every L and r, on
 * random vectors of every magnitude, on vectors near the fixed basis's (remainders of
 * nearly equal norms: the pick's ties) and on degenerate ones (refused alike). */
static void test_win_learned_sets(void **state)
{
    (void)state;
    rng_state = 0x3c6ef372fe94f82bull;
    static rpl_win_basis b0, b1;
    static double rows0[RPL_WIN_MAX * RPL_WIN_MAX], rows1[RPL_WIN_MAX * RPL_WIN_MAX];
    const unsigned ksets[] = {RPL_CPU_VEC, RPL_CPU_ALL};
    const int32_t qmax = 1 << RPL_WIN_LEARN_BITS;
    unsigned refused = 0, made = 0;
    for (uint32_t L = 1; L <= RPL_WIN_MAX; L++)
        for (uint32_t r = 1; r <= L && r <= RPL_WIN_LEARN_MAX; r++)
            for (int trial = 0; trial < 6; trial++) {
                int32_t q[RPL_WIN_LEARN_MAX * RPL_WIN_MAX];
                const int32_t m = trial == 1 ? 3 : qmax; /* small values too */
                rpl_win_basis fb;
                rpl_win_basis_init(&fb, L, trial % 2 ? RPL_WIN_DST : RPL_WIN_DCT);
                for (uint32_t k = 0; k < r; k++)
                    for (uint32_t t = 0; t < L; t++) {
                        int32_t v = (int32_t)rnd_below(2 * (uint32_t)m + 1) - m;
                        if (trial >= 3) /* a fixed vector's multiple, a little noise */
                            v = (int32_t)lround(fb.f[(k * 5 + (uint32_t)trial) % L][t] * qmax / 2) +
                                (int32_t)rnd_below(3) - 1;
                        if (trial == 5 && k > 0) /* repeated: degenerate */
                            v = q[t];
                        q[k * L + t] = v;
                    }
                const unsigned kind = (unsigned)(trial + (int)r) % 2;
                const int st0 = rpl_win_basis_learned_with(&b0, L, q, r, kind, 0, rows0);
                for (size_t s = 0; s < sizeof ksets / sizeof *ksets; s++) {
                    const int st1 = rpl_win_basis_learned_with(&b1, L, q, r, kind, ksets[s], rows1);
                    assert_int_equal(st0, st1);
                    if (st0)
                        continue;
                    assert_memory_equal(rows0, rows1, sizeof rows0);
                    assert_memory_equal(b0.b, b1.b, sizeof b0.b);
                    assert_memory_equal(b0.f, b1.f, sizeof b0.f);
                    assert_true(b0.absmax == b1.absmax);
                }
                if (st0)
                    refused++;
                else
                    made++;
            }
    print_message("# learned bases, every kernel set: %u made, %u refused\n", made, refused);
    assert_true(made > 0 && refused > 0);
}

/* One window of 4 frames of a one-band model of 2 coefficients (band 0, the coarsest level
 * of one triangle's 2 vertices, no neighbour between them) whose band 0 codes a learned
 * basis of r vectors q (as rpl_win_encode_band() writes it), its coefficients all zero;
 * rpl_win_decode_part()'s result and *bad. */
static int decode_learned_window(uint32_t r, const int32_t *q, size_t *bad)
{
    enum { L = 4 };
    uint32_t vid[2] = {0, 1}, tris[3] = {0, 1, 1};
    rpl_level lv = {.nverts = 2, .ntris = 1, .vid = vid, .tris = tris};
    rpl_hierarchy h = {.nlevels = 1, .levels = &lv};
    size_t band_start[2] = {0, 2};
    uint32_t parent[2] = {RPL_COEF_NO_PARENT, RPL_COEF_NO_PARENT};
    rpl_coef_model m;
    memset(&m, 0, sizeof m);
    m.nbands = 1;
    m.ncoef = 2;
    m.band_start = band_start;
    m.parent = parent;
    rpl_win_model wm, we;
    assert_int_equal(rpl_win_model_init(&wm, NULL, 1, 2, 5), RPL_OK);
    assert_int_equal(rpl_win_model_init(&we, NULL, 1, 2, 5), RPL_OK);
    assert_int_equal(rpl_win_model_bind(&wm, &h), RPL_OK);
    rpl_win_model_set_len(&wm, L);
    rpl_win_model_set_len(&we, L);
    /* the encoder's side: intra, K = DCT-II, learned, r - 1, the entries, two zero tops */
    rpl_rc_enc e;
    rpl_rc_enc_init(&e);
    rpl_rc_enc_bit(&e, &we.mode_ctx[0], 0);
    rpl_rc_enc_bit(&e, rpl_win_basis_ctx(&we, 0, RPL_COEF_INTRA), RPL_WIN_DCT);
    rpl_rc_enc_bit(&e, &we.learn_ctx, 1);
    rpl_rc_enc_bypass(&e, r - 1, 3);
    for (uint32_t k = 0; k < r; k++)
        for (uint32_t t = 0; t < L; t++)
            rpl_rc_enc_sint(&e, rpl_win_learn_ctx(&we, 0, k, t),
                            q[k * L + t] - (t ? q[k * L + t - 1] : 0));
    rpl_coef_model mc = m;
    for (size_t j = 0; j < 2; j++)
        rpl_rc_enc_mbit(&e, rpl_win_top_ctx(&we, &mc, 0, j, 0), 0, we.nbctx);
    const uint8_t *buf;
    size_t n;
    assert_int_equal(rpl_rc_enc_finish(&e, &buf, &n), RPL_OK);
    rpl_win_store s;
    assert_int_equal(rpl_win_store_init(&s, NULL, 2, L), RPL_OK);
    rpl_win_store_begin(&s, L);
    rpl_rc_dec d;
    rpl_rc_dec_init(&d, buf, n);
    rpl_win_cursor cur;
    memset(&cur, 0, sizeof cur);
    *bad = 0;
    const int st = rpl_win_decode_part(&wm, &m, &d, &s, 0, &cur, SIZE_MAX, bad);
    if (st == 1) {
        assert_int_equal(wm.kind[0], RPL_WIN_LEARNED);
        for (size_t i = 0; i < 3 * 2 * L; i++)
            assert_int_equal(s.res[i], 0);
    }
    rpl_win_store_free(&s, NULL);
    rpl_rc_enc_free(&e);
    rpl_win_model_free(&wm);
    rpl_win_model_free(&we);
    return st;
}

/* The KLT of a window band and its cue (encode/winklt.h) on covariances of random
 * trajectories, some near the span of the fixed basis's first vectors, some near random
 * directions, with noise of varied size: the vectors are orthonormal eigenvectors (C v =
 * lambda v within rounding); with the cue, the answer is the exact rule's (some r <=
 * min(rmax, L - 1) whose eigenvalues beyond r sum to at most the share, band 0's
 * RPL_WIN_KLT_TAIL or the detail bands' RPL_WIN_KLT_TAIL_DETAIL, of the fixed basis's
 * energies beyond r; the Jacobi sweeps it may cut short decide the same), both answers
 * occur, and where it says yes the vectors are exactly those without it. */
static void test_win_klt(void **state)
{
    (void)state;
    rng_state = 0x5be1c9d3a0e2f417ull;
    static rpl_win_basis w;
    unsigned yes = 0, no = 0, near = 0;
    for (int trial = 0; trial < 400; trial++) {
        const uint32_t L = 2 + rnd_below(RPL_WIN_MAX - 1);
        const uint32_t rmax = 1 + rnd_below(RPL_WIN_LEARN_MAX);
        rpl_win_basis_init(&w, L, rnd_below(2) ? RPL_WIN_DST : RPL_WIN_DCT);
        double dir[3][RPL_WIN_MAX];
        const int smooth = (int)rnd_below(2); /* the fixed basis's first rows, or random */
        for (int j = 0; j < 3; j++)
            for (uint32_t t = 0; t < L; t++)
                dir[j][t] = smooth ? w.f[j < (int)L ? j : 0][t] : rnd_double(0);
        const double noise = ldexp(1.0, -(int)rnd_below(12));
        /* band 0's share or the detail bands' */
        const double share = rnd_below(2) ? RPL_WIN_KLT_TAIL : RPL_WIN_KLT_TAIL_DETAIL;
        double c[RPL_WIN_MAX][RPL_WIN_MAX] = {{0}};
        for (int n = 0; n < 60; n++) {
            double x[RPL_WIN_MAX];
            const double a0 = rnd_double(3), a1 = rnd_double(2), a2 = rnd_double(1);
            for (uint32_t t = 0; t < L; t++)
                x[t] = a0 * dir[0][t] + a1 * dir[1][t] + a2 * dir[2][t] + noise * rnd_double(0);
            for (uint32_t t = 0; t < L; t++)
                for (uint32_t t2 = 0; t2 < L; t2++)
                    c[t][t2] += x[t] * x[t2];
        }
        double c1[RPL_WIN_MAX][RPL_WIN_MAX], c2[RPL_WIN_MAX][RPL_WIN_MAX];
        double v[RPL_WIN_MAX][RPL_WIN_MAX], v2[RPL_WIN_MAX][RPL_WIN_MAX];
        memcpy(c1, c, sizeof c);
        memcpy(c2, c, sizeof c);
        assert_int_equal(rpl_win_klt(c1, L, NULL, rmax, RPL_WIN_KLT_TAIL, v), 1);
        double lam[RPL_WIN_MAX], fe[RPL_WIN_MAX], norm = 0;
        for (uint32_t t = 0; t < L; t++)
            for (uint32_t t2 = 0; t2 < L; t2++)
                norm += c[t][t2] * c[t][t2];
        norm = sqrt(norm);
        for (uint32_t k = 0; k < L; k++) {
            double cv[RPL_WIN_MAX], fv[RPL_WIN_MAX];
            lam[k] = fe[k] = 0;
            for (uint32_t t = 0; t < L; t++) {
                cv[t] = fv[t] = 0;
                for (uint32_t t2 = 0; t2 < L; t2++) {
                    cv[t] += c[t][t2] * v[k][t2];
                    fv[t] += c[t][t2] * w.f[k][t2];
                }
                lam[k] += v[k][t] * cv[t];
                fe[k] += w.f[k][t] * fv[t];
            }
            for (uint32_t t = 0; t < L; t++) /* an eigenvector */
                assert_true(fabs(cv[t] - lam[k] * v[k][t]) <= 1e-9 * norm);
            for (uint32_t j = 0; j <= k; j++) { /* orthonormal */
                double d = 0;
                for (uint32_t t = 0; t < L; t++)
                    d += v[k][t] * v[j][t];
                assert_true(fabs(d - (j == k)) < 1e-12);
            }
            if (k)
                assert_true(lam[k] <= lam[k - 1] + 1e-9 * norm); /* decreasing */
        }
        /* the rule, and how close it came to the share (a rounding's worth away: either) */
        int expect = 0;
        double closest = INFINITY, te = 0, tf = 0;
        for (uint32_t k = L; k-- > 1;) {
            te += lam[k] > 0 ? lam[k] : 0.0;
            tf += fe[k] > 0 ? fe[k] : 0.0;
            if (k > rmax)
                continue;
            expect |= te <= share * tf;
            closest = fmin(closest, fabs(te - share * tf));
        }
        const int got = rpl_win_klt(c2, L, &w, rmax, share, v2);
        if (closest <= 1e-9 * norm) {
            near++;
            continue;
        }
        assert_int_equal(got, expect);
        if (got) {
            yes++;
            for (uint32_t k = 0; k < L; k++)
                assert_memory_equal(v2[k], v[k], sizeof(double) * L);
        } else {
            no++;
        }
    }
    print_message("# klt cue: %u yes, %u no, %u at the share\n", yes, no, near);
    assert_true(yes >= 40 && no >= 40 && near <= 4);
}

/* The window decoder's checks of band 0's learned basis: a valid one decodes (its table
 * is the window's), and r > L, an entry beyond +-2^RPL_WIN_LEARN_BITS and a degenerate
 * vector are RPL_ERR_FORMAT with *bad_entry RPL_WIN_BAD_BASIS, never a table. */
static void test_win_learned_decode(void **state)
{
    (void)state;
    const int32_t qmax = 1 << RPL_WIN_LEARN_BITS;
    int32_t q[8 * 4] = {60, 60, 60, 60, 60, -60, 60, -60};
    size_t bad;
    assert_int_equal(decode_learned_window(2, q, &bad), 1);
    assert_int_equal(decode_learned_window(5, q, &bad), RPL_ERR_FORMAT); /* r > L */
    assert_true(bad == RPL_WIN_BAD_BASIS);
    q[5] = qmax + 1; /* an entry out of range */
    assert_int_equal(decode_learned_window(2, q, &bad), RPL_ERR_FORMAT);
    assert_true(bad == RPL_WIN_BAD_BASIS);
    q[5] = -qmax - 1;
    assert_int_equal(decode_learned_window(2, q, &bad), RPL_ERR_FORMAT);
    q[5] = -qmax;
    assert_int_equal(decode_learned_window(2, q, &bad), 1);
    for (int t = 0; t < 4; t++) /* the second vector the first's */
        q[4 + t] = q[t];
    assert_int_equal(decode_learned_window(2, q, &bad), RPL_ERR_FORMAT);
    assert_true(bad == RPL_WIN_BAD_BASIS);
    memset(q, 0, sizeof q); /* a zero vector */
    assert_int_equal(decode_learned_window(1, q, &bad), RPL_ERR_FORMAT);
    assert_true(bad == RPL_WIN_BAD_BASIS);
}

/* A window frame's values (common/winmodel.h rpl_win_frame()), every set against the
 * definition (each entry's prediction by its band's mode, rpl_win_value()): bands of each mode (rotated over the bands) and of lengths with and without a
 * tail of the vector step, predictions up to +-2^30 and residuals over the whole int32
 * range (so that p + r wraps 32 bits both ways, and lands on and beyond the clamp). */
/* rpl_win_cov_damped() (encode/winklt.h), the detail bands' covariance: 4 trajectories of
 * one shape A, 10 times larger than 60 of another, B (each shape plus a little noise; the
 * small ones 13 % of the energy), decide the energy-weighted covariance's first eigenvector
 * (A), and the damped one's is B: the many small motions are what the damped KLT fits. Where every trajectory has the same
 * energy, the damping is a scale, the same eigenvectors; a zero trajectory adds nothing. */
static void test_win_cov_damped(void **state)
{
    (void)state;
    rng_state = 0x3c6ef372fe94f82bull;
    enum { L = 12, NA = 4, NB = 60 };
    static double x[(NA + NB + 1) * RPL_WIN_MAX];
    double a[L], b[L];
    for (uint32_t t = 0; t < L; t++) { /* two orthogonal shapes */
        a[t] = cos(3.14159265358979 * (t + 0.5) / L);
        b[t] = cos(3.14159265358979 * 3 * (t + 0.5) / L);
    }
    for (int i = 0; i < NA + NB; i++) {
        const double amp = (i < NA ? 10.0 : 1.0) * (1.0 + 0.5 * rnd_double(0));
        for (uint32_t t = 0; t < L; t++)
            x[i * RPL_WIN_MAX + t] = amp * ((i < NA ? a[t] : b[t]) + 0.05 * rnd_double(0));
    }
    /* the last trajectory 0: it must add nothing, and no NaN */
    for (uint32_t t = 0; t < L; t++)
        x[(NA + NB) * RPL_WIN_MAX + t] = 0;
    double na = 0, nb = 0;
    for (uint32_t t = 0; t < L; t++)
        na += a[t] * a[t], nb += b[t] * b[t];
    for (int damped = 0; damped < 2; damped++) {
        double c[RPL_WIN_MAX][RPL_WIN_MAX] = {{0}}, v[RPL_WIN_MAX][RPL_WIN_MAX];
        if (damped)
            rpl_win_cov_damped(x, NA + NB + 1, L, RPL_WIN_KLT_DAMP, c);
        else /* the energy-weighted covariance */
            for (int i = 0; i < NA + NB + 1; i++)
                for (uint32_t t = 0; t < L; t++)
                    for (uint32_t t2 = t; t2 < L; t2++)
                        c[t][t2] += x[i * RPL_WIN_MAX + t] * x[i * RPL_WIN_MAX + t2];
        for (uint32_t t = 0; t < L; t++)
            for (uint32_t t2 = 0; t2 < t; t2++) {
                assert_true(isfinite(c[t2][t]));
                c[t][t2] = c[t2][t];
            }
        assert_int_equal(rpl_win_klt(c, L, NULL, 1, RPL_WIN_KLT_TAIL_DETAIL, v), 1);
        double pa = 0, pb = 0;
        for (uint32_t t = 0; t < L; t++)
            pa += v[0][t] * a[t], pb += v[0][t] * b[t];
        pa = fabs(pa) / sqrt(na), pb = fabs(pb) / sqrt(nb);
        print_message("# %s: first eigenvector . A %.4f, . B %.4f\n",
                      damped ? "damped" : "energy-weighted", pa, pb);
        assert_true(damped ? pb > 0.99 && pa < 0.1 : pa > 0.99 && pb < 0.1);
    }
    /* equal energies: the damped covariance is the plain one over (e + damp e) */
    for (int i = 0; i < NB; i++) {
        double e = 0;
        for (uint32_t t = 0; t < L; t++)
            e += x[i * RPL_WIN_MAX + t] * x[i * RPL_WIN_MAX + t];
        for (uint32_t t = 0; t < L; t++)
            x[i * RPL_WIN_MAX + t] /= sqrt(e);
    }
    double c[RPL_WIN_MAX][RPL_WIN_MAX] = {{0}};
    rpl_win_cov_damped(x, NB, L, RPL_WIN_KLT_DAMP, c);
    for (uint32_t t = 0; t < L; t++)
        for (uint32_t t2 = t; t2 < L; t2++) {
            double plain = 0;
            for (int i = 0; i < NB; i++)
                plain += x[i * RPL_WIN_MAX + t] * x[i * RPL_WIN_MAX + t2];
            assert_true(fabs(c[t][t2] - plain / (1 + RPL_WIN_KLT_DAMP)) <= 1e-12 * NB);
        }
}

static void test_winframe_kernels(void **state)
{
    (void)state;
    find_sets();
    rng_state = 0x13198a2e03707344ull;
    enum { NCOEF = 37, LAG = 3, FRAMES = 3 };
    static const size_t band_start[] = {0, 1, 6, 14, 30, 37};
    static int32_t res[FRAMES * 3 * NCOEF], prev[3 * NCOEF], prev2[3 * NCOEF],
        ring[LAG * 3 * NCOEF];
    rpl_coef_model m;
    memset(&m, 0, sizeof m);
    m.nbands = 5;
    m.ncoef = NCOEF;
    m.band_start = (size_t *)band_start;
    m.prev = prev;
    m.prev2 = prev2;
    m.ring = ring;
    m.lag = LAG;
    rpl_win_store st;
    memset(&st, 0, sizeof st);
    st.res = res;
    st.ncoef = NCOEF;
    st.cap = FRAMES;
    st.nwin = 1;
    st.frames = FRAMES;
    st.win[0].len = FRAMES;
    st.win[0].row = 0;
    const int32_t qext[] = {RPL_QUANT_MAX, -RPL_QUANT_MAX, 0, 1, -1};
    const int32_t rext[] = {INT32_MAX, -INT32_MAX, RPL_QUANT_MAX, -RPL_QUANT_MAX, 0, 1};
    for (int trial = 0; trial < 40; trial++) {
        for (size_t i = 0; i < 3 * NCOEF; i++) {
            prev[i] = trial % 4 ? (int32_t)(rnd() >> 33) - (1 << 30) : qext[rnd_below(5)];
            prev2[i] = (int32_t)(rnd() >> 33) - (1 << 30);
        }
        for (size_t i = 0; i < LAG * 3 * NCOEF; i++)
            ring[i] = trial % 3 ? (int32_t)(rnd() >> 33) - (1 << 30) : qext[rnd_below(5)];
        for (size_t i = 0; i < FRAMES * 3 * NCOEF; i++)
            res[i] = trial % 2 ? (int32_t)(uint32_t)rnd() : rext[rnd_below(6)];
        for (uint32_t b = 0; b < m.nbands; b++)
            st.win[0].mode[b] = (uint8_t)((b + (uint32_t)trial) % 4);
        m.t = (uint32_t)trial;
        const uint32_t t = (uint32_t)trial % FRAMES;
        int32_t ref[3 * NCOEF], got[3 * NCOEF];
        const int32_t *r = res + (size_t)t * 3 * NCOEF, *lt = ring + (size_t)(m.t % LAG) * 3 * NCOEF;
        for (uint32_t b = 0; b < m.nbands; b++)
            for (size_t i = 3 * band_start[b]; i < 3 * band_start[b + 1]; i++) {
                int64_t p = 0;
                switch (st.win[0].mode[b]) {
                case RPL_COEF_DELTA:
                    p = prev[i];
                    break;
                case RPL_COEF_LINEAR:
                    p = prev[i] + (int64_t)(t + 1) * ((int64_t)prev[i] - prev2[i]);
                    p = p > RPL_QUANT_MAX ? RPL_QUANT_MAX : p < -RPL_QUANT_MAX ? -RPL_QUANT_MAX : p;
                    break;
                case RPL_COEF_LONG:
                    p = lt[i];
                    break;
                }
                ref[i] = rpl_win_value((int32_t)p, r[i]);
            }
        rpl_kernels k;
        for (unsigned set = 0; set <= nsets; set++) {
            rpl_kernels_init(&k, 4, set ? sets[set - 1] : 0);
            memset(got, 0x5a, sizeof got);
            rpl_win_frame(&k, &st, 0, t, &m, got);
            assert_memory_equal(got, ref, sizeof got);
        }
    }
}

/* The trials' normal error (encode/measure.h), every version against the formula it replaced
 * (blockcode.c's measure() before it: rpl_vertex_normals() of both frames and the chord sum
 * over the vertices in order), bit for bit: random triangles over few vertices (repeated
 * corners: zero-area ones), positions of varied scale, and vertices whose normals are
 * degenerate in the input, in the reconstruction, or both (isolated vertices, a collapsed
 * patch). */
static double measure_reference(const uint32_t *tris, uint32_t nt, uint32_t nv, const float *x,
                                const float *rec, double thr)
{
    double *vn0 = malloc(sizeof(double) * 3 * nv), *vn1 = malloc(sizeof(double) * 3 * nv);
    assert_non_null(vn0);
    assert_non_null(vn1);
    rpl_vertex_normals(tris, nt, nv, x, vn0);
    rpl_vertex_normals(tris, nt, nv, rec, vn1);
    double ang = 0;
    for (uint32_t v = 0; v < nv; v++) {
        const double *p = vn0 + 3 * (size_t)v, *q = vn1 + 3 * (size_t)v;
        const double lp = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        if (!(lp > thr))
            continue;
        const double lq = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
        if (!(lq > thr)) {
            ang += 1.4142135623730951;
            continue;
        }
        const double d0 = p[0] / lp - q[0] / lq, d1 = p[1] / lp - q[1] / lq,
                     d2 = p[2] / lp - q[2] / lq;
        ang += sqrt(d0 * d0 + d1 * d1 + d2 * d2);
    }
    free(vn0);
    free(vn1);
    return ang;
}

static void test_measure_kernels(void **state)
{
    (void)state;
    find_sets();
    rng_state = 0x9e3779b97f4a7c15ull;
    for (int trial = 0; trial < 24; trial++) {
        const uint32_t nv = 8 + rnd_below(300), nt = 1 + rnd_below(3 * nv);
        uint32_t *tris = malloc(sizeof(uint32_t) * 3 * nt);
        float *x = malloc(sizeof(float) * 3 * nv), *rec = malloc(sizeof(float) * 3 * nv);
        double *un = malloc(sizeof(double) * RPL_MEASURE_STRIDE * nv),
               *un_ref = malloc(sizeof(double) * RPL_MEASURE_STRIDE * nv),
               *scratch = malloc(sizeof(double) * RPL_MEASURE_STRIDE * nv);
        assert_true(tris && x && rec && un && un_ref && scratch);
        for (uint32_t i = 0; i < 3 * nt; i++) /* vertices above nv / 2 rarely used */
            tris[i] = rnd_below(4) ? rnd_below(nv / 2) : rnd_below(nv);
        const int e = 1 + (int)rnd_below(20);
        for (uint32_t i = 0; i < 3 * nv; i++) {
            x[i] = (float)rnd_double(e);
            rec[i] = rnd_below(8) ? x[i] + (float)rnd_double(e) * 0.01f : (float)rnd_double(e);
        }
        /* a collapsed patch: the first few vertices at one point, in one frame or both */
        const uint32_t patch = rnd_below(12);
        for (uint32_t v = 0; v < patch && v < nv; v++)
            for (int c = 0; c < 3; c++) {
                if (trial % 3 != 1)
                    rec[3 * v + c] = rec[c];
                if (trial % 3 != 2)
                    x[3 * v + c] = x[c];
            }
        const double thr = trial % 4 ? 1e-12 * ldexp(1.0, 2 * e) : 0.0;
        const double ref = measure_reference(tris, nt, nv, x, rec, thr);
        rpl_measure_unit_get(0)(tris, nt, nv, x, thr, un_ref);
        for (unsigned s = 0; s <= nsets; s++) {
            const unsigned fl = s ? sets[s - 1] : 0;
            for (size_t i = 0; i < RPL_MEASURE_STRIDE * (size_t)nv; i++)
                un[i] = scratch[i] = 1234.5; /* every double must be written */
            rpl_measure_unit_get(fl)(tris, nt, nv, x, thr, un);
            assert_memory_equal(un, un_ref, sizeof(double) * RPL_MEASURE_STRIDE * nv);
            const double got = rpl_measure_chords_get(fl)(tris, nt, nv, rec, thr, un, scratch);
            if (memcmp(&got, &ref, sizeof got))
                fail_msg("measure, set %u, trial %d: %.17g against %.17g", fl, trial, got, ref);
            for (size_t n = 3 * (size_t)nv - 5; n <= 3 * (size_t)nv; n++) { /* tails */
                double se_ref = 0;
                for (size_t i = 0; i < n; i++) {
                    const double d = (double)rec[i] - x[i];
                    se_ref += d * d;
                }
                const double se = rpl_measure_sq_err_get(fl)(rec, x, n);
                if (memcmp(&se, &se_ref, sizeof se))
                    fail_msg("squared error, set %u, trial %d: %.17g against %.17g", fl, trial,
                             se, se_ref);
            }
        }
        free(tris);
        free(x);
        free(rec);
        free(un);
        free(un_ref);
        free(scratch);
    }
}

/* The adapter's per-frame vertex normals (encode/decimate.h, rpl_decimate_normals_with())
 * and its centring (rpl_decimate_center_with()):
 * every version against the C reference, bit for bit, on random triangles (repeated corners:
 * zero-area ones, and vertices no triangle uses) at varied scales. */
static void test_decimate_normals_kernels(void **state)
{
    (void)state;
    find_sets();
    rng_state = 0x6a09e667f3bcc909ull;
    for (int trial = 0; trial < 24; trial++) {
        const uint32_t nv = 4 + rnd_below(300), nt = 1 + rnd_below(3 * nv);
        uint32_t *tris = malloc(sizeof(uint32_t) * 3 * nt);
        double *P = malloc(sizeof(double) * 3 * nv), *ref = malloc(sizeof(double) * 3 * nv),
               *got = malloc(sizeof(double) * 3 * nv);
        assert_true(tris && P && ref && got);
        for (uint32_t i = 0; i < 3 * nt; i++)
            tris[i] = rnd_below(4) ? rnd_below(nv / 2 + 1) : rnd_below(nv);
        const int e = 1 + (int)rnd_below(20);
        for (uint32_t i = 0; i < 3 * nv; i++)
            P[i] = rnd_below(16) ? rnd_double(e) : 0.0;
        rpl_decimate_normals_with(0, tris, nt, nv, P, ref);
        /* the centring too: random floats, a copy of P's values */
        float *xyz = malloc(sizeof(float) * 3 * nv);
        assert_non_null(xyz);
        for (uint32_t i = 0; i < 3 * nv; i++)
            xyz[i] = (float)P[i] + (float)(trial % 3) * 1000.0f;
        double *C0 = malloc(sizeof(double) * 3 * nv), *C1 = malloc(sizeof(double) * 3 * nv);
        assert_true(C0 && C1);
        const double d0 = rpl_decimate_center_with(0, xyz, nv, C0);
        for (unsigned s = 0; s < nsets; s++) {
            for (uint32_t i = 0; i < 3 * nv; i++)
                C1[i] = 1234.5;
            const double d1 = rpl_decimate_center_with(sets[s], xyz, nv, C1);
            assert_memory_equal(&d1, &d0, sizeof d0);
            assert_memory_equal(C1, C0, sizeof(double) * 3 * nv);
        }
        free(xyz);
        free(C0);
        free(C1);
        for (unsigned s = 0; s < nsets; s++) {
            for (uint32_t i = 0; i < 3 * nv; i++)
                got[i] = 1234.5;
            rpl_decimate_normals_with(sets[s], tris, nt, nv, P, got);
            assert_memory_equal(got, ref, sizeof(double) * 3 * nv);
        }
        free(tris);
        free(P);
        free(ref);
        free(got);
    }
}

/* rpl_win_cov_damped_with(): every version against the C reference, bit for bit, at every L,
 * trajectories of varied scale (zero ones among them), added onto a nonzero matrix. */
static void test_win_cov_damped_kernels(void **state)
{
    (void)state;
    find_sets();
    rng_state = 0xbb67ae8584caa73bull;
    enum { N = 37 };
    static double x[N * RPL_WIN_MAX];
    for (uint32_t L = 1; L <= RPL_WIN_MAX; L++) {
        for (uint32_t i = 0; i < N; i++) {
            const int e = (int)rnd_below(12);
            for (uint32_t t = 0; t < RPL_WIN_MAX; t++)
                x[i * RPL_WIN_MAX + t] = i % 7 == 3 ? 0.0 : rnd_double(e);
        }
        static double ref[RPL_WIN_MAX][RPL_WIN_MAX], got[RPL_WIN_MAX][RPL_WIN_MAX];
        for (uint32_t t = 0; t < RPL_WIN_MAX; t++)
            for (uint32_t t2 = 0; t2 < RPL_WIN_MAX; t2++)
                ref[t][t2] = rnd_double(2);
        memcpy(got, ref, sizeof got);
        const double damp = L % 3 ? RPL_WIN_KLT_DAMP : 0.0;
        rpl_win_cov_damped_with(0, x, N, L, damp, ref);
        for (unsigned s = 0; s < nsets; s++) {
            static double g[RPL_WIN_MAX][RPL_WIN_MAX];
            memcpy(g, got, sizeof g);
            rpl_win_cov_damped_with(sets[s], x, N, L, damp, g);
            assert_memory_equal(g, ref, sizeof g);
        }
    }
}

/* rpl_decimate_quadrics_with(): every version against the C reference, bit for bit, on a
 * grid (boundary constraints) and a sphere at random positions of varied scale, some
 * triangles collapsed to no area (a vertex moved onto a neighbour). */
static void test_decimate_quadrics_kernels(void **state)
{
    (void)state;
    find_sets();
    rng_state = 0x3c6ef372fe94f82bull;
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    for (int trial = 0; trial < 8; trial++) {
        rpl_anim a;
        assert_int_equal(trial % 2 ? synth_sphere(&a, 9, 13, 1) : synth_grid(&a, 11, 7, 1),
                         RPL_OK);
        const uint32_t nv = a.mesh.nverts;
        rpl_topology t;
        assert_int_equal(rpl_topology_build(&t, NULL, a.mesh.tris, a.mesh.ntris, nv, NULL),
                         RPL_OK);
        double *P = malloc(sizeof(double) * 3 * nv);
        rpl_quadric *ref = malloc(sizeof *ref * nv), *got = malloc(sizeof *got * nv);
        assert_true(P && ref && got);
        const int e = (int)rnd_below(16);
        for (uint32_t i = 0; i < 3 * nv; i++)
            P[i] = trial < 2 ? a.frames[i] : rnd_double(e);
        for (uint32_t v = 1; v < nv; v += 1 + rnd_below(9)) /* collapsed onto v - 1 */
            memcpy(P + 3 * (size_t)v, P + 3 * (size_t)(v - 1), 3 * sizeof *P);
        const double mref = rpl_decimate_quadrics_with(0, &t, a.mesh.tris, a.mesh.ntris, P, &dp,
                                                       1.0, ref);
        for (unsigned s = 0; s < nsets; s++) {
            memset(got, 0x5a, sizeof *got * nv);
            const double m = rpl_decimate_quadrics_with(sets[s], &t, a.mesh.tris, a.mesh.ntris,
                                                        P, &dp, 1.0, got);
            assert_memory_equal(&m, &mref, sizeof m);
            assert_memory_equal(got, ref, sizeof *got * nv);
        }
        free(P);
        free(ref);
        free(got);
        rpl_topology_free(&t);
        rpl_anim_free(&a);
    }
}

/* rpl_encode_loop_lag_means(): every version against the formula it replaced (each lag's
 * mean over f >= L and the sampled vertices, in that order, of the centred distance computed
 * from the floats), bit for bit, on a looping grid and random motion of several sizes (the
 * sampling stride 1 and above, frames fewer than twice the longest lag). */
static void test_loop_lag_means(void **state)
{
    (void)state;
    find_sets();
    rng_state = 0xa54ff53a5f1d36f1ull;
    const uint32_t sizes[][3] = {{5, 4, 9}, {23, 13, 150}, {40, 30, 140}, {9, 9, 3}};
    for (unsigned z = 0; z < sizeof sizes / sizeof sizes[0]; z++) {
        rpl_anim a;
        assert_int_equal(synth_grid(&a, sizes[z][0], sizes[z][1], sizes[z][2]), RPL_OK);
        const uint32_t nv = a.mesh.nverts, nf = a.nframes;
        for (uint32_t f = 0; f < nf; f++)
            for (uint32_t i = 0; i < 3 * nv; i++)
                a.frames[3 * (size_t)nv * f + i] += (float)(z % 2 ? sin(0.7 * f + i)
                                                                   : rnd_double(3));
        const uint32_t maxl = nf / 2 < RPL_COEF_MAX_LAG ? nf / 2 : RPL_COEF_MAX_LAG;
        const uint32_t stride = nv > 256 ? nv / 256 : 1;
        double ref[RPL_COEF_MAX_LAG + 1] = {0}, *cen = malloc(sizeof(double) * 3 * nf);
        assert_non_null(cen);
        for (uint32_t f = 0; f < nf; f++) {
            double c[3] = {0, 0, 0};
            const float *x = a.frames + 3 * (size_t)nv * f;
            for (uint32_t v = 0; v < nv; v++)
                for (int k = 0; k < 3; k++)
                    c[k] += x[3 * (size_t)v + k];
            for (int k = 0; k < 3; k++)
                cen[3 * f + k] = c[k] / nv;
        }
        for (uint32_t L = 1; maxl >= 2 && L <= maxl; L++) {
            double sum = 0;
            uint64_t cnt = 0;
            for (uint32_t f = L; f < nf; f++) {
                const float *x = a.frames + 3 * (size_t)nv * f, *y = x - 3 * (size_t)nv * L;
                for (uint32_t v = 0; v < nv; v += stride) {
                    double e = 0;
                    for (int k = 0; k < 3; k++) {
                        double dd = ((double)x[3 * (size_t)v + k] - cen[3 * f + k]) -
                                    ((double)y[3 * (size_t)v + k] - cen[3 * (f - L) + k]);
                        e += dd * dd;
                    }
                    sum += sqrt(e);
                    cnt++;
                }
            }
            ref[L] = cnt ? sum / (double)cnt : 0;
        }
        free(cen);
        for (unsigned s = 0; s <= nsets; s++) {
            double m[RPL_COEF_MAX_LAG + 1];
            const int got = rpl_encode_loop_lag_means(&a, s ? sets[s - 1] : 0, m);
            assert_int_equal(got, maxl >= 2 ? (int)maxl : 0);
            if (maxl >= 2)
                assert_memory_equal(m, ref, sizeof m);
        }
        rpl_anim_free(&a);
    }
}

/* rpl_quadric_eval_diff() (encode/quadric.h: two evaluations in a vector) against two calls of
 * rpl_quadric_eval(), bit for bit: random quadrics (some negative: the clamp to 0) and points
 * of varied scale. */
static void test_quadric_eval_diff(void **state)
{
    (void)state;
    rng_state = 0x510e527fade682d1ull;
    for (int i = 0; i < 20000; i++) {
        const int e = (int)rnd_below(12);
        rpl_quadric q = {rnd_double(e), rnd_double(e), rnd_double(e), rnd_double(e),
                         rnd_double(e), rnd_double(e), rnd_double(e), rnd_double(e),
                         rnd_double(e), rnd_double(e)};
        if (i % 2) { /* a point quadric: >= 0 up to rounding */
            memset(&q, 0, sizeof q);
            const double x[3] = {rnd_double(e), rnd_double(e), rnd_double(e)};
            rpl_quadric_add_point(&q, x, fabs(rnd_double(4)));
        }
        const double p[3] = {rnd_double(e), rnd_double(e), rnd_double(e)},
                     r[3] = {rnd_double(e), rnd_double(e), rnd_double(e)};
        const double want = rpl_quadric_eval(&q, p) - rpl_quadric_eval(&q, r);
        const double got = rpl_quadric_eval_diff(&q, p, r);
        if (memcmp(&got, &want, sizeof got))
            fail_msg("quadric %d: %.17g against %.17g", i, got, want);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cpu_flags),
        cmocka_unit_test(test_sweep_kernels),
        cmocka_unit_test(test_start_kernels),
        cmocka_unit_test(test_small_kernels),
        cmocka_unit_test(test_frame_kernels),
        cmocka_unit_test(test_pyramid_kernels),
        cmocka_unit_test(test_normal_kernels),
        cmocka_unit_test(test_winforward_kernels),
        cmocka_unit_test(test_winresidual_kernels),
        cmocka_unit_test(test_win_learned_basis),
        cmocka_unit_test(test_win_learned_decode),
        cmocka_unit_test(test_win_klt),
        cmocka_unit_test(test_win_learned_sets),
        cmocka_unit_test(test_win_cov_damped),
        cmocka_unit_test(test_winframe_kernels),
        cmocka_unit_test(test_measure_kernels),
        cmocka_unit_test(test_decimate_normals_kernels),
        cmocka_unit_test(test_win_cov_damped_kernels),
        cmocka_unit_test(test_decimate_quadrics_kernels),
        cmocka_unit_test(test_loop_lag_means),
        cmocka_unit_test(test_quadric_eval_diff),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
