/* Relaxation operator (src/common/relax.c) and local frames (src/common/frames.c): the row
 * invariants of relax.h on every mesh built here, linear precision of the divided-difference
 * rule on planar meshes of many triangulations, the boundary rows, bad-aspect flap skipping
 * and the fallbacks, the rows of a two-triangle fan (a flap holding the row's vertex twice)
 * against the formula, GSS99 against uniform weights on a sphere, frames orthonormal and
 * right-handed with the documented normal / tangent choices and fallbacks, independence from
 * the triangle order, determinism, and timing on a 42k-vertex sphere. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/mesh.h>

#include "common/frames.h"
#include "common/relax.h"
#include "common/topology.h"
#include "support.h"
#include "synth.h"

#define NONE UINT32_MAX

static const double PI = 3.14159265358979323846;

/* ---------------------------------------------------------------------------------------
 * Meshes: triangles + double positions. */

typedef struct mesh {
    uint32_t nv, nt;
    uint32_t *tris;
    double *xyz;
} mesh;

static void mesh_alloc(mesh *m, uint32_t nv, uint32_t nt)
{
    m->nv = nv;
    m->nt = nt;
    m->tris = malloc(sizeof(uint32_t) * 3 * (nt ? nt : 1));
    m->xyz = calloc(3 * (size_t)(nv ? nv : 1), sizeof(double));
    assert_non_null(m->tris);
    assert_non_null(m->xyz);
}

static void mesh_free(mesh *m)
{
    free(m->tris);
    free(m->xyz);
    memset(m, 0, sizeof *m);
}

static void mesh_from_anim(mesh *m, const rpl_anim *a)
{
    mesh_alloc(m, a->mesh.nverts, a->mesh.ntris);
    memcpy(m->tris, a->mesh.tris, sizeof(uint32_t) * 3 * a->mesh.ntris);
    for (size_t i = 0; i < 3 * (size_t)m->nv; i++)
        m->xyz[i] = a->frames[i];
}

/* xorshift: deterministic pseudo-random numbers. */
static uint32_t rnd(uint32_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 17;
    *s ^= *s << 5;
    return *s;
}

/* Uniform in [-1, 1]. */
static double rnd_sym(uint32_t *s)
{
    return (double)(rnd(s) % 2000001u) / 1000000.0 - 1.0;
}

/* A planar grid of nx * ny quads on [0, nx] x [0, ny] (z = 0). flip: each quad's diagonal
 * chosen at random (else v00-v11). jitter: interior vertices moved in the plane by up to
 * jitter in x and y, boundary vertices (not corners) along their boundary line, so the
 * boundary stays straight but unevenly spaced. */
static void make_grid(mesh *m, uint32_t nx, uint32_t ny, int flip, double jitter, uint32_t seed)
{
    mesh_alloc(m, (nx + 1) * (ny + 1), 2 * nx * ny);
    uint32_t *t = m->tris;
    for (uint32_t j = 0; j < ny; j++)
        for (uint32_t i = 0; i < nx; i++) {
            uint32_t v00 = j * (nx + 1) + i, v10 = v00 + 1, v01 = v00 + nx + 1, v11 = v01 + 1;
            if (flip && (rnd(&seed) & 1)) {
                *t++ = v00; *t++ = v10; *t++ = v01;
                *t++ = v10; *t++ = v11; *t++ = v01;
            } else {
                *t++ = v00; *t++ = v10; *t++ = v11;
                *t++ = v00; *t++ = v11; *t++ = v01;
            }
        }
    for (uint32_t j = 0; j <= ny; j++)
        for (uint32_t i = 0; i <= nx; i++) {
            double *p = m->xyz + 3 * (size_t)(j * (nx + 1) + i);
            double dx = jitter * rnd_sym(&seed), dy = jitter * rnd_sym(&seed);
            int bx = i == 0 || i == nx, by = j == 0 || j == ny;
            p[0] = i + (bx ? 0.0 : dx);
            p[1] = j + (by ? 0.0 : dy);
            p[2] = 0.0;
        }
}

/* A planar disk with irregular valences: a centre vertex and rings of 7, 12, 20, 27
 * vertices at radii 1..4 with different angular offsets, neighbouring rings zipped by angle.
 * The centre has valence 7, ring vertices 4 .. 8. */
static void make_disk(mesh *m)
{
    static const uint32_t K[] = {7, 12, 20, 27};
    static const double OFF[] = {0.0, 0.35, 0.15, 0.6};
    const uint32_t R = 4;
    uint32_t nv = 1, nt = K[0];
    for (uint32_t r = 0; r < R; r++)
        nv += K[r];
    for (uint32_t r = 1; r < R; r++)
        nt += K[r - 1] + K[r];
    mesh_alloc(m, nv, nt);
    uint32_t base[4], b = 1;
    for (uint32_t r = 0; r < R; r++) {
        base[r] = b;
        for (uint32_t i = 0; i < K[r]; i++) {
            double a = 2 * PI * (i + OFF[r]) / K[r];
            m->xyz[3 * (b + i)] = (r + 1) * cos(a);
            m->xyz[3 * (b + i) + 1] = (r + 1) * sin(a);
        }
        b += K[r];
    }
    uint32_t *t = m->tris;
    for (uint32_t i = 0; i < K[0]; i++) {
        *t++ = 0;
        *t++ = base[0] + i;
        *t++ = base[0] + (i + 1) % K[0];
    }
    for (uint32_t r = 1; r < R; r++) {
        uint32_t ki = K[r - 1], ko = K[r], i = 0, j = 0;
        while (i < ki || j < ko) {
            double ai = (i + 1 + OFF[r - 1]) / ki, ao = (j + 1 + OFF[r]) / ko;
            uint32_t a0 = base[r - 1] + i % ki, b0 = base[r] + j % ko;
            if (j < ko && (i == ki || ao <= ai)) {
                *t++ = a0; *t++ = b0; *t++ = base[r] + (j + 1) % ko;
                j++;
            } else {
                *t++ = a0; *t++ = b0; *t++ = base[r - 1] + (i + 1) % ki;
                i++;
            }
        }
    }
    assert_int_equal((uint32_t)(t - m->tris), 3 * nt);
}

/* The UV sphere of synth_sphere with its vertices projected onto the unit sphere. */
static void make_unit_sphere(mesh *m, unsigned nlat, unsigned nlon)
{
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, nlat, nlon, 1), RPL_OK);
    mesh_alloc(m, a.mesh.nverts, a.mesh.ntris);
    memcpy(m->tris, a.mesh.tris, sizeof(uint32_t) * 3 * a.mesh.ntris);
    for (uint32_t v = 0; v < m->nv; v++) {
        const float *p = a.frames + 3 * (size_t)v;
        double x = p[0], y = p[1], z = p[2], l = sqrt(x * x + y * y + z * z);
        m->xyz[3 * v] = x / l;
        m->xyz[3 * v + 1] = y / l;
        m->xyz[3 * v + 2] = z / l;
    }
    rpl_anim_free(&a);
}

static void topo_of(rpl_topology *t, const mesh *m)
{
    assert_int_equal(rpl_topology_build(t, NULL, m->tris, m->nt, m->nv, NULL), RPL_OK);
}

static void relax_of(rpl_relax *r, const rpl_topology *t, const mesh *m)
{
    assert_int_equal(rpl_relax_build(r, NULL, t, m->xyz, NULL), RPL_OK);
}

/* A copy of m with the triangle list shuffled and each triangle's corners rotated. */
static void shuffled(mesh *out, const mesh *m, uint32_t seed)
{
    mesh_alloc(out, m->nv, m->nt);
    memcpy(out->xyz, m->xyz, sizeof(double) * 3 * m->nv);
    uint32_t *perm = malloc(sizeof *perm * (m->nt ? m->nt : 1));
    assert_non_null(perm);
    for (uint32_t i = 0; i < m->nt; i++)
        perm[i] = i;
    for (uint32_t i = m->nt; i > 1; i--) {
        uint32_t j = rnd(&seed) % i, x = perm[i - 1];
        perm[i - 1] = perm[j];
        perm[j] = x;
    }
    for (uint32_t i = 0; i < m->nt; i++) {
        uint32_t r = rnd(&seed) % 3;
        for (uint32_t c = 0; c < 3; c++)
            out->tris[3 * i + c] = m->tris[3 * perm[i] + (c + r) % 3];
    }
    free(perm);
}

/* ---------------------------------------------------------------------------------------
 * Row invariants. */

static void check_rows_basic(const rpl_relax_rows *rows, const rpl_topology *t)
{
    assert_int_equal(rows->start[0], 0);
    for (uint32_t v = 0; v < t->nverts; v++) {
        uint32_t a = rows->start[v], b = rows->start[v + 1], m;
        rpl_topology_ring(t, v, &m);
        assert_true(a <= b);
        assert_true((a == b) == (m == 0));
        double sum = 0;
        for (uint32_t i = a; i < b; i++) {
            assert_true(rows->nbr[i] < t->nverts);
            assert_true(rows->nbr[i] != v);
            if (i > a)
                assert_true(rows->nbr[i - 1] < rows->nbr[i]);
            assert_true(isfinite(rows->w[i]));
            sum += rows->w[i];
        }
        if (a < b && fabs(sum - 1.0) > 1e-12)
            fail_msg("vertex %u: weights sum to %.17g", v, sum);
    }
}

