/* The metrics (src/metrics): known answers derived from the geometry, exact zeros for a
 * sequence against itself, the API contract, and agreement with the peer harness
 * (/work/shared/bench/eval.py) on a small synthetic animation. docs/metrics.md has the
 * definitions being tested. */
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

#include "common/normals.h"
#include "metrics/percentile.h"
#include "synth.h"

static const double PI = 3.14159265358979323846;
static const double DEG = 180.0 / 3.14159265358979323846;

/* ---------------------------------------------------------------- helpers */

/* A hand-built animation: nv vertices, nt triangles, nf frames (zeroed positions). */
typedef struct anim {
    rpl_mesh mesh;
    uint32_t nframes;
    float *frames;
} anim;

static void anim_init(anim *a, uint32_t nv, uint32_t nt, uint32_t nf)
{
    memset(a, 0, sizeof *a);
    a->mesh.nverts = nv;
    a->mesh.ntris = nt;
    a->mesh.tris = calloc(3 * (size_t)nt + 1, sizeof(uint32_t));
    a->nframes = nf;
    a->frames = calloc(3 * (size_t)nv * nf + 1, sizeof(float));
    assert_non_null(a->mesh.tris);
    assert_non_null(a->frames);
}

static void anim_release(anim *a)
{
    free(a->mesh.tris);
    free(a->frames);
    memset(a, 0, sizeof *a);
}

static float *frame_of(const anim *a, uint32_t f)
{
    return a->frames + 3 * (size_t)a->mesh.nverts * f;
}

static void set_vertex(float *p, uint32_t v, double x, double y, double z)
{
    p[3 * v] = (float)x;
    p[3 * v + 1] = (float)y;
    p[3 * v + 2] = (float)z;
}

/* The (nx+1) x (ny+1) vertex grid with spacing s at z = 0, quads split along v00-v11
 * (the triangulation of synth_grid). */
static void grid_tris(uint32_t *t, unsigned nx, unsigned ny)
{
    for (unsigned j = 0; j < ny; j++)
        for (unsigned i = 0; i < nx; i++) {
            uint32_t v00 = j * (nx + 1) + i, v10 = v00 + 1, v01 = v00 + nx + 1, v11 = v01 + 1;
            *t++ = v00; *t++ = v10; *t++ = v11;
            *t++ = v00; *t++ = v11; *t++ = v01;
        }
}

static void grid_frame(float *p, unsigned nx, unsigned ny, double s, double ox, double oy)
{
    for (unsigned j = 0; j <= ny; j++)
        for (unsigned i = 0; i <= nx; i++)
            set_vertex(p, j * (nx + 1) + i, ox + s * i, oy + s * j, 0.0);
}

/* Runs both passes over nf frames of orig and dec (3*nv floats per frame). */
static int evaluate(const rpl_mesh *mesh, const float *orig, const float *dec, uint32_t nf,
                    rpl_metrics_result *r)
{
    rpl_metrics *m = NULL;
    int st = rpl_metrics_create(&m, mesh, 0);
    if (st)
        return st;
    const size_t n3 = 3 * (size_t)mesh->nverts;
    for (uint32_t f = 0; f < nf && !st; f++)
        st = rpl_metrics_add_reference(m, orig + n3 * f);
    for (uint32_t f = 0; f < nf && !st; f++)
        st = rpl_metrics_add_frame(m, orig + n3 * f, dec + n3 * f);
    if (!st)
        st = rpl_metrics_finish(m, r);
    rpl_metrics_destroy(&m);
    assert_null(m);
    return st;
}

static void assert_close(double got, double want, double rel, const char *what)
{
    double tol = rel * fmax(fabs(want), 1e-300);
    if (!(fabs(got - want) <= tol))
        fail_msg("%s: got %.17g, want %.17g (rel tol %g)", what, got, want, rel);
}

static void assert_all_zero(const rpl_metrics_result *r, const char *what)
{
    const double v[] = {r->rms, r->max_error, r->max_error_abs, r->kg, r->normal_mean_deg,
                        r->normal_rms_deg, r->normal_p95_deg, r->sted, r->sted_s, r->sted_t};
    const char *names[] = {"rms", "max_error", "max_error_abs", "kg", "normal_mean_deg",
                           "normal_rms_deg", "normal_p95_deg", "sted", "sted_s", "sted_t"};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (v[i] != 0.0)
            fail_msg("%s: %s of a sequence against itself is %.17g, not 0", what, names[i],
                     v[i]);
    assert_int_equal(r->normal_degenerate, 0);
}

/* ---------------------------------------------------------------- rate */

static void test_bpvf(void **state)
{
    (void)state;
    assert_true(rpl_bpvf(1000, 10, 20) == 40.0);       /* 8000 bits / 200 vertex-frames */
    assert_true(rpl_bpvf(3, 1, 1) == 24.0);
    assert_true(rpl_bpvf(0, 5, 5) == 0.0);
    assert_true(rpl_bpvf(100, 0, 5) == 0.0);
    assert_true(rpl_bpvf(100, 5, 0) == 0.0);
    /* no 32-bit overflow in V * F or 8 * bytes */
    assert_true(rpl_bpvf(UINT64_C(1) << 40, 1u << 24, 1u << 20) == 0.5); /* 2^43 / 2^44 */
}

/* ---------------------------------------------------------------- exact zeros */

static void check_self_zero(const rpl_anim *a, const char *what)
{
    rpl_metrics_result r;
    assert_int_equal(evaluate(&a->mesh, a->frames, a->frames, a->nframes, &r), RPL_OK);
    assert_all_zero(&r, what);
    assert_int_equal(r.frames, a->nframes);
    assert_int_equal(r.vertices, a->mesh.nverts);
    assert_true(r.diagonal > 0.0);
}

static void test_self_is_zero(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 7, 5, 6), RPL_OK);
    check_self_zero(&a, "grid");
    rpl_anim_free(&a);
    assert_int_equal(synth_sphere(&a, 6, 9, 5), RPL_OK);
    check_self_zero(&a, "sphere");
    /* a closed sphere has no degenerate normal: every vertex-frame counts */
    rpl_metrics_result r;
    assert_int_equal(evaluate(&a.mesh, a.frames, a.frames, a.nframes, &r), RPL_OK);
    assert_int_equal(r.normal_count, (uint64_t)a.mesh.nverts * a.nframes);
    rpl_anim_free(&a);
    assert_int_equal(synth_two_components(&a, 5, 4), RPL_OK);
    check_self_zero(&a, "two components");
    rpl_anim_free(&a);
}

/* One frame: still exactly zero, and no temporal part. */
static void test_single_frame(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 4, 6, 1), RPL_OK);
    check_self_zero(&a, "sphere, one frame");
    float *d = malloc(sizeof(float) * 3 * a.mesh.nverts);
    assert_non_null(d);
    for (uint32_t i = 0; i < 3 * a.mesh.nverts; i++)
        d[i] = a.frames[i] * 2.0f; /* exact in float */
    rpl_metrics_result r;
    assert_int_equal(evaluate(&a.mesh, a.frames, d, 1, &r), RPL_OK);
    assert_true(r.sted_t == 0.0);
    assert_true(r.rms > 0.0);
    /* uniform scaling: every relative edge change is 1, so their deviation is ~0 */
    assert_true(r.sted_s < 1e-12);
    free(d);
    rpl_anim_free(&a);
}

/* ---------------------------------------------------------------- positions and KG */

/* A 3x3-vertex grid (spacing 0.5) translated by (0.5 f, 0, 0) in frame f, nf frames, in o;
 * dec equals it except frame 2, moved by (dx, dy, dz) and its centre vertex by bump more in z.
 * All coordinates are exact in float. */
static void translated_grid(anim *o, anim *dec, unsigned nf, double dx, double dy, double dz,
                            float bump)
{
    anim_init(o, 9, 8, nf);
    anim_init(dec, 9, 8, nf);
    grid_tris(o->mesh.tris, 2, 2);
    for (unsigned f = 0; f < nf; f++) {
        grid_frame(frame_of(o, f), 2, 2, 0.5, 0.5 * f, 0.0);
        grid_frame(frame_of(dec, f), 2, 2, 0.5, 0.5 * f, 0.0);
    }
    float *p = frame_of(dec, 2);
    for (uint32_t v = 0; v < 9; v++) {
        p[3 * v] += (float)dx;
        p[3 * v + 1] += (float)dy;
        p[3 * v + 2] += (float)dz + (v == 4 ? bump : 0.0f);
    }
}

/* translated_grid() without a bump: the errors known in closed form. */
static void test_translation_known(void **state)
{
    (void)state;
    const unsigned nf = 4;
    const double dx = 0.25, dy = -0.5, dz = 0.125;
    anim o, dec;
    translated_grid(&o, &dec, nf, dx, dy, dz, 0.0f);
    rpl_metrics_result r;
    assert_int_equal(evaluate(&o.mesh, o.frames, dec.frames, nf, &r), RPL_OK);

    /* bbox of the whole original: x in [0, 1 + 0.5 * 3], y in [0, 1], z = 0 */
    const double diag = sqrt(2.5 * 2.5 + 1.0);
    const double dn = sqrt(dx * dx + dy * dy + dz * dz);
    assert_close(r.diagonal, diag, 1e-15, "diagonal");
    /* 9 of the 36 vertex-frames are off by |d| */
    assert_close(r.rms, sqrt(9 * dn * dn / 36.0) / diag, 1e-14, "rms");
    assert_close(r.max_error_abs, dn, 1e-15, "max_error_abs");
    assert_close(r.max_error, dn / diag, 1e-15, "max_error");
    /* KG: per frame sum |p - c|^2 = 2 coordinates * 3 rows * (0.25 + 0 + 0.25) = 3 */
    assert_close(r.kg, 100.0 * sqrt(9 * dn * dn) / sqrt(3.0 * nf), 1e-14, "kg");
    /* a translation keeps normals and edge lengths bit for bit */
    assert_true(r.normal_mean_deg == 0.0 && r.normal_p95_deg == 0.0);
    assert_int_equal(r.normal_count, 36);
    assert_true(r.sted_s == 0.0);
    /* temporal: frames 1->2 and 2->3 of every vertex change; dt = mean edge length of the
     * grid: 12 edges of 0.5 and 4 diagonals of 0.5 sqrt 2 */
    const double dt = (12 * 0.5 + 4 * 0.5 * sqrt(2.0)) / 16.0;
    const double t0 = sqrt(0.25 + dt * dt);
    const double ta = sqrt((0.5 + dx) * (0.5 + dx) + dy * dy + dz * dz + dt * dt);
    const double tb = sqrt((0.5 - dx) * (0.5 - dx) + dy * dy + dz * dz + dt * dt);
    const double sted_t = 9 * (fabs(ta - t0) + fabs(tb - t0)) / t0 / (9.0 * (nf - 1));
    assert_close(r.sted_t, sted_t, 1e-12, "sted_t");
    assert_close(r.sted, 0.5 * sted_t, 1e-12, "sted");
    anim_release(&o);
    anim_release(&dec);
}

/* The per-frame errors: the translated frame alone carries the error, on the sequence's
 * diagonal; its KG is against its own spread; the frames' shares add up to the totals. */