/* Every invariant of relax.h that can be checked from the outside. */
static void check_relax(const rpl_relax *r, const rpl_topology *t)
{
    uint32_t V = t->nverts;
    assert_int_equal(r->nverts, V);
    check_rows_basic(&r->smooth, t);
    check_rows_basic(&r->interp, t);
    uint32_t *mark = malloc(sizeof *mark * (V ? V : 1));
    assert_non_null(mark);
    for (uint32_t v = 0; v < V; v++)
        mark[v] = NONE;
    uint32_t nuniform = 0;
    for (uint32_t v = 0; v < V; v++) {
        uint32_t m;
        const uint32_t *ring = rpl_topology_ring(t, v, &m);
        uint32_t a = r->smooth.start[v], b = r->smooth.start[v + 1];
        uint8_t kind = r->kind[v];
        if (m == 0) {
            assert_int_equal(kind, RPL_RELAX_ROW_EMPTY);
            continue;
        }
        if (t->vflags[v] & RPL_VF_NONMANIFOLD)
            assert_int_equal(kind, RPL_RELAX_ROW_UNIFORM);
        nuniform += kind == RPL_RELAX_ROW_UNIFORM;
        if (kind == RPL_RELAX_ROW_UNIFORM) {
            /* exactly the ring, 1/m each */
            assert_int_equal(b - a, m);
            for (uint32_t j = 0; j < m; j++)
                mark[ring[j]] = v;
            for (uint32_t i = a; i < b; i++) {
                assert_int_equal(mark[r->smooth.nbr[i]], v);
                assert_true(r->smooth.w[i] == 1.0 / m);
            }
        } else {
            assert_int_equal(kind, RPL_RELAX_ROW_FLAP);
            /* V2(v) lies in the 2-ring */
            for (uint32_t j = 0; j < m; j++) {
                uint32_t m2;
                const uint32_t *r2 = rpl_topology_ring(t, ring[j], &m2);
                mark[ring[j]] = v;
                for (uint32_t k = 0; k < m2; k++)
                    mark[r2[k]] = v;
            }
            for (uint32_t i = a; i < b; i++)
                assert_int_equal(mark[r->smooth.nbr[i]], v);
        }
        uint32_t ia = r->interp.start[v], ib = r->interp.start[v + 1], next, prev;
        if (rpl_topology_boundary_neighbours(t, v, &next, &prev)) {
            assert_int_equal(ib - ia, 2);
            assert_int_equal(r->interp.nbr[ia], next < prev ? next : prev);
            assert_int_equal(r->interp.nbr[ia + 1], next < prev ? prev : next);
            assert_true(r->interp.w[ia] >= 0 && r->interp.w[ia + 1] >= 0);
        } else {
            assert_int_equal(ib - ia, b - a);
            assert_memory_equal(r->interp.nbr + ia, r->smooth.nbr + a, (b - a) * sizeof(uint32_t));
            assert_memory_equal(r->interp.w + ia, r->smooth.w + a, (b - a) * sizeof(double));
        }
    }
    assert_int_equal(r->uniform_rows, nuniform);
    free(mark);
}

/* Builds, checks the invariants, builds again (bit-identical), frees. */
static void relax_checked(rpl_relax *r, const rpl_topology *t, const double *xyz)
{
    assert_int_equal(rpl_relax_build(r, NULL, t, xyz, NULL), RPL_OK);
    check_relax(r, t);
    rpl_relax r2;
    assert_int_equal(rpl_relax_build(&r2, NULL, t, xyz, NULL), RPL_OK);
    uint32_t V = t->nverts;
    assert_memory_equal(r->smooth.start, r2.smooth.start, sizeof(uint32_t) * (V + 1));
    assert_memory_equal(r->interp.start, r2.interp.start, sizeof(uint32_t) * (V + 1));
    size_t ns = r->smooth.start[V], ni = r->interp.start[V];
    if (ns) {
        assert_memory_equal(r->smooth.nbr, r2.smooth.nbr, sizeof(uint32_t) * ns);
        assert_memory_equal(r->smooth.w, r2.smooth.w, sizeof(double) * ns);
    }
    if (ni) {
        assert_memory_equal(r->interp.nbr, r2.interp.nbr, sizeof(uint32_t) * ni);
        assert_memory_equal(r->interp.w, r2.interp.w, sizeof(double) * ni);
    }
    if (V)
        assert_memory_equal(r->kind, r2.kind, V);
    rpl_relax_free(&r2);
}

/* Same relax arrays, bit for bit. */
static void expect_same_relax(const rpl_relax *a, const rpl_relax *b)
{
    uint32_t V = a->nverts;
    assert_int_equal(V, b->nverts);
    assert_int_equal(a->flaps, b->flaps);
    assert_int_equal(a->skipped_flaps, b->skipped_flaps);
    assert_int_equal(a->uniform_rows, b->uniform_rows);
    const rpl_relax_rows *ra[2] = {&a->smooth, &a->interp}, *rb[2] = {&b->smooth, &b->interp};
    for (int k = 0; k < 2; k++) {
        assert_memory_equal(ra[k]->start, rb[k]->start, sizeof(uint32_t) * (V + 1));
        size_t n = ra[k]->start[V];
        if (n) {
            assert_memory_equal(ra[k]->nbr, rb[k]->nbr, sizeof(uint32_t) * n);
            assert_memory_equal(ra[k]->w, rb[k]->w, sizeof(double) * n);
        }
    }
}

/* ---------------------------------------------------------------------------------------
 * Frame invariants. */

static double max_frame_error(const double *frames, uint32_t V)
{
    double worst = 0;
    for (uint32_t v = 0; v < V; v++) {
        const double *f = frames + 9 * (size_t)v;
        const double *n = f, *t = f + 3, *b = f + 6;
        double e[7];
        e[0] = fabs(n[0] * n[0] + n[1] * n[1] + n[2] * n[2] - 1);
        e[1] = fabs(t[0] * t[0] + t[1] * t[1] + t[2] * t[2] - 1);
        e[2] = fabs(b[0] * b[0] + b[1] * b[1] + b[2] * b[2] - 1);
        e[3] = fabs(n[0] * t[0] + n[1] * t[1] + n[2] * t[2]);
        e[4] = fabs(n[0] * b[0] + n[1] * b[1] + n[2] * b[2]);
        e[5] = fabs(t[0] * b[0] + t[1] * b[1] + t[2] * b[2]);
        /* det [n t b] = n . (t x b) */
        double det = n[0] * (t[1] * b[2] - t[2] * b[1]) + n[1] * (t[2] * b[0] - t[0] * b[2]) +
                     n[2] * (t[0] * b[1] - t[1] * b[0]);
        e[6] = fabs(det - 1);
        for (int k = 0; k < 7; k++) {
            if (!(e[k] <= 1e-12))
                fail_msg("vertex %u: frame error %d = %g", v, k, e[k]);
            if (e[k] > worst)
                worst = e[k];
        }
    }
    return worst;
}

/* Frames of m: checked orthonormal and right-handed, computed twice (identical), rpl_frame_of
 * agrees with rpl_frames_compute bit for bit. Returns the frames (malloc'd). */
static double *frames_checked(const mesh *m, const rpl_topology *t, double *worst)
{
    rpl_frame_stencil s;
    assert_int_equal(rpl_frame_stencil_build(&s, NULL, t, NULL, 0), RPL_OK);
    double *f = malloc(sizeof(double) * 9 * (m->nv ? m->nv : 1));
    double *g = malloc(sizeof(double) * 9 * (m->nv ? m->nv : 1));
    assert_non_null(f);
    assert_non_null(g);
    rpl_frames_compute(&s, m->xyz, f);
    double w = max_frame_error(f, m->nv);
    if (worst && w > *worst)
        *worst = w;
    for (uint32_t v = 0; v < m->nv; v++)
        rpl_frame_of(&s, m->xyz, v, g + 9 * (size_t)v);
    if (m->nv)
        assert_memory_equal(f, g, sizeof(double) * 9 * m->nv);
    /* the stencil, built again, is the same bits */
    rpl_frame_stencil s2;
    assert_int_equal(rpl_frame_stencil_build(&s2, NULL, t, NULL, 0), RPL_OK);
    uint32_t V = m->nv, R = s.start[V], NT = s.tri_start[V];
    assert_memory_equal(s.start, s2.start, sizeof(uint32_t) * (V + 1));
    assert_memory_equal(s.tri_start, s2.tri_start, sizeof(uint32_t) * (V + 1));
    if (R) {
        assert_memory_equal(s.ring, s2.ring, sizeof(uint32_t) * R);
        assert_int_equal(s.ntw, s2.ntw);
        assert_memory_equal(s.twoff, s2.twoff, sizeof(uint32_t) * V);
        assert_memory_equal(s.tw, s2.tw, sizeof(double) * s.ntw);
        assert_memory_equal(s.tw2, s2.tw2, sizeof(double) * s.ntw);
    }
    if (NT)
        assert_memory_equal(s.tri_ab, s2.tri_ab, sizeof(uint32_t) * 2 * NT);
    if (V)
        assert_memory_equal(s.flags, s2.flags, V);
    rpl_frame_stencil_free(&s2);
    rpl_frame_stencil_free(&s);
    free(g);
    return f;
}

/* ---------------------------------------------------------------------------------------
 * Relaxation tests. */

/* Applies every row of kind FLAP to three linear functions of (x, y) and expects them back. */
static void check_linear_precision(const rpl_relax *r, const mesh *m, uint32_t *nflap)
{
    double *g = malloc(sizeof(double) * 3 * m->nv);
    assert_non_null(g);
    for (uint32_t v = 0; v < m->nv; v++) {
        double x = m->xyz[3 * v], y = m->xyz[3 * v + 1];
        g[3 * v] = 0.7 * x - 1.3 * y + 0.25;
        g[3 * v + 1] = -2.0 * x + 0.5 * y - 3.0;
        g[3 * v + 2] = x + y;
    }
    uint32_t n = 0;
    for (uint32_t v = 0; v < m->nv; v++) {
        if (r->kind[v] != RPL_RELAX_ROW_FLAP)
            continue;
        n++;
        double out[3];
        rpl_relax_apply_row(&r->smooth, v, g, out);
        for (int c = 0; c < 3; c++)
            if (fabs(out[c] - g[3 * v + c]) > 1e-9)
                fail_msg("vertex %u: linear function %d: %.17g != %.17g", v, c, out[c],
                         g[3 * v + c]);
    }
    *nflap = n;
    free(g);
}

/* Planar meshes of several triangulations: every interior vertex gets a flap row, and every
 * flap row reproduces linear functions. */
static void test_linear_precision(void **state)
{
    (void)state;
    for (int which = 0; which < 6; which++) {
        mesh m;
        switch (which) {
        case 0: make_grid(&m, 8, 6, 0, 0.0, 1); break;
        case 1: make_grid(&m, 9, 7, 0, 0.3, 2024); break;
        case 2: make_grid(&m, 9, 9, 1, 0.0, 77); break;
        case 3: make_grid(&m, 11, 8, 1, 0.25, 4242); break;
        case 4: make_disk(&m); break;
        default: {
            /* the disk, scaled and moved far from the origin */
            make_disk(&m);
            for (uint32_t v = 0; v < m.nv; v++) {
                m.xyz[3 * v] = 1000.0 + 0.01 * m.xyz[3 * v];
                m.xyz[3 * v + 1] = -500.0 + 0.01 * m.xyz[3 * v + 1];
            }
            break;
        }
        }
        rpl_topology t;
        rpl_relax r;
        topo_of(&t, &m);
        relax_checked(&r, &t, m.xyz);
        uint32_t ninterior = 0, nflap;
        for (uint32_t v = 0; v < m.nv; v++)
            if (!(t.vflags[v] & RPL_VF_BOUNDARY)) {
                ninterior++;
                assert_int_equal(r.kind[v], RPL_RELAX_ROW_FLAP);
            }
        assert_true(ninterior > 0);
        assert_int_equal(r.skipped_flaps, 0);
        check_linear_precision(&r, &m, &nflap);
        assert_true(nflap >= ninterior);
        rpl_relax_free(&r);
        rpl_topology_free(&t);
        mesh_free(&m);
    }
}