static void test_per_frame(void **state)
{
    (void)state;
    const unsigned nf = 4;
    const double dx = 0.25, dy = -0.5, dz = 0.125;
    anim o, dec;
    translated_grid(&o, &dec, nf, dx, dy, dz, 0.25f); /* a bump: normals change in frame 2 only */
    rpl_metrics *m = NULL;
    rpl_metrics_frame fr;
    assert_int_equal(rpl_metrics_create(&m, &o.mesh, 0), RPL_OK);
    for (uint32_t f = 0; f < nf; f++)
        assert_int_equal(rpl_metrics_add_reference(m, frame_of(&o, f)), RPL_OK);
    assert_int_equal(rpl_metrics_frame_result(m, &fr), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_metrics_frame_result(NULL, &fr), RPL_ERR_INVALID_ARG);
    const double diag = sqrt(2.5 * 2.5 + 1.0);
    double sum_ang = 0, sum_sted_s = 0, sum_sted_t = 0, max_err = 0;
    uint64_t count = 0;
    for (uint32_t f = 0; f < nf; f++) {
        assert_int_equal(rpl_metrics_add_frame(m, frame_of(&o, f), frame_of(&dec, f)), RPL_OK);
        assert_int_equal(rpl_metrics_frame_result(m, &fr), RPL_OK);
        assert_int_equal(fr.frame, f);
        assert_int_equal(fr.normal_count, 9);
        if (f != 2) {
            assert_true(fr.rms == 0.0 && fr.max_error == 0.0 && fr.kg == 0.0);
            assert_true(fr.normal_mean_deg == 0.0 && fr.sted_s == 0.0);
        } else {
            /* 8 vertices off by |d|, the centre by |d + 0.25 z| */
            const double d8 = dx * dx + dy * dy + dz * dz;
            const double d1 = dx * dx + dy * dy + (dz + 0.25) * (dz + 0.25);
            assert_close(fr.rms, sqrt((8 * d8 + d1) / 9.0) / diag, 1e-6, "frame rms");
            assert_close(fr.max_error_abs, sqrt(d1), 1e-6, "frame max_error_abs");
            assert_close(fr.max_error, sqrt(d1) / diag, 1e-6, "frame max_error");
            /* the frame's spread about its centroid: 3 (test_translation_known) */
            assert_close(fr.kg, 100.0 * sqrt(8 * d8 + d1) / sqrt(3.0), 1e-6, "frame kg");
            assert_true(fr.normal_mean_deg > 0.0 && fr.normal_rms_deg >= fr.normal_mean_deg);
            assert_true(fr.sted_s > 0.0);
        }
        if (f == 0)
            assert_true(fr.sted_t == 0.0);
        else if (f == 2 || f == 3)
            assert_true(fr.sted_t > 0.0); /* the motion into and out of frame 2 */
        sum_ang += fr.normal_mean_deg * (double)fr.normal_count;
        count += fr.normal_count;
        sum_sted_s += fr.sted_s;
        sum_sted_t += fr.sted_t;
        max_err = fmax(max_err, fr.max_error);
    }
    rpl_metrics_result r;
    assert_int_equal(rpl_metrics_finish(m, &r), RPL_OK);
    assert_int_equal(count, r.normal_count);
    assert_close(sum_ang / (double)count, r.normal_mean_deg, 1e-12, "normal mean of frames");
    assert_close(sum_sted_s / nf, r.sted_s, 1e-12, "sted_s of frames");
    assert_close(sum_sted_t / (nf - 1), r.sted_t, 1e-12, "sted_t of frames");
    assert_true(max_err == r.max_error);
    rpl_metrics_destroy(&m);
    anim_release(&o);
    anim_release(&dec);
}

/* ---------------------------------------------------------------- STED */

/* A rigid rotation of the whole sequence keeps every edge length: no spatial STED, while
 * the positions and normals are off. 90 degrees about z is exact in float, so the edge
 * lengths (and the temporal edges) are bit-identical; a general rotation rounds the
 * positions, so its spatial part is only ~1e-7. */
static void test_rotation(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 8, 12, 6), RPL_OK);
    const size_t n = 3 * (size_t)a.mesh.nverts * a.nframes;
    float *d = malloc(sizeof(float) * n);
    assert_non_null(d);
    for (size_t i = 0; i < n; i += 3) {
        d[i] = -a.frames[i + 1];
        d[i + 1] = a.frames[i];
        d[i + 2] = a.frames[i + 2];
    }
    rpl_metrics_result r;
    assert_int_equal(evaluate(&a.mesh, a.frames, d, a.nframes, &r), RPL_OK);
    assert_true(r.sted_s <= 1e-12);
    assert_true(r.sted_t <= 1e-12);
    assert_true(r.rms > 0.1 && r.kg > 10.0 && r.normal_mean_deg > 10.0);

    /* 30 degrees about the axis (1, 2, 2) / 3 (Rodrigues) */
    const double k[3] = {1.0 / 3, 2.0 / 3, 2.0 / 3}, c = cos(PI / 6), sn = sin(PI / 6);
    for (size_t i = 0; i < n; i += 3) {
        const double x[3] = {a.frames[i], a.frames[i + 1], a.frames[i + 2]};
        const double kx = k[0] * x[0] + k[1] * x[1] + k[2] * x[2];
        const double cr[3] = {k[1] * x[2] - k[2] * x[1], k[2] * x[0] - k[0] * x[2],
                              k[0] * x[1] - k[1] * x[0]};
        for (int j = 0; j < 3; j++)
            d[i + j] = (float)(x[j] * c + cr[j] * sn + k[j] * kx * (1 - c));
    }
    assert_int_equal(evaluate(&a.mesh, a.frames, d, a.nframes, &r), RPL_OK);
    assert_true(r.sted_s < 1e-6);
    assert_true(r.rms > 0.05 && r.kg > 10.0 && r.normal_mean_deg > 10.0);
    free(d);
    rpl_anim_free(&a);
}

/* A triangle translated by (0.25 f, 0, 0); the decoded one moves twice as fast. The shapes
 * are identical (spatial part 0), and each temporal edge changes from
 * sqrt(0.25^2 + dt^2) to sqrt(0.5^2 + dt^2), dt = (1 + 1 + sqrt 2) / 3. */
static void test_sted_temporal_scaled_motion(void **state)
{
    (void)state;
    const uint32_t nf = 5;
    anim o, d;
    anim_init(&o, 3, 1, nf);
    anim_init(&d, 3, 1, nf);
    const uint32_t tri[3] = {0, 1, 2};
    memcpy(o.mesh.tris, tri, sizeof tri);
    for (uint32_t f = 0; f < nf; f++) {
        const double xo = 0.25 * f, xd = 0.5 * f;
        set_vertex(frame_of(&o, f), 0, xo, 0, 0);
        set_vertex(frame_of(&o, f), 1, xo + 1, 0, 0);
        set_vertex(frame_of(&o, f), 2, xo, 1, 0);
        set_vertex(frame_of(&d, f), 0, xd, 0, 0);
        set_vertex(frame_of(&d, f), 1, xd + 1, 0, 0);
        set_vertex(frame_of(&d, f), 2, xd, 1, 0);
    }
    rpl_metrics_result r;
    assert_int_equal(evaluate(&o.mesh, o.frames, d.frames, nf, &r), RPL_OK);
    const double dt = (2.0 + sqrt(2.0)) / 3.0;
    const double t0 = sqrt(0.0625 + dt * dt), t1 = sqrt(0.25 + dt * dt);
    assert_true(r.sted_s == 0.0);
    assert_close(r.sted_t, (t1 - t0) / t0, 1e-13, "sted_t");
    assert_close(r.sted, 0.5 * (t1 - t0) / t0, 1e-13, "sted");
    assert_true(r.normal_mean_deg == 0.0);
    anim_release(&o);
    anim_release(&d);
}

/* Spatial STED by hand: one triangle (0,0,0), (4,0,0), (0,3,0) (edges 4, 3, 5) whose decoded
 * edge of length 4 is stretched to 5 ((5,0,0): the edges become 5, 3, sqrt 34). Every vertex
 * sees all three edges; a = (1/4, 0, (sqrt 34 - 5)/5) weighted by (4, 3, 5). */
static void test_sted_spatial_known(void **state)
{
    (void)state;
    anim o, d;
    anim_init(&o, 3, 1, 1);
    anim_init(&d, 3, 1, 1);
    const uint32_t tri[3] = {0, 1, 2};
    memcpy(o.mesh.tris, tri, sizeof tri);
    set_vertex(o.frames, 0, 0, 0, 0);
    set_vertex(o.frames, 1, 4, 0, 0);
    set_vertex(o.frames, 2, 0, 3, 0);
    set_vertex(d.frames, 0, 0, 0, 0);
    set_vertex(d.frames, 1, 5, 0, 0);
    set_vertex(d.frames, 2, 0, 3, 0);
    rpl_metrics_result r;
    assert_int_equal(evaluate(&o.mesh, o.frames, d.frames, 1, &r), RPL_OK);
    const double w[3] = {4, 3, 5}, a[3] = {0.25, 0.0, (sqrt(34.0) - 5.0) / 5.0};
    double s0 = 0, s1 = 0, s2 = 0;
    for (int i = 0; i < 3; i++) {
        s0 += w[i];
        s1 += w[i] * a[i];
    }
    for (int i = 0; i < 3; i++)
        s2 += w[i] * (a[i] - s1 / s0) * (a[i] - s1 / s0);
    assert_close(r.sted_s, sqrt(s2 / s0), 1e-13, "sted_s");
    assert_true(r.sted_t == 0.0);
    assert_close(r.sted, r.sted_s, 0, "sted (one frame)");
    anim_release(&o);
    anim_release(&d);
}

/* ---------------------------------------------------------------- normals */

/* A flat 3x3 grid (spacing s) whose centre vertex 4 is raised by h in the decoded frame.
 * Worked out from the cross products of the triangles (quads split along v00-v11):
 * - corners 0 and 8 have the triangles (0,1,4), (0,4,3) [resp. (4,5,8), (4,8,7)], normals
 *   (0,-sh,s^2) + (-hs,0,s^2): tilt atan(sqrt2 h s / 2s^2) = atan(h / (sqrt2 s));
 * - edge midpoints 1, 3, 5, 7 have two tilted triangles and one flat one, e.g. vertex 1:
 *   (0,-sh,s^2) + (sh,-sh,s^2) + (0,0,s^2): tilt atan(sqrt5 h / (3 s));
 * - corners 2 and 6 touch no triangle of vertex 4: 0;
 * - the centre: the normal of an interior vertex is twice the vector area of its ring
 *   polygon, which does not depend on the vertex itself: 0. */
static void test_normals_bump(void **state)
{
    (void)state;
    const double s = 0.5, h = 0.5;
    anim o, d;
    anim_init(&o, 9, 8, 1);
    anim_init(&d, 9, 8, 1);
    grid_tris(o.mesh.tris, 2, 2);
    grid_frame(o.frames, 2, 2, s, 0, 0);
    grid_frame(d.frames, 2, 2, s, 0, 0);
    d.frames[3 * 4 + 2] = (float)h;
    rpl_metrics_result r;
    assert_int_equal(evaluate(&o.mesh, o.frames, d.frames, 1, &r), RPL_OK);
    const double ac = atan(h / (sqrt(2.0) * s)) * DEG, am = atan(sqrt(5.0) * h / (3 * s)) * DEG;
    assert_int_equal(r.normal_count, 9);
    assert_int_equal(r.normal_degenerate, 0);
    assert_close(r.normal_mean_deg, (2 * ac + 4 * am) / 9, 1e-12, "normal mean");
    assert_close(r.normal_rms_deg, sqrt((2 * ac * ac + 4 * am * am) / 9), 1e-12, "normal rms");
    /* sorted: 0 0 0 ac ac am am am am; index 0.95 * 8 = 7.6 lies between two am */
    assert_true(ac < am);
    assert_close(r.normal_p95_deg, am, 1e-6, "normal p95"); /* stored as float */
    assert_close(r.max_error_abs, h, 1e-15, "max error");
    anim_release(&o);
    anim_release(&d);
}

/* Two separate triangles and a vertex no triangle uses. Original: triangle A proper,
 * triangle B collinear (degenerate normals: its vertices are skipped, whatever the decoded
 * frame holds), vertex 6 has a zero normal (skipped). Decoded: A collapsed onto a line (its
 * three normals are degenerate: 90 degrees each), B proper. */
static void test_normals_degenerate(void **state)
{
    (void)state;
    anim o, d;
    anim_init(&o, 7, 2, 1);
    anim_init(&d, 7, 2, 1);
    const uint32_t tris[6] = {0, 1, 2, 3, 4, 5};
    memcpy(o.mesh.tris, tris, sizeof tris);
    set_vertex(o.frames, 0, 0, 0, 0);
    set_vertex(o.frames, 1, 1, 0, 0);
    set_vertex(o.frames, 2, 0, 1, 0);
    set_vertex(o.frames, 3, 2, 0, 0);
    set_vertex(o.frames, 4, 3, 0, 0);
    set_vertex(o.frames, 5, 4, 0, 0);
    set_vertex(o.frames, 6, 5, 5, 5);
    memcpy(d.frames, o.frames, sizeof(float) * 21);
    set_vertex(d.frames, 2, 2, 0, 0);
    set_vertex(d.frames, 5, 2, 1, 0);
    rpl_metrics_result r;
    assert_int_equal(evaluate(&o.mesh, o.frames, d.frames, 1, &r), RPL_OK);
    assert_int_equal(r.normal_count, 3);
    assert_int_equal(r.normal_degenerate, 3);
    assert_true(r.normal_mean_deg == 90.0 && r.normal_rms_deg == 90.0 &&
                r.normal_p95_deg == 90.0);
    /* against itself: only A's vertices count, all exactly 0 */
    assert_int_equal(evaluate(&o.mesh, o.frames, o.frames, 1, &r), RPL_OK);
    assert_int_equal(r.normal_count, 3);
    assert_all_zero(&r, "degenerate mesh");
    anim_release(&o);
    anim_release(&d);
}