/* The hand-derived coefficients: on a unit-square flap, D_e annihilates constants and
 * linear functions and has the known values; the row of the regular grid's interior vertex
 * is symmetric under the grid's symmetry. */
static void test_regular_grid_row(void **state)
{
    (void)state;
    mesh m;
    make_grid(&m, 4, 4, 0, 0.0, 1);
    rpl_topology t;
    rpl_relax r;
    topo_of(&t, &m);
    relax_checked(&r, &t, m.xyz);
    /* Vertex (2,2) = 12: its row is invariant under the point reflection (i,j) -> (4-i,4-j)
     * of the grid (which maps the triangulation onto itself). */
    uint32_t v = 12;
    for (uint32_t i = r.smooth.start[v]; i < r.smooth.start[v + 1]; i++) {
        uint32_t u = r.smooth.nbr[i], mirror = 24 - u;
        int found = 0;
        for (uint32_t k = r.smooth.start[v]; k < r.smooth.start[v + 1]; k++)
            if (r.smooth.nbr[k] == mirror) {
                found = 1;
                assert_true(fabs(r.smooth.w[k] - r.smooth.w[i]) < 1e-14);
            }
        assert_true(found);
    }
    /* V2 of an interior vertex of valence 6 on this grid: the 1-ring plus the 6 far flap
     * corners = 12 vertices. */
    assert_int_equal(r.smooth.start[v + 1] - r.smooth.start[v], 12);
    rpl_relax_free(&r);
    rpl_topology_free(&t);
    mesh_free(&m);
}

/* Boundary interpolation rows: on straight boundaries (unevenly spaced) they reproduce the
 * position exactly (linear interpolation between the two boundary neighbours), so
 * interpolated positions stay on the boundary line; a corner lands between its neighbours. */
static void test_boundary_rows(void **state)
{
    (void)state;
    mesh m;
    uint32_t nx = 7, ny = 5;
    make_grid(&m, nx, ny, 1, 0.3, 99);
    /* also move boundary vertices along their line, unevenly */
    uint32_t seed = 5;
    for (uint32_t i = 1; i < nx; i++) {
        m.xyz[3 * i] += 0.3 * rnd_sym(&seed);
        m.xyz[3 * (ny * (nx + 1) + i)] += 0.3 * rnd_sym(&seed);
    }
    rpl_topology t;
    rpl_relax r;
    topo_of(&t, &m);
    relax_checked(&r, &t, m.xyz);
    uint32_t nb = 0;
    for (uint32_t v = 0; v < m.nv; v++) {
        if (!(t.vflags[v] & RPL_VF_BOUNDARY))
            continue;
        uint32_t i = v % (nx + 1), j = v / (nx + 1);
        int corner = (i == 0 || i == nx) && (j == 0 || j == ny);
        double out[3];
        rpl_relax_apply_row(&r.interp, v, m.xyz, out);
        if (corner) {
            /* between its two neighbours: on neither boundary line, inside the square */
            assert_true(out[0] > -1e-12 && out[0] < nx + 1e-12);
            continue;
        }
        nb++;
        for (int c = 0; c < 3; c++)
            assert_true(fabs(out[c] - m.xyz[3 * v + c]) < 1e-12);
    }
    assert_int_equal(nb, 2 * (nx - 1) + 2 * (ny - 1));

    /* A boundary vertex whose two boundary neighbours sit on it: 0.5 / 0.5. Bottom edge
     * vertex 2, neighbours 1 and 3. */
    m.xyz[3 * 1] = m.xyz[3 * 3] = m.xyz[3 * 2];
    m.xyz[3 * 1 + 1] = m.xyz[3 * 3 + 1] = m.xyz[3 * 2 + 1];
    rpl_relax r2;
    relax_checked(&r2, &t, m.xyz);
    uint32_t a = r2.interp.start[2];
    assert_int_equal(r2.interp.start[3] - a, 2);
    assert_int_equal(r2.interp.nbr[a], 1);
    assert_int_equal(r2.interp.nbr[a + 1], 3);
    assert_true(r2.interp.w[a] == 0.5 && r2.interp.w[a + 1] == 0.5);
    /* One neighbour on it, the other not: all weight on the coincident one (1/0 limit). */
    uint32_t a1 = r2.interp.start[1];
    assert_int_equal(r2.interp.nbr[a1 + 1], 2);
    assert_true(r2.interp.w[a1 + 1] == 1.0 && r2.interp.w[a1] == 0.0);
    rpl_relax_free(&r2);
    rpl_relax_free(&r);
    rpl_topology_free(&t);
    mesh_free(&m);
}

/* One sliver triangle in a planar grid: its three interior edges are skipped, the rows
 * still sum to 1 and stay linear-precise. */
static void test_sliver_skipped(void **state)
{
    (void)state;
    mesh m;
    uint32_t nx = 6;
    make_grid(&m, nx, 6, 0, 0.0, 1);
    /* Quad (2,2): triangles (v00, v10, v11), (v00, v11, v01). Move v10 = (3,2) almost onto
     * the diagonal v00-v11 (from (2,2) to (3,3)): triangle (v00, v10, v11) becomes a sliver;
     * the other triangles at v10 stay fine. */
    uint32_t v00 = 2 * (nx + 1) + 2, v10 = v00 + 1;
    m.xyz[3 * v10] = 2.5 + 0.004;
    m.xyz[3 * v10 + 1] = 2.5 - 0.004;
    rpl_topology t;
    rpl_relax r;
    topo_of(&t, &m);
    relax_checked(&r, &t, m.xyz);
    assert_int_equal(r.skipped_flaps, 3);
    assert_int_equal(r.flaps + r.skipped_flaps, t.nedges - t.report.boundary_edges);
    uint32_t nflap;
    check_linear_precision(&r, &m, &nflap);
    for (uint32_t v = 0; v < m.nv; v++)
        if (!(t.vflags[v] & RPL_VF_BOUNDARY))
            assert_int_equal(r.kind[v], RPL_RELAX_ROW_FLAP);
    /* With min_quality 0 the sliver's flaps are used again (it passes the area guard). */
    rpl_relax_params p;
    rpl_relax_default_params(&p);
    assert_true(p.min_quality == RPL_RELAX_DEFAULT_MIN_QUALITY);
    p.min_quality = 0.0;
    rpl_relax r0;
    assert_int_equal(rpl_relax_build(&r0, NULL, &t, m.xyz, &p), RPL_OK);
    assert_int_equal(r0.skipped_flaps, 0);
    rpl_relax_free(&r0);
    rpl_relax_free(&r);
    rpl_topology_free(&t);
    mesh_free(&m);
}

/* A vertex whose only flaps are slivers falls back to uniform weights (counted). First a
 * flattened rhombus fan, then the poles of a UV sphere with many segments. */
static void test_sliver_fallback(void **state)
{
    (void)state;
    mesh m;
    mesh_alloc(&m, 5, 4);
    static const uint32_t T[] = {0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1};
    static const double X[] = {0, 0, 0, 1, 0, 0, 0, 0.01, 0, -1, 0, 0, 0, -0.01, 0};
    memcpy(m.tris, T, sizeof T);
    memcpy(m.xyz, X, sizeof X);
    rpl_topology t;
    rpl_relax r;
    topo_of(&t, &m);
    relax_checked(&r, &t, m.xyz);
    assert_int_equal(r.kind[0], RPL_RELAX_ROW_UNIFORM);
    assert_int_equal(r.skipped_flaps, 4);
    assert_int_equal(r.flaps, 0);
    assert_int_equal(r.uniform_rows, 5);
    for (uint32_t i = r.smooth.start[0]; i < r.smooth.start[1]; i++)
        assert_true(r.smooth.w[i] == 0.25);
    rpl_relax_free(&r);
    rpl_topology_free(&t);
    mesh_free(&m);

    /* 256 segments: pole triangles have a 1.4 degree apex (q ~ 0.04). */
    make_unit_sphere(&m, 6, 256);
    topo_of(&t, &m);
    relax_checked(&r, &t, m.xyz);
    assert_int_equal(r.kind[0], RPL_RELAX_ROW_UNIFORM);
    assert_int_equal(r.kind[m.nv - 1], RPL_RELAX_ROW_UNIFORM);
    assert_true(r.skipped_flaps > 0);
    assert_true(r.uniform_rows >= 2);
    /* the equator band has good triangles */
    assert_int_equal(r.kind[1 + 2 * 256], RPL_RELAX_ROW_FLAP);
    rpl_relax_free(&r);
    rpl_topology_free(&t);
    mesh_free(&m);
}

/* Degenerate flaps (zero area) are skipped even with min_quality 0, and coincident
 * positions never produce non-finite weights. */
static void test_degenerate_geometry(void **state)
{
    (void)state;
    mesh m;
    make_grid(&m, 5, 5, 1, 0.0, 3);
    /* collapse a whole row of vertices onto one point, and give one vertex NaN */
    for (uint32_t i = 0; i <= 5; i++) {
        m.xyz[3 * (2 * 6 + i)] = 2.0;
        m.xyz[3 * (2 * 6 + i) + 1] = 2.0;
    }
    rpl_relax_params p;
    rpl_relax_default_params(&p);
    p.min_quality = 0.0;
    rpl_topology t;
    topo_of(&t, &m);
    for (int pass = 0; pass < 2; pass++) {
        rpl_relax r;
        assert_int_equal(rpl_relax_build(&r, NULL, &t, m.xyz, &p), RPL_OK);
        check_relax(&r, &t);
        assert_true(r.skipped_flaps > 0);
        rpl_relax_free(&r);
        m.xyz[3 * 20 + 2] = NAN;
    }
    rpl_topology_free(&t);
    mesh_free(&m);
}