/* The degenerate threshold: |n| <= 1e-12 diag^2. A unit right triangle sets the bbox
 * (diag^2 = 2, threshold 2e-12); two tiny right triangles inside it have normals of length
 * ex * ey (their float legs): ~0.49e-12 (degenerate) and ~4e-12 (not). */
static void test_normals_threshold(void **state)
{
    (void)state;
    anim o, d;
    anim_init(&o, 9, 3, 1);
    anim_init(&d, 9, 3, 1);
    const uint32_t tris[9] = {0, 1, 2, 3, 4, 5, 6, 7, 8};
    memcpy(o.mesh.tris, tris, sizeof tris);
    set_vertex(o.frames, 0, 0, 0, 0);
    set_vertex(o.frames, 1, 1, 0, 0);
    set_vertex(o.frames, 2, 0, 1, 0);
    set_vertex(o.frames, 3, 0.25, 0.25, 0);
    set_vertex(o.frames, 4, 0.25 + 0.7e-6, 0.25, 0);
    set_vertex(o.frames, 5, 0.25, 0.25 + 0.7e-6, 0);
    set_vertex(o.frames, 6, 0.5, 0.25, 0);
    set_vertex(o.frames, 7, 0.5 + 2e-6, 0.25, 0);
    set_vertex(o.frames, 8, 0.5, 0.25 + 2e-6, 0);
    const double thr = rpl_normal_threshold(sqrt(2.0));
    const double small = ((double)o.frames[12] - 0.25) * ((double)o.frames[16] - 0.25);
    const double big = ((double)o.frames[21] - 0.5) * ((double)o.frames[25] - 0.25);
    assert_true(small < 0.5 * thr && big > 1.5 * thr); /* the premise, with margin */
    memcpy(d.frames, o.frames, sizeof(float) * 27);
    rpl_metrics_result r;
    assert_int_equal(evaluate(&o.mesh, o.frames, d.frames, 1, &r), RPL_OK);
    assert_int_equal(r.normal_count, 6);
    assert_true(r.normal_mean_deg == 0.0);
    /* the decoded big-tiny triangle shrunk to the small one's size: degenerate, 90 deg */
    set_vertex(d.frames, 7, 0.5 + 0.7e-6, 0.25, 0);
    set_vertex(d.frames, 8, 0.5, 0.25 + 0.7e-6, 0);
    assert_int_equal(evaluate(&o.mesh, o.frames, d.frames, 1, &r), RPL_OK);
    assert_int_equal(r.normal_count, 6);
    assert_int_equal(r.normal_degenerate, 3);
    assert_close(r.normal_mean_deg, 45.0, 1e-15, "mean with three 90s");
    anim_release(&o);
    anim_release(&d);
}

/* 20 separate unit right triangles; the decoded copy of triangle t lifts its third corner
 * by z = i/8, i = perm(t) in 1..20, so its three vertex normals (0, -z, 1) tilt by
 * atan(i/8). 60 angles, three of each; np.percentile(., 95): index 0.95 * 59 = 56.05, between
 * sorted[56] (the last copy of i = 19) and sorted[57] (the first of i = 20). */
static void test_normals_p95(void **state)
{
    (void)state;
    const uint32_t nt = 20;
    anim o, d;
    anim_init(&o, 3 * nt, nt, 1);
    anim_init(&d, 3 * nt, nt, 1);
    double sum = 0, sum2 = 0;
    for (uint32_t t = 0; t < nt; t++) {
        const uint32_t i = 1 + (7 * t + 3) % nt; /* a permutation of 1..20 */
        const double ox = 2.0 * t;
        for (int c = 0; c < 3; c++)
            o.mesh.tris[3 * t + c] = 3 * t + c;
        set_vertex(o.frames, 3 * t, ox, 0, 0);
        set_vertex(o.frames, 3 * t + 1, ox + 1, 0, 0);
        set_vertex(o.frames, 3 * t + 2, ox, 1, 0);
        set_vertex(d.frames, 3 * t, ox, 0, 0);
        set_vertex(d.frames, 3 * t + 1, ox + 1, 0, 0);
        set_vertex(d.frames, 3 * t + 2, ox, 1, i / 8.0);
        const double ang = atan(i / 8.0) * DEG;
        sum += 3 * ang;
        sum2 += 3 * ang * ang;
    }
    rpl_metrics_result r;
    assert_int_equal(evaluate(&o.mesh, o.frames, d.frames, 1, &r), RPL_OK);
    assert_int_equal(r.normal_count, 60);
    const double a19 = (float)(atan(19 / 8.0) * DEG), a20 = (float)(atan(20 / 8.0) * DEG);
    const double g = 0.95 * 59 - 56;
    assert_close(r.normal_p95_deg, a19 + g * (a20 - a19), 1e-12, "p95");
    assert_close(r.normal_mean_deg, sum / 60, 1e-12, "mean");
    assert_close(r.normal_rms_deg, sqrt(sum2 / 60), 1e-12, "rms");
    anim_release(&o);
    anim_release(&d);
}

/* The angle function itself: exact 0 for identical vectors, known angles otherwise. */
static void test_normal_angle(void **state)
{
    (void)state;
    const double a[3] = {0.3, -1.7, 2.9}, la = sqrt(0.09 + 2.89 + 8.41);
    assert_true(rpl_normal_angle_deg(a, la, a, la) == 0.0);
    const double b[3] = {-0.3, 1.7, -2.9};
    assert_close(rpl_normal_angle_deg(a, la, b, la), 180.0, 1e-15, "opposite");
    const double x[3] = {2, 0, 0}, y[3] = {0, 0, 5}, xy[3] = {1, 1, 0};
    assert_close(rpl_normal_angle_deg(x, 2, y, 5), 90.0, 1e-15, "perpendicular");
    assert_close(rpl_normal_angle_deg(x, 2, xy, sqrt(2.0)), 45.0, 1e-14, "45");
    /* tiny angles stay accurate (acos would give 0 or 1e-6-level noise) */
    const double e[3] = {1, 1e-9, 0};
    assert_close(rpl_normal_angle_deg(x, 2, e, sqrt(1 + 1e-18)), 1e-9 * DEG, 1e-9, "tiny");
}