/* relax.h's flap coefficients c[0..3] of (j, k, l1, l2), written out from the definition. */
static void ref_flap(const double *xyz, uint32_t j, uint32_t k, uint32_t l1, uint32_t l2,
                     double c[4])
{
    const double *xj = xyz + 3 * j, *xk = xyz + 3 * k, *x1 = xyz + 3 * l1, *x2 = xyz + 3 * l2;
    double e[3], a[3], b[3], n1[3], n2[3];
    for (int d = 0; d < 3; d++) {
        e[d] = xk[d] - xj[d];
        a[d] = x1[d] - xj[d];
        b[d] = x2[d] - xj[d];
    }
    n1[0] = e[1] * a[2] - e[2] * a[1];
    n1[1] = e[2] * a[0] - e[0] * a[2];
    n1[2] = e[0] * a[1] - e[1] * a[0];
    n2[0] = e[1] * b[2] - e[2] * b[1];
    n2[1] = e[2] * b[0] - e[0] * b[2];
    n2[2] = e[0] * b[1] - e[1] * b[0];
    double L = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    double A1 = 0.5 * sqrt(n1[0] * n1[0] + n1[1] * n1[1] + n1[2] * n1[2]);
    double A2 = 0.5 * sqrt(n2[0] * n2[0] + n2[1] * n2[1] + n2[2] * n2[2]);
    double s1 = (a[0] * e[0] + a[1] * e[1] + a[2] * e[2]) / L;
    double s2 = (b[0] * e[0] + b[1] * e[1] + b[2] * e[2]) / L;
    c[0] = -((L - s1) / A1 + (L - s2) / A2);
    c[1] = -(s1 / A1 + s2 / A2);
    c[2] = L / A1;
    c[3] = L / A2;
}

/* A two-triangle fan (the closed "pillow" (0, 1, 2), (0, 2, 1)): every vertex is interior
 * with a ring of two, so a link's flap holds the row's own vertex in both opposite-corner
 * slots (c_i sums both, and the vertex gets no entry of its own row), and a spoke's holds
 * the other neighbour twice. The rows against relax.h's formula over E2 as flap_row() walks
 * it (spoke 0, link 0, spoke 1, link 1: the one link edge twice). */
static void test_two_triangle_fan(void **state)
{
    (void)state;
    mesh m;
    mesh_alloc(&m, 3, 2);
    static const uint32_t tris[6] = {0, 1, 2, 0, 2, 1};
    static const double xyz[9] = {0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.5, 1.5, 0.25};
    memcpy(m.tris, tris, sizeof tris);
    memcpy(m.xyz, xyz, sizeof xyz);
    rpl_topology t;
    topo_of(&t, &m);
    rpl_relax r;
    relax_checked(&r, &t, m.xyz);
    for (uint32_t i = 0; i < 3; i++) {
        assert_int_equal(r.kind[i], RPL_RELAX_ROW_FLAP);
        uint32_t n;
        const uint32_t *p = rpl_topology_ring(&t, i, &n);
        assert_int_equal(n, 2);
        double num[3] = {0, 0, 0}, den = 0.0;
        for (uint32_t j = 0; j < 2; j++) {
            /* the spoke (i, p[j]), opposite corners p[1 - j] twice; the link (p[j], p[1 - j]),
             * opposite corners i twice */
            const uint32_t spoke[4] = {i < p[j] ? i : p[j], i < p[j] ? p[j] : i, p[1 - j],
                                       p[1 - j]};
            const uint32_t lo = p[0] < p[1] ? p[0] : p[1], hi = p[0] < p[1] ? p[1] : p[0];
            const uint32_t link[4] = {lo, hi, i, i};
            const uint32_t *f[2] = {spoke, link};
            for (int q = 0; q < 2; q++) {
                double c[4], ci = 0.0;
                ref_flap(m.xyz, f[q][0], f[q][1], f[q][2], f[q][3], c);
                for (int s = 0; s < 4; s++)
                    if (f[q][s] == i)
                        ci += c[s];
                den += ci * ci;
                for (int s = 0; s < 4; s++)
                    if (f[q][s] != i)
                        num[f[q][s]] += ci * c[s];
            }
        }
        assert_int_equal(r.smooth.start[i + 1] - r.smooth.start[i], 2);
        for (uint32_t x = r.smooth.start[i]; x < r.smooth.start[i + 1]; x++) {
            const double want = -num[r.smooth.nbr[x]] / den;
            if (fabs(r.smooth.w[x] - want) > 1e-12 * fabs(want))
                fail_msg("vertex %u, neighbour %u: %.17g, formula %.17g", i, r.smooth.nbr[x],
                         r.smooth.w[x], want);
        }
    }
    rpl_relax_free(&r);
    rpl_topology_free(&t);
    mesh_free(&m);
}

/* Non-manifold vertices get uniform rows; isolated vertices empty rows that leave them in
 * place; the invariants hold on random triangle soups and random sphere subsets. */
/* A random triangle soup (up to 14 vertices, 39 triangles, repeated corners and
 * non-manifold edges likely) from *seed; the positions are the caller's. */
static void random_soup(mesh *m, uint32_t *seed)
{
    uint32_t nv = 3 + rnd(seed) % 12, nt = rnd(seed) % 40;
    mesh_alloc(m, nv, nt);
    for (uint32_t i = 0; i < 3 * nt; i++)
        m->tris[i] = rnd(seed) % nv;
}

/* Sphere s with a random share of its triangles left out (holes, pinches, pieces). */
static void holed_sphere(mesh *m, const mesh *s, uint32_t *seed)
{
    mesh_alloc(m, s->nv, s->nt);
    memcpy(m->xyz, s->xyz, sizeof(double) * 3 * s->nv);
    uint32_t nt = 0, keep = 1 + rnd(seed) % 4;
    for (uint32_t k = 0; k < s->nt; k++)
        if (rnd(seed) % 5 < keep)
            memcpy(m->tris + 3 * nt++, s->tris + 3 * k, 3 * sizeof(uint32_t));
    m->nt = nt;
}

static void test_nonmanifold_and_soups(void **state)
{
    (void)state;
    /* bowtie: two triangles sharing vertex 0, plus unreferenced vertex 5 */
    mesh m;
    mesh_alloc(&m, 6, 2);
    static const uint32_t T[] = {0, 1, 2, 0, 3, 4};
    static const double X[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0, 7, 7, 7};
    memcpy(m.tris, T, sizeof T);
    memcpy(m.xyz, X, sizeof X);
    rpl_topology t;
    rpl_relax r;
    topo_of(&t, &m);
    relax_checked(&r, &t, m.xyz);
    assert_int_equal(r.kind[0], RPL_RELAX_ROW_UNIFORM);
    assert_int_equal(r.kind[5], RPL_RELAX_ROW_EMPTY);
    double out[3];
    rpl_relax_apply_row(&r.smooth, 5, m.xyz, out);
    assert_true(out[0] == 7 && out[1] == 7 && out[2] == 7);
    rpl_relax_free(&r);
    rpl_topology_free(&t);
    mesh_free(&m);

    uint32_t seed = 31337;
    for (int iter = 0; iter < 200; iter++) {
        random_soup(&m, &seed);
        for (uint32_t i = 0; i < 3 * m.nv; i++)
            m.xyz[i] = (double)(rnd(&seed) % 5) * 0.5;
        topo_of(&t, &m);
        relax_checked(&r, &t, m.xyz);
        double *f = frames_checked(&m, &t, NULL);
        free(f);
        rpl_relax_free(&r);
        rpl_topology_free(&t);
        mesh_free(&m);
    }

    mesh s;
    make_unit_sphere(&s, 9, 11);
    for (int iter = 0; iter < 30; iter++) {
        holed_sphere(&m, &s, &seed);
        topo_of(&t, &m);
        relax_checked(&r, &t, m.xyz);
        double *f = frames_checked(&m, &t, NULL);
        free(f);
        rpl_relax_free(&r);
        rpl_topology_free(&t);
        mesh_free(&m);
    }
    mesh_free(&s);
}

/* The synthetic animations' frames (curved, waving, two components). */
static void test_synth_meshes(void **state)
{
    (void)state;
    for (int which = 0; which < 3; which++) {
        rpl_anim a;
        int st = which == 0 ? synth_grid(&a, 12, 9, 3)
                 : which == 1 ? synth_sphere(&a, 10, 14, 3)
                              : synth_two_components(&a, 8, 3);
        assert_int_equal(st, RPL_OK);
        mesh m;
        mesh_from_anim(&m, &a);
        rpl_topology t;
        rpl_relax r;
        topo_of(&t, &m);
        relax_checked(&r, &t, m.xyz);
        double *f = frames_checked(&m, &t, NULL);
        free(f);
        rpl_relax_free(&r);
        rpl_topology_free(&t);
        mesh_free(&m);
        rpl_anim_free(&a);
    }
}

/* The geometry-free rule (for I-frames): uniform 1-ring rows, 0.5 / 0.5 on the boundary,
 * no positions needed; the divided-difference rule still needs them. */
static void test_uniform_rule(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 6, 5, 1), RPL_OK);
    mesh m;
    mesh_from_anim(&m, &a);
    rpl_topology t;
    topo_of(&t, &m);
    rpl_relax_params p;
    rpl_relax_default_params(&p);
    rpl_relax r;
    assert_int_equal(rpl_relax_build(&r, NULL, &t, NULL, &p), RPL_ERR_INVALID_ARG);
    p.rule = RPL_RELAX_UNIFORM;
    assert_int_equal(rpl_relax_build(&r, NULL, &t, NULL, &p), RPL_OK);
    assert_int_equal(r.uniform_rows, t.nverts);
    assert_int_equal(r.flaps, 0);
    for (uint32_t v = 0; v < t.nverts; v++) {
        uint32_t m_ring;
        rpl_topology_ring(&t, v, &m_ring);
        uint32_t a0 = r.smooth.start[v], b0 = r.smooth.start[v + 1];
        assert_int_equal(b0 - a0, m_ring);
        for (uint32_t i = a0; i < b0; i++)
            assert_true(r.smooth.w[i] == 1.0 / m_ring);
        uint32_t ai = r.interp.start[v], bi = r.interp.start[v + 1];
        if (t.vflags[v] & RPL_VF_BOUNDARY) {
            assert_int_equal(bi - ai, 2);
            assert_true(r.interp.w[ai] == 0.5 && r.interp.w[ai + 1] == 0.5);
        } else {
            assert_int_equal(bi - ai, m_ring);
        }
    }
    /* the same rows whatever the positions */
    rpl_relax r2;
    assert_int_equal(rpl_relax_build(&r2, NULL, &t, m.xyz, &p), RPL_OK);
    assert_memory_equal(r.interp.w, r2.interp.w, sizeof(double) * r.interp.start[t.nverts]);
    rpl_relax_free(&r2);
    rpl_relax_free(&r);
    rpl_topology_free(&t);
    mesh_free(&m);
    rpl_anim_free(&a);
}

/* The uniform rule's interpolation-only rows (the geometry-free pyramid's: written from the
 * sorted edge list, without a sort) against the same rule's interpolation rows built with
 * the smooth rows (each a copy of its sorted ring, or the boundary pair): the same starts,
 * neighbours, weights and kinds, bit for bit, on boundaries, holes, non-manifold soups,
 * bowties and isolated vertices, with and without a subset. */
static void check_uniform_interp_only(const rpl_topology *t, uint32_t seed)
{
    rpl_relax_params p;
    rpl_relax_default_params(&p);
    p.rule = RPL_RELAX_UNIFORM;
    uint8_t *want = malloc(t->nverts ? t->nverts : 1);
    assert_non_null(want);
    for (uint32_t v = 0; v < t->nverts; v++)
        want[v] = rnd(&seed) % 4 != 0;
    for (int sub = 0; sub < 2; sub++) {
        rpl_relax a, b;
        p.interp_only = 0;
        assert_int_equal(rpl_relax_build_some(&a, NULL, t, NULL, &p, sub ? want : NULL), RPL_OK);
        p.interp_only = 1;
        assert_int_equal(rpl_relax_build_some(&b, NULL, t, NULL, &p, sub ? want : NULL), RPL_OK);
        assert_null(b.smooth.start);
        assert_int_equal(a.uniform_rows, b.uniform_rows);
        const uint32_t V = t->nverts, n = a.interp.start[V];
        assert_memory_equal(a.interp.start, b.interp.start, sizeof(uint32_t) * (V + 1));
        assert_memory_equal(a.kind, b.kind, V ? V : 1);
        if (n) {
            assert_memory_equal(a.interp.nbr, b.interp.nbr, sizeof(uint32_t) * n);
            assert_memory_equal(a.interp.w, b.interp.w, sizeof(double) * n);
        }
        for (uint32_t v = 0; v < V; v++) /* sorted, as every row is */
            for (uint32_t j = b.interp.start[v] + 1; j < b.interp.start[v + 1]; j++)
                assert_true(b.interp.nbr[j - 1] < b.interp.nbr[j]);
        rpl_relax_free(&a);
        rpl_relax_free(&b);
    }
    free(want);
}

static void test_uniform_interp_only(void **state)
{
    (void)state;
    mesh m;
    rpl_topology t;
    uint32_t seed = 4242;
    for (int k = 0; k < 4; k++) {
        if (k == 0)
            make_grid(&m, 9, 7, 0, 0.2, 5);
        else if (k == 1)
            make_grid(&m, 6, 8, 1, 0.0, 9);
        else if (k == 2)
            make_disk(&m);
        else
            make_unit_sphere(&m, 12, 24);
        mesh sh;
        shuffled(&sh, &m, 77 + (uint32_t)k); /* rings far from sorted */
        topo_of(&t, &m);
        check_uniform_interp_only(&t, seed++);
        rpl_topology_free(&t);
        topo_of(&t, &sh);
        check_uniform_interp_only(&t, seed++);
        rpl_topology_free(&t);
        mesh_free(&sh);
        mesh_free(&m);
    }
    /* bowtie with an unreferenced vertex; random soups; a sphere with holes */
    mesh_alloc(&m, 6, 2);
    static const uint32_t T[] = {0, 1, 2, 0, 3, 4};
    memcpy(m.tris, T, sizeof T);
    memset(m.xyz, 0, sizeof(double) * 3 * 6);
    topo_of(&t, &m);
    check_uniform_interp_only(&t, seed++);
    rpl_topology_free(&t);
    mesh_free(&m);
    for (int iter = 0; iter < 200; iter++) {
        random_soup(&m, &seed);
        memset(m.xyz, 0, sizeof(double) * 3 * m.nv);
        topo_of(&t, &m);
        check_uniform_interp_only(&t, seed++);
        rpl_topology_free(&t);
        mesh_free(&m);
    }
    mesh s;
    make_unit_sphere(&s, 9, 11);
    for (int iter = 0; iter < 30; iter++) {
        holed_sphere(&m, &s, &seed);
        topo_of(&t, &m);
        check_uniform_interp_only(&t, seed++);
        rpl_topology_free(&t);
        mesh_free(&m);
    }
    mesh_free(&s);
}

/* Independence from the triangle order and corner rotation. */
static void test_relax_permutation(void **state)
{
    (void)state;
    for (int which = 0; which < 3; which++) {
        mesh m, m2;
        if (which == 0)
            make_grid(&m, 9, 8, 1, 0.3, 11);
        else if (which == 1)
            make_unit_sphere(&m, 12, 17);
        else
            make_disk(&m);
        for (uint32_t s = 1; s <= 3; s++) {
            shuffled(&m2, &m, s * 7919u);
            rpl_topology t, t2;
            rpl_relax r, r2;
            topo_of(&t, &m);
            topo_of(&t2, &m2);
            relax_of(&r, &t, &m);
            relax_of(&r2, &t2, &m2);
            expect_same_relax(&r, &r2);
            rpl_relax_free(&r);
            rpl_relax_free(&r2);
            rpl_topology_free(&t);
            rpl_topology_free(&t2);
            mesh_free(&m2);
        }
        mesh_free(&m);
    }
}

static void test_bad_args(void **state)
{
    (void)state;
    mesh m;
    make_grid(&m, 2, 2, 0, 0.0, 1);
    rpl_topology t;
    topo_of(&t, &m);
    rpl_relax r;
    rpl_relax_params p;
    rpl_relax_default_params(&p);
    assert_int_equal(rpl_relax_build(NULL, NULL, &t, m.xyz, &p), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_relax_build(&r, NULL, NULL, m.xyz, &p), RPL_ERR_INVALID_ARG);
    assert_null(r.kind);
    assert_int_equal(rpl_relax_build(&r, NULL, &t, NULL, &p), RPL_ERR_INVALID_ARG);
    p.min_quality = -1;
    assert_int_equal(rpl_relax_build(&r, NULL, &t, m.xyz, &p), RPL_ERR_INVALID_ARG);
    p.min_quality = NAN;
    assert_int_equal(rpl_relax_build(&r, NULL, &t, m.xyz, &p), RPL_ERR_INVALID_ARG);
    p.min_quality = 0.05;
    p.rule = (rpl_relax_rule)7;
    assert_int_equal(rpl_relax_build(&r, NULL, &t, m.xyz, &p), RPL_ERR_INVALID_ARG);
    rpl_relax_free(&r);
    rpl_relax_free(NULL);
    rpl_frame_stencil s;
    assert_int_equal(rpl_frame_stencil_build(&s, NULL, NULL, NULL, 0), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_frame_stencil_build(NULL, NULL, &t, NULL, 0), RPL_ERR_INVALID_ARG);
    rpl_frame_stencil_free(&s);
    rpl_frame_stencil_free(NULL);
    rpl_topology_free(&t);
    mesh_free(&m);

    /* empty mesh */
    mesh e;
    mesh_alloc(&e, 0, 0);
    topo_of(&t, &e);
    assert_int_equal(rpl_relax_build(&r, NULL, &t, e.xyz, NULL), RPL_OK);
    assert_int_equal(r.smooth.start[0], 0);
    rpl_relax_free(&r);
    assert_int_equal(rpl_frame_stencil_build(&s, NULL, &t, NULL, 0), RPL_OK);
    rpl_frame_stencil_free(&s);
    rpl_topology_free(&t);
    mesh_free(&e);
}

/* ---------------------------------------------------------------------------------------
 * The bilateral (feature-preserving) rule. */

static void bilateral_params(rpl_relax_params *p, double sigma)
{
    rpl_relax_default_params(p);
    p->rule = RPL_RELAX_BILATERAL;
    p->feature_sigma = sigma;
}

/* Weight of neighbour u in row v of rows (0 when absent). */
static double row_weight(const rpl_relax_rows *rows, uint32_t v, uint32_t u)
{
    for (uint32_t i = rows->start[v]; i < rows->start[v + 1]; i++)
        if (rows->nbr[i] == u)
            return rows->w[i];
    return 0.0;
}

/* Planar meshes: every flap is flat (phi = 1), so the bilateral rows are the GSS99 rows and
 * reproduce linear functions; the row invariants hold and a second build is bit-identical. */
static void test_bilateral_planar(void **state)
{
    (void)state;
    for (int which = 0; which < 4; which++) {
        mesh m;
        switch (which) {
        case 0: make_grid(&m, 8, 6, 0, 0.0, 1); break;
        case 1: make_grid(&m, 11, 8, 1, 0.25, 4242); break;
        case 2: make_disk(&m); break;
        default: make_grid(&m, 9, 7, 0, 0.3, 2024); break;
        }
        rpl_topology t;
        topo_of(&t, &m);
        rpl_relax_params p;
        bilateral_params(&p, RPL_RELAX_DEFAULT_FEATURE_SIGMA);
        rpl_relax r, g, r2;
        assert_int_equal(rpl_relax_build(&r, NULL, &t, m.xyz, &p), RPL_OK);
        assert_int_equal(rpl_relax_build(&r2, NULL, &t, m.xyz, &p), RPL_OK);
        assert_int_equal(rpl_relax_build(&g, NULL, &t, m.xyz, NULL), RPL_OK);
        check_relax(&r, &t);
        expect_same_relax(&r, &r2);
        assert_int_equal(r.flaps, g.flaps);
        assert_memory_equal(r.smooth.start, g.smooth.start, sizeof(uint32_t) * (t.nverts + 1));
        for (size_t i = 0; i < r.smooth.start[t.nverts]; i++) {
            assert_int_equal(r.smooth.nbr[i], g.smooth.nbr[i]);
            assert_true(fabs(r.smooth.w[i] - g.smooth.w[i]) <= 1e-14);
        }
        uint32_t nflap;
        check_linear_precision(&r, &m, &nflap);
        assert_true(nflap > 0);
        rpl_relax_free(&r);
        rpl_relax_free(&r2);
        rpl_relax_free(&g);
        rpl_topology_free(&t);
        mesh_free(&m);
    }
}