/* ---------------------------------------------------------------- percentile */

static int cmp_float(const void *a, const void *b)
{
    const float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

/* numpy's 'linear' percentile on a sorted copy (the reference for the selection) */
static double ref_percentile(const float *x, size_t n, double q)
{
    float *s = malloc(sizeof(float) * n);
    assert_non_null(s);
    memcpy(s, x, sizeof(float) * n);
    qsort(s, n, sizeof(float), cmp_float);
    const double vi = q * (double)(n - 1);
    const size_t lo = (size_t)floor(vi), hi = lo + 1 < n ? lo + 1 : n - 1;
    const double g = vi - (double)lo, a = s[lo], b = s[hi];
    const double v = g >= 0.5 ? b - (b - a) * (1 - g) : a + (b - a) * g;
    free(s);
    return v;
}

static void test_percentile(void **state)
{
    (void)state;
    const float one[1] = {3.5f};
    assert_true(rpl_percentile_linear(one, 1, 0.95) == 3.5);
    const float two[2] = {4.0f, 2.0f};
    assert_close(rpl_percentile_linear(two, 2, 0.95), 3.9, 1e-15, "two"); /* 2 + 0.95 * 2 */
    assert_true(rpl_percentile_linear(two, 2, 0.0) == 2.0);
    assert_true(rpl_percentile_linear(two, 2, 1.0) == 4.0);
    /* 0..99: np.percentile(arange(100), 95) = 94.05 */
    float h[100];
    for (int i = 0; i < 100; i++)
        h[i] = (float)((37 * i) % 100);
    assert_close(rpl_percentile_linear(h, 100, 0.95), 94.05, 1e-13, "arange(100)");

    /* random arrays with many duplicates, negatives, zeros of both signs and huge values */
    uint64_t seed = 12345;
    for (int trial = 0; trial < 40; trial++) {
        const size_t n = 1 + (size_t)(trial * trial * 37 % 5000);
        float *x = malloc(sizeof(float) * n);
        assert_non_null(x);
        for (size_t i = 0; i < n; i++) {
            seed = seed * 6364136223846793005u + 1442695040888963407u;
            const uint32_t u = (uint32_t)(seed >> 33);
            switch (trial % 4) {
            case 0: x[i] = (float)(u % 7); break;                         /* duplicates */
            case 1: x[i] = (float)((double)u / 4294967296.0 * 180.0); break; /* angles */
            case 2: x[i] = (u & 1) ? -0.0f : (float)((int)(u % 2001) - 1000) * 1e30f; break;
            default: x[i] = (float)((double)u * 1e-40); break;           /* denormals too */
            }
        }
        const double qs[] = {0.0, 0.05, 0.5, 0.95, 0.999, 1.0};
        for (size_t k = 0; k < sizeof qs / sizeof qs[0]; k++) {
            const double want = ref_percentile(x, n, qs[k]);
            const double got = rpl_percentile_linear(x, n, qs[k]);
            if (!(got == want))
                fail_msg("trial %d n %zu q %g: got %.9g, want %.9g", trial, n, qs[k], got, want);
        }
        /* every rank, on the small ones */
        if (n < 300) {
            float *s = malloc(sizeof(float) * n);
            assert_non_null(s);
            memcpy(s, x, sizeof(float) * n);
            qsort(s, n, sizeof(float), cmp_float);
            for (size_t k = 0; k < n; k++)
                assert_true(rpl_select_rank(x, n, k) == s[k]);
            free(s);
        }
        free(x);
    }
}

/* ---------------------------------------------------------------- API */

static void test_api_misuse(void **state)
{
    (void)state;
    anim o;
    anim_init(&o, 3, 1, 2);
    const uint32_t tri[3] = {0, 1, 2};
    memcpy(o.mesh.tris, tri, sizeof tri);
    for (uint32_t f = 0; f < 2; f++) {
        set_vertex(frame_of(&o, f), 0, 0, 0, f);
        set_vertex(frame_of(&o, f), 1, 1, 0, 0);
        set_vertex(frame_of(&o, f), 2, 0, 1, 0);
    }
    float *f0 = frame_of(&o, 0), *f1 = frame_of(&o, 1);
    rpl_metrics *m = NULL;
    rpl_metrics_result r;

    /* create */
    assert_int_equal(rpl_metrics_create(NULL, &o.mesh, 0), RPL_ERR_INVALID_ARG);
    m = (rpl_metrics *)&o; /* must be reset to NULL on failure */
    assert_int_equal(rpl_metrics_create(&m, NULL, 0), RPL_ERR_INVALID_ARG);
    assert_null(m);
    assert_int_equal(rpl_metrics_create(&m, &o.mesh, 1), RPL_ERR_INVALID_ARG);
    rpl_mesh bad = o.mesh;
    bad.tris = NULL;
    assert_int_equal(rpl_metrics_create(&m, &bad, 0), RPL_ERR_INVALID_ARG);
    const uint32_t oob[3] = {0, 1, 3};
    bad.tris = (uint32_t *)oob;
    assert_int_equal(rpl_metrics_create(&m, &bad, 0), RPL_ERR_INVALID_ARG);
    assert_null(m);

    /* NULL frames, NULL result */
    assert_int_equal(rpl_metrics_create(&m, &o.mesh, 0), RPL_OK);
    assert_int_equal(rpl_metrics_add_reference(NULL, f0), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_metrics_add_reference(m, NULL), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_metrics_add_reference(m, f0), RPL_OK);
    assert_int_equal(rpl_metrics_add_reference(m, f1), RPL_OK);
    assert_int_equal(rpl_metrics_add_frame(NULL, f0, f0), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_metrics_add_frame(m, NULL, f0), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_metrics_add_frame(m, f0, NULL), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_metrics_finish(NULL, &r), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_metrics_finish(m, NULL), RPL_ERR_INVALID_ARG);
    /* too few frames */
    assert_int_equal(rpl_metrics_finish(m, &r), RPL_ERR_MISMATCH);
    assert_int_equal(rpl_metrics_add_frame(m, f0, f0), RPL_OK);
    assert_int_equal(rpl_metrics_finish(m, &r), RPL_ERR_MISMATCH);
    /* pass 1 is over */
    assert_int_equal(rpl_metrics_add_reference(m, f0), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_metrics_add_frame(m, f1, f1), RPL_OK);
    /* too many */
    assert_int_equal(rpl_metrics_add_frame(m, f1, f1), RPL_ERR_MISMATCH);
    assert_int_equal(rpl_metrics_finish(m, &r), RPL_OK);
    assert_all_zero(&r, "misuse object");
    assert_int_equal(rpl_metrics_finish(m, &r), RPL_OK); /* finish is repeatable */
    rpl_metrics_destroy(&m);
    assert_null(m);
    rpl_metrics_destroy(&m);
    rpl_metrics_destroy(NULL);

    /* pass 2 must see the frames of pass 1, in order */
    assert_int_equal(rpl_metrics_create(&m, &o.mesh, 0), RPL_OK);
    assert_int_equal(rpl_metrics_add_reference(m, f0), RPL_OK);
    assert_int_equal(rpl_metrics_add_reference(m, f1), RPL_OK);
    assert_int_equal(rpl_metrics_add_frame(m, f1, f1), RPL_OK);
    assert_int_equal(rpl_metrics_add_frame(m, f0, f0), RPL_OK);
    assert_int_equal(rpl_metrics_finish(m, &r), RPL_ERR_MISMATCH);
    rpl_metrics_destroy(&m);

    /* no frames at all: valid, all zero */
    assert_int_equal(rpl_metrics_create(&m, &o.mesh, 0), RPL_OK);
    assert_int_equal(rpl_metrics_finish(m, &r), RPL_OK);
    assert_int_equal(r.frames, 0);
    assert_all_zero(&r, "no frames");
    rpl_metrics_destroy(&m);
    anim_release(&o);
}

/* NaN / Inf: refused with RPL_ERR_NONFINITE, and the failed call changes nothing. */
static void test_nonfinite(void **state)
{
    (void)state;
    anim o;
    anim_init(&o, 3, 1, 1);
    const uint32_t tri[3] = {0, 1, 2};
    memcpy(o.mesh.tris, tri, sizeof tri);
    set_vertex(o.frames, 1, 1, 0, 0);
    set_vertex(o.frames, 2, 0, 1, 0);
    float bad[9];
    memcpy(bad, o.frames, sizeof bad);
    bad[4] = NAN;
    float inf[9];
    memcpy(inf, o.frames, sizeof inf);
    inf[8] = -INFINITY;
    rpl_metrics *m = NULL;
    rpl_metrics_result r;
    assert_int_equal(rpl_metrics_create(&m, &o.mesh, 0), RPL_OK);
    assert_int_equal(rpl_metrics_add_reference(m, bad), RPL_ERR_NONFINITE);
    assert_int_equal(rpl_metrics_add_reference(m, inf), RPL_ERR_NONFINITE);
    assert_int_equal(rpl_metrics_add_reference(m, o.frames), RPL_OK);
    assert_int_equal(rpl_metrics_add_frame(m, o.frames, bad), RPL_ERR_NONFINITE);
    assert_int_equal(rpl_metrics_add_frame(m, inf, o.frames), RPL_ERR_NONFINITE);
    assert_int_equal(rpl_metrics_add_frame(m, o.frames, o.frames), RPL_OK);
    assert_int_equal(rpl_metrics_finish(m, &r), RPL_OK);
    assert_all_zero(&r, "after refused frames");
    rpl_metrics_destroy(&m);
    anim_release(&o);
}

/* Zero-area edge cases: every vertex at one point (diag 0, no edge length, dt 0). */
static void test_collapsed_original(void **state)
{
    (void)state;
    anim o, d;
    anim_init(&o, 3, 1, 2);
    anim_init(&d, 3, 1, 2);
    const uint32_t tri[3] = {0, 1, 2};
    memcpy(o.mesh.tris, tri, sizeof tri);
    for (int i = 0; i < 18; i++)
        o.frames[i] = 1.0f;
    rpl_metrics_result r;
    assert_int_equal(evaluate(&o.mesh, o.frames, o.frames, 2, &r), RPL_OK);
    assert_all_zero(&r, "collapsed");
    assert_int_equal(r.normal_count, 0);
    memcpy(d.frames, o.frames, sizeof(float) * 18);
    d.frames[9] = 2.0f; /* frame 1, vertex 0 */
    assert_int_equal(evaluate(&o.mesh, o.frames, d.frames, 2, &r), RPL_OK);
    assert_true(r.diagonal == 0.0);
    assert_true(isinf(r.rms) && isinf(r.max_error) && isinf(r.kg) && isinf(r.sted_t));
    assert_true(r.max_error_abs == 1.0);
    assert_true(r.sted_s == 0.0); /* no edge has weight */
    anim_release(&o);
    anim_release(&d);
}

/* No triangles (a point cloud) and no vertices at all: valid, and zero against itself. */
static void test_no_triangles(void **state)
{
    (void)state;
    anim o;
    anim_init(&o, 4, 0, 3);
    for (uint32_t f = 0; f < 3; f++)
        for (uint32_t v = 0; v < 4; v++)
            set_vertex(frame_of(&o, f), v, v, 0.5 * f, -1.0 * v);
    rpl_metrics_result r;
    assert_int_equal(evaluate(&o.mesh, o.frames, o.frames, 3, &r), RPL_OK);
    assert_all_zero(&r, "point cloud");
    assert_int_equal(r.normal_count, 0);
    rpl_mesh empty = {0};
    assert_int_equal(evaluate(&empty, o.frames, o.frames, 3, &r), RPL_OK);
    assert_all_zero(&r, "no vertices");
    assert_int_equal(r.vertices, 0);
    assert_int_equal(r.frames, 3);
    anim_release(&o);
}

/* ---------------------------------------------------------------- harness agreement */

/* The cross-check animation: synth_two_components(6, 6) (a waving grid and a breathing
 * sphere, 81 vertices) plus one vertex no triangle uses (82 vertices, 6 frames). The decoded
 * copy adds deterministic noise of up to +-0.01 per coordinate (LCG), and in frame 2 it
 * collapses the grid's corner triangles onto vertex 0 (vertex 0's normal degenerates: 90
 * degrees). */
static void crosscheck_anim(anim *o, anim *d)
{
    rpl_anim s;
    assert_int_equal(synth_two_components(&s, 6, 6), RPL_OK);
    const uint32_t nv = s.mesh.nverts + 1, nf = s.nframes;
    anim_init(o, nv, s.mesh.ntris, nf);
    anim_init(d, nv, s.mesh.ntris, nf);
    memcpy(o->mesh.tris, s.mesh.tris, sizeof(uint32_t) * 3 * s.mesh.ntris);
    uint64_t seed = 20240601;
    for (uint32_t f = 0; f < nf; f++) {
        float *p = frame_of(o, f), *q = frame_of(d, f);
        memcpy(p, s.frames + 3 * (size_t)s.mesh.nverts * f, sizeof(float) * 3 * s.mesh.nverts);
        set_vertex(p, nv - 1, 0.5, -0.5, 0.25 * f); /* the unreferenced vertex */
        for (uint32_t i = 0; i < 3 * nv; i++) {
            seed = seed * 6364136223846793005u + 1442695040888963407u;
            const double u = (double)(seed >> 11) * (1.0 / 9007199254740992.0);
            q[i] = (float)((double)p[i] + 0.02 * (u - 0.5));
        }
        if (f == 2) /* grid corner: triangles (0, 1, 8), (0, 8, 7) of the 7x7-vertex grid */
            for (int c = 0; c < 3; c++)
                q[3 * 1 + c] = q[3 * 8 + c] = q[3 * 7 + c] = q[c];
    }
    rpl_anim_free(&s);
}

/* Writes the eval.py animation format: "<4I" magic 0x4D414E49, nverts, nfaces, nframes,
 * then uint32 faces and float32 positions, little-endian. */
static void write_harness_anim(const char *path, const anim *a)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    const uint32_t head[4] = {0x4D414E49u, a->mesh.nverts, a->mesh.ntris, a->nframes};
    assert_int_equal(fwrite(head, sizeof head, 1, f), 1);
    assert_int_equal(fwrite(a->mesh.tris, sizeof(uint32_t) * 3, a->mesh.ntris, f), a->mesh.ntris);
    const size_t n = 3 * (size_t)a->mesh.nverts * a->nframes;
    assert_int_equal(fwrite(a->frames, sizeof(float), n, f), n);
    assert_int_equal(fclose(f), 0);
}

/* Reference values from eval.py's Reference(...).evaluate_py (numpy 2.4, scipy 1.17) on the
 * files this test writes when RPL_METRICS_DUMP names a directory (docs/metrics.md,
 * "Agreement with the peer harness", has the script). Not computed by ripple. */
static const struct {
    const char *name;
    double value;
} harness_values[] = {
    {"rms", 0.0034127511852432174},
    {"max_err", 0.04435747092274161},
    {"max_err_abs", 0.2341238726075032},
    {"kg", 1.244699414532698},
    {"normal_mean_deg", 1.5137526988983154},
    {"normal_p95_deg", 3.6343696117401123},
    {"sted_s", 0.02218018203733002},
    {"sted_t", 0.003557737304873518},
    {"sted", 0.022251401054579},
};

static void test_harness_agreement(void **state)
{
    (void)state;
    anim o, d;
    crosscheck_anim(&o, &d);
    rpl_metrics_result r;
    assert_int_equal(evaluate(&o.mesh, o.frames, d.frames, o.nframes, &r), RPL_OK);
    const double got[] = {r.rms, r.max_error, r.max_error_abs, r.kg, r.normal_mean_deg,
                          r.normal_p95_deg, r.sted_s, r.sted_t, r.sted};
    const char *dump = getenv("RPL_METRICS_DUMP");
    if (dump && *dump) {
        char path[4096];
        snprintf(path, sizeof path, "%s/orig.anim", dump);
        write_harness_anim(path, &o);
        snprintf(path, sizeof path, "%s/dec.anim", dump);
        write_harness_anim(path, &d);
        for (size_t i = 0; i < sizeof got / sizeof got[0]; i++)
            printf("# ripple %s=%.17g\n", harness_values[i].name, got[i]);
        printf("# ripple normal_count=%llu normal_degenerate=%llu\n",
               (unsigned long long)r.normal_count, (unsigned long long)r.normal_degenerate);
    }
    /* one unreferenced vertex per frame is skipped; frame 2's vertex 0 is degenerate */
    assert_int_equal(r.normal_count, (uint64_t)(o.mesh.nverts - 1) * o.nframes);
    assert_true(r.normal_degenerate >= 1);
    for (size_t i = 0; i < sizeof got / sizeof got[0]; i++) {
        char what[64];
        snprintf(what, sizeof what, "harness %s", harness_values[i].name);
        assert_close(got[i], harness_values[i].value, 1e-6, what);
    }
    anim_release(&o);
    anim_release(&d);
}