/* A grid folded along x = 4 into a V (z = |x - 4|: a 90 degree crease). The rows still sum
 * to 1; the crease's centre vertex keeps the mesh's point symmetry about it; a vertex beside
 * the crease leans less on the far side than with GSS99, and more so for a smaller sigma;
 * a huge sigma gives back GSS99. */
static void test_bilateral_crease(void **state)
{
    (void)state;
    mesh m;
    make_grid(&m, 8, 6, 0, 0.0, 1);
    for (uint32_t v = 0; v < m.nv; v++)
        m.xyz[3 * v + 2] = fabs(m.xyz[3 * v] - 4.0);
    rpl_topology t;
    topo_of(&t, &m);
    rpl_relax g;
    assert_int_equal(rpl_relax_build(&g, NULL, &t, m.xyz, NULL), RPL_OK);
    const uint32_t W = 9, centre = 3 * W + 4, beside = 3 * W + 3;
    double far_prev = -1.0;
    const double sigmas[] = {1e9, 1.0, 0.25, 0.1};
    for (int si = 0; si < 4; si++) {
        rpl_relax_params p;
        bilateral_params(&p, sigmas[si]);
        rpl_relax r;
        assert_int_equal(rpl_relax_build(&r, NULL, &t, m.xyz, &p), RPL_OK);
        check_relax(&r, &t);
        /* point symmetry about the centre: (4 + a, 3 + b) <-> (4 - a, 3 - b) */
        for (uint32_t i = r.smooth.start[centre]; i < r.smooth.start[centre + 1]; i++) {
            uint32_t u = r.smooth.nbr[i], x = u % W, y = u / W;
            uint32_t mirror = (6 - y) * W + (8 - x);
            if (fabs(r.smooth.w[i] - row_weight(&r.smooth, centre, mirror)) > 1e-12)
                fail_msg("sigma %g: w(%u) = %.17g, w(%u) = %.17g", sigmas[si], u,
                         r.smooth.w[i], mirror, row_weight(&r.smooth, centre, mirror));
        }
        /* the weight the vertex beside the crease puts beyond it (x > 4) */
        double far = 0.0, far_g = 0.0;
        for (uint32_t i = r.smooth.start[beside]; i < r.smooth.start[beside + 1]; i++)
            if (r.smooth.nbr[i] % W > 4)
                far += fabs(r.smooth.w[i]);
        for (uint32_t i = g.smooth.start[beside]; i < g.smooth.start[beside + 1]; i++)
            if (g.smooth.nbr[i] % W > 4)
                far_g += fabs(g.smooth.w[i]);
        assert_true(far_g > 0.0);
        if (si == 0) {
            /* sigma = 1e9: phi = 1 to rounding */
            assert_true(fabs(far - far_g) < 1e-12);
        } else {
            assert_true(far < far_prev);
            assert_true(far < far_g);
        }
        far_prev = far;
        rpl_relax_free(&r);
    }
    rpl_relax_free(&g);
    rpl_topology_free(&t);
    mesh_free(&m);
}

/* Degenerate geometry: coincident rows of vertices, a NaN vertex,
 * a sharp fold and a whole mesh on one point; invariants hold, weights stay finite. Bad
 * feature_sigma values are refused. */
static void test_bilateral_degenerate(void **state)
{
    (void)state;
    rpl_relax_params p;
    bilateral_params(&p, 0.25);
    p.min_quality = 0.0;
    mesh m;
    make_grid(&m, 5, 5, 1, 0.0, 3);
    for (uint32_t i = 0; i <= 5; i++) {
        m.xyz[3 * (2 * 6 + i)] = 2.0;
        m.xyz[3 * (2 * 6 + i) + 1] = 2.0;
    }
    rpl_topology t;
    topo_of(&t, &m);
    for (int pass = 0; pass < 2; pass++) {
        rpl_relax r;
        assert_int_equal(rpl_relax_build(&r, NULL, &t, m.xyz, &p), RPL_OK);
        check_relax(&r, &t);
        assert_true(r.skipped_flaps > 0);
        rpl_relax_free(&r);
        m.xyz[3 * 20 + 2] = NAN;
    }
    rpl_topology_free(&t);
    mesh_free(&m);

    /* a sharp fold: row 1 of a 4 x 2 grid lifted straight above row 0 (a vertical wall,
     * then back down at about 27 degrees) */
    make_grid(&m, 4, 2, 0, 0.0, 1);
    for (uint32_t i = 0; i <= 4; i++) {
        double *q = m.xyz + 3 * (2 * 5 + i);
        q[1] = 0.0;
        q[2] = 1.0;
    }
    topo_of(&t, &m);
    rpl_relax r;
    assert_int_equal(rpl_relax_build(&r, NULL, &t, m.xyz, &p), RPL_OK);
    check_relax(&r, &t);
    rpl_relax_free(&r);
    /* all on one point: no usable flap, uniform rows */
    for (uint32_t v = 0; v < m.nv; v++)
        m.xyz[3 * v] = m.xyz[3 * v + 1] = m.xyz[3 * v + 2] = 1.0;
    assert_int_equal(rpl_relax_build(&r, NULL, &t, m.xyz, &p), RPL_OK);
    check_relax(&r, &t);
    assert_int_equal(r.flaps, 0);
    rpl_relax_free(&r);

    const double bad[] = {0.0, -1.0, NAN, INFINITY};
    for (int i = 0; i < 4; i++) {
        p.feature_sigma = bad[i];
        assert_int_equal(rpl_relax_build(&r, NULL, &t, m.xyz, &p), RPL_ERR_INVALID_ARG);
        assert_null(r.kind);
    }
    /* the other rules ignore it */
    p.rule = RPL_RELAX_GSS99;
    assert_int_equal(rpl_relax_build(&r, NULL, &t, m.xyz, &p), RPL_OK);
    rpl_relax_free(&r);
    rpl_topology_free(&t);
    mesh_free(&m);
}

/* One Jacobi step x' = R(x) on a unit UV sphere: GSS99 moves the (smooth) surface far less
 * than uniform umbrella weights do. Also reports how far each moves off the sphere (normal)
 * and along it (tangential). */
static void jacobi_displacement(const rpl_relax_rows *rows, const mesh *m, double *mean,
                                double *mean_tan)
{
    double s = 0, st = 0;
    for (uint32_t v = 0; v < m->nv; v++) {
        double out[3], d[3];
        rpl_relax_apply_row(rows, v, m->xyz, out);
        const double *x = m->xyz + 3 * (size_t)v;
        for (int c = 0; c < 3; c++)
            d[c] = out[c] - x[c];
        double dn = d[0] * x[0] + d[1] * x[1] + d[2] * x[2];
        double l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        s += sqrt(l2);
        st += sqrt(fmax(0.0, l2 - dn * dn));
    }
    *mean = s / m->nv;
    *mean_tan = st / m->nv;
}

static void test_sphere_vs_uniform(void **state)
{
    (void)state;
    static const unsigned SIZES[][2] = {{12, 24}, {24, 40}, {48, 96}};
    for (int k = 0; k < 3; k++) {
        mesh m;
        make_unit_sphere(&m, SIZES[k][0], SIZES[k][1]);
        rpl_topology t;
        rpl_relax r;
        topo_of(&t, &m);
        relax_checked(&r, &t, m.xyz);
        /* uniform rows: the same arrays with every weight 1/n over the ring */
        rpl_relax_rows u;
        u.start = t.ring_start;
        u.nbr = t.ring;
        u.w = malloc(sizeof(double) * t.ring_start[m.nv]);
        assert_non_null(u.w);
        for (uint32_t v = 0; v < m.nv; v++)
            for (uint32_t i = t.ring_start[v]; i < t.ring_start[v + 1]; i++)
                u.w[i] = 1.0 / (t.ring_start[v + 1] - t.ring_start[v]);
        double g, gt, un, ut;
        jacobi_displacement(&r.smooth, &m, &g, &gt);
        jacobi_displacement(&u, &m, &un, &ut);
        print_message("sphere %ux%u (%u verts, %u uniform rows): mean |x'-x| GSS99 %.3e "
                      "(tangential %.3e), uniform %.3e (tangential %.3e), ratio %.1f\n",
                      SIZES[k][0], SIZES[k][1], m.nv, r.uniform_rows, g, gt, un, ut, un / g);
        assert_true(un > 3.0 * g);
        free(u.w);
        rpl_relax_free(&r);
        rpl_topology_free(&t);
        mesh_free(&m);
    }
}

/* ---------------------------------------------------------------------------------------
 * Frame tests. */

static void expect_vec(const double *got, double x, double y, double z, double tol)
{
    if (fabs(got[0] - x) > tol || fabs(got[1] - y) > tol || fabs(got[2] - z) > tol)
        fail_msg("(%.17g %.17g %.17g) != (%g %g %g)", got[0], got[1], got[2], x, y, z);
}

/* Planar grid: n = +z exactly (CCW triangles), the interior tangent from the canonical
 * first neighbour (lowest index: down-left), the boundary tangent along the boundary against
 * the loop direction. */
static void test_frames_grid(void **state)
{
    (void)state;
    mesh m;
    uint32_t nx = 6, ny = 5;
    make_grid(&m, nx, ny, 0, 0.0, 1);
    rpl_topology t;
    topo_of(&t, &m);
    double worst = 0;
    double *f = frames_checked(&m, &t, &worst);
    const double h = sqrt(0.5);
    for (uint32_t v = 0; v < m.nv; v++) {
        const double *F = f + 9 * (size_t)v;
        assert_true(F[0] == 0.0 && F[1] == 0.0 && F[2] == 1.0);
        uint32_t i = v % (nx + 1), j = v / (nx + 1);
        int corner = (i == 0 || i == nx) && (j == 0 || j == ny);
        if (!(t.vflags[v] & RPL_VF_BOUNDARY)) {
            /* ring CCW from (-1,-1): (-1,-1) (0,-1) (1,0) (1,1) (0,1) (-1,0); t1 = (-3,-3) */
            expect_vec(F + 3, -h, -h, 0, 1e-15);
            expect_vec(F + 6, h, -h, 0, 1e-15);
        } else if (j == 0 && !corner) {
            /* bottom edge: the loop runs +x; t = p_{m-1} - p_0 = -x; b = n x t = -y points
             * away from the surface */
            expect_vec(F + 3, -1, 0, 0, 1e-15);
            expect_vec(F + 6, 0, -1, 0, 1e-15);
        } else if (i == nx && !corner) {
            expect_vec(F + 3, 0, -1, 0, 1e-15);
            expect_vec(F + 6, 1, 0, 0, 1e-15);
        }
    }
    free(f);

    /* The second Loop tangent is signed so that t1 x t2 is the front-side normal: check on
     * the stencil of every grid vertex and of half-disk boundary fans with m = 2 .. 9. */
    rpl_frame_stencil s;
    assert_int_equal(rpl_frame_stencil_build(&s, NULL, &t, NULL, 0), RPL_OK);
    for (uint32_t v = 0; v < m.nv; v++) {
        double t1[3] = {0, 0, 0}, t2[3] = {0, 0, 0};
        for (uint32_t k = s.start[v]; k < s.start[v + 1]; k++)
            for (int c = 0; c < 3; c++) {
                double d = m.xyz[3 * s.ring[k] + c] - m.xyz[3 * v + c];
                t1[c] += rpl_frame_tw(&s, v)[k - s.start[v]] * d;
                t2[c] += rpl_frame_tw2(&s, v)[k - s.start[v]] * d;
            }
        assert_true(t1[0] * t2[1] - t1[1] * t2[0] > 0);
    }
    rpl_frame_stencil_free(&s);
    rpl_topology_free(&t);
    mesh_free(&m);

    for (uint32_t nb = 2; nb <= 9; nb++) {
        /* vertex 0 at the origin, ring 1..nb on the upper half circle from +x to -x */
        mesh d;
        mesh_alloc(&d, nb + 1, nb - 1);
        for (uint32_t k = 0; k < nb; k++) {
            double a = PI * k / (nb - 1);
            d.xyz[3 * (k + 1)] = cos(a);
            d.xyz[3 * (k + 1) + 1] = sin(a);
        }
        if (nb == 2) { /* a single triangle: (0, 1, 2) with 2 above */
            d.xyz[3 * 2] = 0.0;
            d.xyz[3 * 2 + 1] = 1.0;
        }
        for (uint32_t k = 0; k + 1 < nb; k++) {
            d.tris[3 * k] = 0;
            d.tris[3 * k + 1] = k + 1;
            d.tris[3 * k + 2] = k + 2;
        }
        topo_of(&t, &d);
        assert_int_equal(rpl_frame_stencil_build(&s, NULL, &t, NULL, 0), RPL_OK);
        double t1[3] = {0, 0, 0}, t2[3] = {0, 0, 0};
        for (uint32_t k = s.start[0]; k < s.start[1]; k++)
            for (int c = 0; c < 3; c++) {
                t1[c] += rpl_frame_tw(&s, 0)[k - s.start[0]] * d.xyz[3 * s.ring[k] + c];
                t2[c] += rpl_frame_tw2(&s, 0)[k - s.start[0]] * d.xyz[3 * s.ring[k] + c];
            }
        assert_true(t1[0] * t2[1] - t1[1] * t2[0] > 0);
        /* tw2 is -t_across of pbrt-v3 (as written there, with libm) on random points p_k and
         * v = 0; the ring is in the order of the fan, vertex k + 1 = p_k. */
        uint32_t seed = 17 * nb;
        double q[10][3], want[3] = {0, 0, 0}, got[3] = {0, 0, 0};
        for (uint32_t k = 0; k < nb; k++)
            for (int c = 0; c < 3; c++)
                q[k][c] = rnd_sym(&seed);
        for (int c = 0; c < 3; c++) {
            if (nb == 2)
                want[c] = q[0][c] + q[1][c];
            else if (nb == 3)
                want[c] = q[1][c];
            else if (nb == 4)
                want[c] = -q[0][c] + 2 * q[1][c] + 2 * q[2][c] - q[3][c];
            else {
                double th = PI / (nb - 1), acc = sin(th) * (q[0][c] + q[nb - 1][c]);
                for (uint32_t k = 1; k + 1 < nb; k++)
                    acc += (2 * cos(th) - 2) * sin(k * th) * q[k][c];
                want[c] = -acc;
            }
            for (uint32_t k = s.start[0]; k < s.start[1]; k++) {
                assert_int_equal(s.ring[k], k - s.start[0] + 1);
                got[c] -= rpl_frame_tw2(&s, 0)[k - s.start[0]] * q[s.ring[k] - 1][c];
            }
        }
        expect_vec(got, want[0], want[1], want[2], 1e-14);
        /* t_along = p_{m-1} - p_0 */
        assert_true(rpl_frame_tw(&s, 0)[0] == -1.0 &&
                    rpl_frame_tw(&s, 0)[s.start[1] - s.start[0] - 1] == 1.0);
        double *g = frames_checked(&d, &t, &worst);
        expect_vec(g, 0, 0, 1, 1e-15);
        expect_vec(g + 3, nb == 2 ? -h : -1, nb == 2 ? h : 0, 0, 1e-15);
        free(g);
        rpl_frame_stencil_free(&s);
        rpl_topology_free(&t);
        mesh_free(&d);
    }
    print_message("grid frames: max orthonormality / det error %.2e\n", worst);
}

/* The stencil's interior Loop coefficients (computed without libm) are cos / sin of
 * 2 pi j / n to within ~1.5 ulp, exact at multiples of a quarter turn, for fans of
 * valence 2 .. 64 (valence 2: a two-triangle pillow). */
static void test_loop_tables(void **state)
{
    (void)state;
    for (uint32_t n = 2; n <= 64; n++) {
        mesh m;
        mesh_alloc(&m, n + 1, n);
        for (uint32_t k = 0; k < n; k++) {
            m.tris[3 * k] = 0;
            m.tris[3 * k + 1] = 1 + k;
            m.tris[3 * k + 2] = 1 + (k + 1) % n;
        }
        rpl_topology t;
        topo_of(&t, &m);
        rpl_frame_stencil s;
        assert_int_equal(rpl_frame_stencil_build(&s, NULL, &t, NULL, 0), RPL_OK);
        assert_int_equal(s.flags[0], RPL_FRAME_INTERIOR);
        assert_int_equal(s.start[1] - s.start[0], n);
        for (uint32_t j = 0; j < n; j++) {
            double c = rpl_frame_tw(&s, 0)[j], sn = rpl_frame_tw2(&s, 0)[j];
            assert_int_equal(s.ring[s.start[0] + j], 1 + j);
            /* long double reference: libm's cos(2 * PI * j / n) carries the rounding of its
             * argument (~7e-16 near 2 pi), the stencil's octant reduction does not */
            long double a = 2.0L * 3.14159265358979323846264338327950288L * j / n;
            assert_true(fabsl(c - cosl(a)) <= 2.5e-16L);
            assert_true(fabsl(sn - sinl(a)) <= 2.5e-16L);
            if ((4 * j) % n == 0) {
                /* exact, and never -0 */
                assert_true(c == 0.0 || c == 1.0 || c == -1.0);
                assert_true(sn == 0.0 || sn == 1.0 || sn == -1.0);
                assert_false(signbit(c) && c == 0.0);
                assert_false(signbit(sn) && sn == 0.0);
            }
        }
        rpl_frame_stencil_free(&s);
        rpl_topology_free(&t);
        mesh_free(&m);
    }
}

/* Sphere: normals point outward (close to the radial direction). */
static void test_frames_sphere(void **state)
{
    (void)state;
    mesh m;
    make_unit_sphere(&m, 16, 23);
    rpl_topology t;
    topo_of(&t, &m);
    double worst = 0;
    double *f = frames_checked(&m, &t, &worst);
    double mindot = 1;
    for (uint32_t v = 0; v < m.nv; v++) {
        const double *n = f + 9 * (size_t)v, *x = m.xyz + 3 * (size_t)v;
        double d = n[0] * x[0] + n[1] * x[1] + n[2] * x[2];
        if (d < mindot)
            mindot = d;
    }
    assert_true(mindot > 0.99);
    print_message("sphere frames: min n.x %.6f, max orthonormality / det error %.2e\n", mindot,
                  worst);
    free(f);
    rpl_topology_free(&t);
    mesh_free(&m);
}

/* Shuffling the triangles and rotating their corners gives identical frames, bit for bit,
 * on manifold meshes (with boundaries) and non-manifold soups alike. */
static void test_frames_permutation(void **state)
{
    (void)state;
    uint32_t seed = 2718;
    for (int iter = 0; iter < 60; iter++) {
        mesh m, m2;
        if (iter == 0)
            make_grid(&m, 7, 6, 1, 0.3, 5);
        else if (iter == 1)
            make_unit_sphere(&m, 10, 13);
        else if (iter < 30) {
            mesh s;
            make_unit_sphere(&s, 8, 9);
            mesh_alloc(&m, s.nv, s.nt);
            memcpy(m.xyz, s.xyz, sizeof(double) * 3 * s.nv);
            uint32_t nt = 0;
            for (uint32_t k = 0; k < s.nt; k++)
                if (rnd(&seed) % 4)
                    memcpy(m.tris + 3 * nt++, s.tris + 3 * k, 3 * sizeof(uint32_t));
            m.nt = nt;
            mesh_free(&s);
        } else {
            uint32_t nv = 4 + rnd(&seed) % 10, nt = rnd(&seed) % 30;
            mesh_alloc(&m, nv, nt);
            for (uint32_t i = 0; i < 3 * nt; i++)
                m.tris[i] = rnd(&seed) % nv;
            for (uint32_t i = 0; i < 3 * nv; i++)
                m.xyz[i] = rnd_sym(&seed);
        }
        shuffled(&m2, &m, seed | 1);
        rpl_topology t, t2;
        topo_of(&t, &m);
        topo_of(&t2, &m2);
        double *f = frames_checked(&m, &t, NULL), *f2 = frames_checked(&m2, &t2, NULL);
        if (m.nv)
            assert_memory_equal(f, f2, sizeof(double) * 9 * m.nv);
        free(f);
        free(f2);
        rpl_topology_free(&t);
        rpl_topology_free(&t2);
        mesh_free(&m);
        mesh_free(&m2);
    }
}

/* Frame of vertex v of a small mesh. */
static void small_frame(const uint32_t *tris, uint32_t nt, const double *xyz, uint32_t nv,
                        uint32_t v, double F[9])
{
    mesh m;
    mesh_alloc(&m, nv, nt);
    memcpy(m.tris, tris, sizeof(uint32_t) * 3 * nt);
    memcpy(m.xyz, xyz, sizeof(double) * 3 * nv);
    rpl_topology t;
    topo_of(&t, &m);
    double *f = frames_checked(&m, &t, NULL);
    memcpy(F, f + 9 * (size_t)v, sizeof(double) * 9);
    free(f);
    rpl_topology_free(&t);
    mesh_free(&m);
}