/* ---------------------------------------------------------------- speed */

/* A 42k-vertex, 200-frame sequence should evaluate in a few seconds; this one (a 16k-vertex
 * sphere, 20 frames) only checks that nothing is quadratic: it must run well under the
 * suite's timeout even under the sanitizers. */
static void test_moderate_size(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 128, 128, 20), RPL_OK);
    rpl_metrics_result r;
    assert_int_equal(evaluate(&a.mesh, a.frames, a.frames, a.nframes, &r), RPL_OK);
    assert_all_zero(&r, "16k sphere");
    rpl_anim_free(&a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bpvf),
        cmocka_unit_test(test_self_is_zero),
        cmocka_unit_test(test_single_frame),
        cmocka_unit_test(test_translation_known),
        cmocka_unit_test(test_per_frame),
        cmocka_unit_test(test_rotation),
        cmocka_unit_test(test_sted_temporal_scaled_motion),
        cmocka_unit_test(test_sted_spatial_known),
        cmocka_unit_test(test_normals_bump),
        cmocka_unit_test(test_normals_degenerate),
        cmocka_unit_test(test_normals_threshold),
        cmocka_unit_test(test_normals_p95),
        cmocka_unit_test(test_normal_angle),
        cmocka_unit_test(test_percentile),
        cmocka_unit_test(test_api_misuse),
        cmocka_unit_test(test_nonfinite),
        cmocka_unit_test(test_collapsed_original),
        cmocka_unit_test(test_no_triangles),
        cmocka_unit_test(test_harness_agreement),
        cmocka_unit_test(test_moderate_size),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