/* The fallbacks of frames.h, each on a configuration that reaches it. */
static void test_frames_fallbacks(void **state)
{
    (void)state;
    double F[9];
    const double h = sqrt(0.5);
    static const uint32_t FAN4[] = {0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1};

    /* Zero-area ring (all on the x axis): no triangle normal, no Loop normal -> +z; the Loop
     * tangent p_0 - p_2 = +2x survives. */
    static const double LINE[] = {0, 0, 0, 1, 0, 0, 2, 0, 0, -1, 0, 0, -2, 0, 0};
    small_frame(FAN4, 4, LINE, 5, 0, F);
    expect_vec(F, 0, 0, 1, 0);
    expect_vec(F + 3, 1, 0, 0, 0);
    expect_vec(F + 6, 0, 1, 0, 0);

    /* Folded boundary fan: the triangle normals cancel exactly (z - z/2 - z/2), the Loop
     * normal t_along x (-t_across) = +2z is used. */
    static const uint32_t FOLD[] = {0, 1, 2, 0, 2, 3, 0, 3, 4};
    static const double FOLDX[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0.5, -0.5, 0, -1, 0, 0};
    small_frame(FOLD, 3, FOLDX, 5, 0, F);
    expect_vec(F, 0, 0, 1, 0);
    expect_vec(F + 3, -1, 0, 0, 0);
    expect_vec(F + 6, 0, -1, 0, 0);

    /* Valence 4 with p_0 and p_2 at one position: normals cancel, the Loop normal is their
     * sum too (valence 4) -> +z; the Loop tangent p_0 - p_2 is exactly 0 -> the direction to
     * the first neighbour, (1, 1, 0). */
    static const double COIN[] = {0, 0, 0, 1, 1, 0, 0, 1, 0, 1, 1, 0, 0, -1, 0};
    small_frame(FAN4, 4, COIN, 5, 0, F);
    expect_vec(F, 0, 0, 1, 0);
    expect_vec(F + 3, h, h, 0, 1e-15);

    /* Everything on top of the vertex: +z, then the axis least aligned with it (+x). */
    static const double ZERO[15] = {0};
    small_frame(FAN4, 4, ZERO, 5, 0, F);
    expect_vec(F, 0, 0, 1, 0);
    expect_vec(F + 3, 1, 0, 0, 0);
    expect_vec(F + 6, 0, 1, 0, 0);

    /* Non-manifold vertex 0: fan A in the xy plane (normal +2z), fan B two opposite
     * triangles around the vertical edge (0, 1) whose normals cancel exactly. The tangent is
     * the first neighbour, vertex 1 = +z: parallel to n, and so is the first-neighbour
     * fallback -> the least aligned axis, +x. */
    static const uint32_t NM[] = {0, 2, 3, 0, 3, 4, 0, 1, 5, 0, 6, 1};
    static const double NMX[] = {0, 0, 0,  0, 0, 1,  1, 0, 0,  0, 1, 0,
                                 -1, 0, 0, 0, -1, 0.5, 0, -1, 0.5};
    small_frame(NM, 4, NMX, 7, 0, F);
    expect_vec(F, 0, 0, 1, 0);
    expect_vec(F + 3, 1, 0, 0, 0);
    expect_vec(F + 6, 0, 1, 0, 0);

    /* NaN positions: no NaN frame */
    double NANX[15];
    memcpy(NANX, LINE, sizeof NANX);
    NANX[3] = NAN;
    small_frame(FAN4, 4, NANX, 5, 0, F);
    expect_vec(F, 0, 0, 1, 0);
    expect_vec(F + 3, 1, 0, 0, 0);

    /* Isolated vertex 5: the identity frame */
    static const double ISO[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0, 3, 3, 3};
    small_frame(FAN4, 4, ISO, 6, 5, F);
    expect_vec(F, 0, 0, 1, 0);
    expect_vec(F + 3, 1, 0, 0, 0);
    expect_vec(F + 6, 0, 1, 0, 0);
}

/* FNV-1a over bytes: a fingerprint of arrays, printed so builds can be compared. */
static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++)
        h = (h ^ b[i]) * 1099511628211ull;
    return h;
}

/* The codec's subsets: rpl_relax_build_some (interp only) and a stencil of some vertices give
 * exactly the full build's rows and frames of those vertices, and nothing for the others. */
static void test_subsets(void **state)
{
    (void)state;
    for (int k = 0; k < 2; k++) {
        mesh m;
        if (k == 0)
            make_grid(&m, 9, 7, 0, 0.2, 5);
        else
            make_unit_sphere(&m, 12, 24);
        rpl_topology t;
        topo_of(&t, &m);
        rpl_relax full, some;
        relax_of(&full, &t, &m);
        uint8_t *want = calloc(m.nv, 1);
        uint32_t *sel = malloc(sizeof(uint32_t) * m.nv), nsel = 0;
        assert_non_null(want);
        assert_non_null(sel);
        for (uint32_t v = 0; v < m.nv; v++)
            if (v % 3 != 1) {
                want[v] = 1;
                sel[nsel++] = v;
            }
        rpl_relax_params p;
        rpl_relax_default_params(&p);
        p.interp_only = 1;
        assert_int_equal(rpl_relax_build_some(&some, NULL, &t, m.xyz, &p, want), RPL_OK);
        assert_null(some.smooth.start);
        for (uint32_t v = 0; v < m.nv; v++) {
            const rpl_relax_rows *a = &full.interp, *b = &some.interp;
            uint32_t la = a->start[v + 1] - a->start[v], lb = b->start[v + 1] - b->start[v];
            if (!want[v]) {
                assert_int_equal(lb, 0);
                continue;
            }
            assert_int_equal(la, lb);
            assert_memory_equal(a->nbr + a->start[v], b->nbr + b->start[v], 4 * (size_t)la);
            assert_memory_equal(a->w + a->start[v], b->w + b->start[v], 8 * (size_t)la);
            assert_int_equal(full.kind[v], some.kind[v]);
        }
        rpl_frame_stencil sf, ss;
        assert_int_equal(rpl_frame_stencil_build(&sf, NULL, &t, NULL, 0), RPL_OK);
        assert_int_equal(rpl_frame_stencil_build(&ss, NULL, &t, sel, nsel), RPL_OK);
        assert_int_equal(ss.nverts, nsel);
        for (uint32_t i = 0; i < nsel; i++) {
            double fa[9], fb[9];
            rpl_frame_of(&sf, m.xyz, sel[i], fa);
            rpl_frame_of(&ss, m.xyz, i, fb);
            assert_memory_equal(fa, fb, sizeof fa);
        }
        rpl_frame_stencil_free(&sf);
        rpl_frame_stencil_free(&ss);
        uint32_t bad = m.nv; /* out of range: refused, nothing allocated */
        assert_int_equal(rpl_frame_stencil_build(&ss, NULL, &t, &bad, 1), RPL_ERR_INVALID_ARG);
        rpl_frame_stencil_free(&ss);
        free(want);
        free(sel);
        rpl_relax_free(&full);
        rpl_relax_free(&some);
        rpl_topology_free(&t);
        mesh_free(&m);
    }
}

/* The operators at scale: a 42k-vertex sphere (synth_sphere(150, 280)), whose relaxation
 * rows and frames are checked as on the small meshes (every invariant, built twice to the
 * same bits), and whose build visits each interior edge's flap once and keeps each row within
 * the 2-ring: the work that makes both linear in the mesh. How fast they are is measured by
 * bench/bench_pyramid ("operators"), not asserted here: a timed assertion fails on a loaded
 * machine, or under the sanitizers, without anything being wrong. */
static void test_large_sphere(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 150, 280, 1), RPL_OK);
    mesh m;
    mesh_from_anim(&m, &a);
    rpl_anim_free(&a);
    rpl_topology t;
    topo_of(&t, &m);
    assert_true(m.nv > 40000);
    assert_int_equal(t.report.boundary_edges, 0); /* closed: every edge has a flap */
    rpl_relax r;
    relax_checked(&r, &t, m.xyz);
    assert_int_equal(r.flaps + r.skipped_flaps, t.nedges);
    /* a vertex's flap row holds its 2-ring (checked): on this mesh of valence 6 at most
     * 1 + 6 + 12 = 19 entries, and its interpolating row no more */
    assert_true(r.smooth.start[m.nv] <= 19 * (size_t)m.nv);
    assert_true(r.interp.start[m.nv] <= r.smooth.start[m.nv]);
    double worst = 0;
    double *f = frames_checked(&m, &t, &worst);
    uint64_t h = 14695981039346656037ull;
    h = fnv(h, r.smooth.w, sizeof(double) * r.smooth.start[m.nv]);
    h = fnv(h, r.interp.w, sizeof(double) * r.interp.start[m.nv]);
    h = fnv(h, f, sizeof(double) * 9 * m.nv);
    print_message("# %u verts, %u tris: %u flaps, %u skipped, %u uniform rows; worst frame "
                  "error %.3g; fingerprint of weights and frames %016llx\n", m.nv, m.nt,
                  r.flaps, r.skipped_flaps, r.uniform_rows, worst, (unsigned long long)h);
    rpl_relax_free(&r);
    free(f);
    rpl_topology_free(&t);
    mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_linear_precision),
        cmocka_unit_test(test_uniform_rule),
        cmocka_unit_test(test_uniform_interp_only),
        cmocka_unit_test(test_regular_grid_row),
        cmocka_unit_test(test_boundary_rows),
        cmocka_unit_test(test_sliver_skipped),
        cmocka_unit_test(test_sliver_fallback),
        cmocka_unit_test(test_degenerate_geometry),
        cmocka_unit_test(test_two_triangle_fan),
        cmocka_unit_test(test_nonmanifold_and_soups),
        cmocka_unit_test(test_synth_meshes),
        cmocka_unit_test(test_relax_permutation),
        cmocka_unit_test(test_bad_args),
        cmocka_unit_test(test_bilateral_planar),
        cmocka_unit_test(test_bilateral_crease),
        cmocka_unit_test(test_bilateral_degenerate),
        cmocka_unit_test(test_sphere_vs_uniform),
        cmocka_unit_test(test_frames_grid),
        cmocka_unit_test(test_loop_tables),
        cmocka_unit_test(test_frames_sphere),
        cmocka_unit_test(test_frames_permutation),
        cmocka_unit_test(test_frames_fallbacks),
        cmocka_unit_test(test_subsets),
        cmocka_unit_test(test_large_sphere),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
