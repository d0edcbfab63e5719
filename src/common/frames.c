/* Local frames: the stencil (connectivity only) and the per-geometry frame computation;
 * frames.h states the definitions, fallbacks and thresholds. */
#include "common/frames.h"
#include "common/shape.h"
#include "common/vec3.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

#define NONE UINT32_MAX

static const double HALF_PI = 1.57079632679489661923132169163975144;

/* sin x and cos x for 0 <= x <= pi/4 by their Taylor polynomials through x^17 / x^18 (the
 * first left-out terms are below 1e-19, far under half an ulp), Horner in a fixed order. The
 * coefficients are constant expressions, folded with correct rounding. Only + and *: the
 * same bits on every IEEE 754 platform, unlike the C library's sin / cos. */
static double sin_poly(double x)
{
    double z = x * x;
    double p = -1.0 / 355687428096000.0;                 /* -1/17! */
    p = p * z + 1.0 / 1307674368000.0;                   /* 1/15! */
    p = p * z - 1.0 / 6227020800.0;                      /* -1/13! */
    p = p * z + 1.0 / 39916800.0;                        /* 1/11! */
    p = p * z - 1.0 / 362880.0;                          /* -1/9! */
    p = p * z + 1.0 / 5040.0;                            /* 1/7! */
    p = p * z - 1.0 / 120.0;                             /* ... */
    p = p * z + 1.0 / 6.0;
    p = p * z;
    return x - x * p; /* x (1 - z/6 + ...) = x - x (z/6 - ...) */
}

static double cos_poly(double x)
{
    double z = x * x;
    double p = 1.0 / 6402373705728000.0;                 /* 1/18! */
    p = p * z - 1.0 / 20922789888000.0;                  /* -1/16! */
    p = p * z + 1.0 / 87178291200.0;                     /* 1/14! */
    p = p * z - 1.0 / 479001600.0;                       /* -1/12! */
    p = p * z + 1.0 / 3628800.0;                         /* 1/10! */
    p = p * z - 1.0 / 40320.0;                           /* -1/8! */
    p = p * z + 1.0 / 720.0;
    p = p * z - 1.0 / 24.0;
    p = p * z + 0.5;
    return 1.0 - z * p;
}

/* cos and sin of 2 pi j / n (0 <= j < n): the quadrant and the octant are found on the
 * integer fraction, so x = (pi/2) r / n <= pi/4 is the only rounded argument, and the
 * multiples of a quarter turn come out exact (0, +-1; never -0). */
static void turn_sincos(uint32_t j, uint32_t n, double *c, double *s)
{
    uint64_t a4 = 4 * (uint64_t)j;
    uint64_t q = a4 / n, r = a4 - q * n; /* angle = q quarter turns + (pi/2) r / n */
    double cp, sp;
    if (2 * r <= n) {
        double x = HALF_PI * (double)r / (double)n;
        cp = cos_poly(x);
        sp = sin_poly(x);
    } else {
        double x = HALF_PI * (double)(n - r) / (double)n;
        cp = sin_poly(x);
        sp = cos_poly(x);
    }
    switch (q & 3) {
    case 0: *c = cp; *s = sp; break;
    case 1: *c = -sp; *s = cp; break;
    case 2: *c = -cp; *s = -sp; break;
    default: *c = sp; *s = -cp; break;
    }
    *c += 0.0; /* -0 -> +0 */
    *s += 0.0;
}

void rpl_frame_stencil_free(rpl_frame_stencil *s)
{
    if (!s)
        return;
    rpl_mem *m = s->mem;
    rpl_free(m, s->start);
    rpl_free(m, s->ring);
    rpl_free(m, s->tw);
    rpl_free(m, s->tw2);
    rpl_free(m, s->twoff);
    rpl_free(m, s->tri_start);
    rpl_free(m, s->tri_ab);
    rpl_free(m, s->flags);
    rpl_free(m, s->vert);
    rpl_free(m, s->order);
    rpl_free(m, s->boff);
    memset(s, 0, sizeof *s);
}

int rpl_frame_stencil_set_stride(rpl_frame_stencil *s, uint32_t stride)
{
    if (stride != 3 && stride != 4)
        return RPL_ERR_INVALID_ARG;
    uint32_t *boff = NULL;
    if (stride == 4) {
        size_t n = 0;
        for (uint32_t b = 0; b < s->nbatch + s->ntail; b++) {
            const uint32_t e = b < s->nbatch ? s->order[4 * (size_t)b] : s->tail[4 * (b - s->nbatch)];
            n += 4 * (size_t)(s->start[e + 1] - s->start[e] + 1);
        }
        boff = rpl_alloc(s->mem, sizeof(uint32_t) * (n ? n : 1));
        if (!boff)
            return RPL_ERR_NOMEM;
        size_t at = 0;
        uint32_t any = 0; /* every vertex or-ed: one above UINT32_MAX / 4 sets a top bit */
        for (uint32_t b = 0; b < s->nbatch + s->ntail; b++) {
            const uint32_t *e = b < s->nbatch ? s->order + 4 * (size_t)b
                                              : s->tail + 4 * (size_t)(b - s->nbatch);
            const uint32_t m = s->start[e[0] + 1] - s->start[e[0]];
            /* the entries' vertices, then their rings, lane by lane (all four of length m) */
            const uint32_t *ring[4];
            for (int l = 0; l < 4; l++) {
                const uint32_t v = s->vert ? s->vert[e[l]] : e[l];
                any |= v;
                boff[at++] = 4 * v;
                ring[l] = s->ring + s->start[e[l]];
            }
            for (uint32_t i = 0; i < m; i++)
                for (int l = 0; l < 4; l++) {
                    const uint32_t v = ring[l][i];
                    any |= v;
                    boff[at++] = 4 * v;
                }
        }
        if (any > UINT32_MAX / 4) {
            rpl_free(s->mem, boff);
            return RPL_ERR_NOMEM;
        }
    }
    rpl_free(s->mem, s->boff);
    s->boff = boff;
    s->stride = stride;
    return RPL_OK;
}

/* Loop tangent coefficients of one vertex with m ring entries (see frames.h). */
static void loop_coefficients(uint8_t kind, uint32_t m, double *tw, double *tw2)
{
    for (uint32_t j = 0; j < m; j++)
        tw[j] = tw2[j] = 0.0;
    if (kind == RPL_FRAME_INTERIOR) {
        for (uint32_t j = 0; j < m; j++)
            turn_sincos(j, m, &tw[j], &tw2[j]);
    } else if (kind == RPL_FRAME_BOUNDARY) {
        tw[0] = -1.0;
        tw[m - 1] = 1.0;
        /* tw2 = -t_across (pbrt-v3), as differences p_k - v. */
        if (m == 2) {
            tw2[0] = tw2[1] = -1.0;
        } else if (m == 3) {
            tw2[1] = -1.0;
        } else if (m == 4) {
            tw2[0] = 1.0;
            tw2[1] = -2.0;
            tw2[2] = -2.0;
            tw2[3] = 1.0;
        } else {
            /* theta = pi / (m - 1) = 2 pi / (2 (m - 1)) */
            uint32_t n2 = 2 * (m - 1);
            double ct, st, ck, sk;
            turn_sincos(1, n2, &ct, &st);
            tw2[0] = tw2[m - 1] = st;
            for (uint32_t k = 1; k + 1 < m; k++) {
                turn_sincos(k, n2, &ck, &sk);
                tw2[k] = (2.0 * ct - 2.0) * sk;
            }
        }
    } else if (kind == RPL_FRAME_NONMANIFOLD) {
        tw[0] = 1.0;
    }
}

/* The batches of the vector kernels (frames.h): a counting sort of the fan entries with
 * short rings by (kind, ring length), four at a time, then each class's last one to three
 * (the tail batches); the rest, in entry order, after them. Connectivity only, so it is
 * built with the stencil. */
static int build_batches(rpl_frame_stencil *s)
{
    enum { NCLASS = RPL_FRAME_BATCH_CLASSES };
    uint32_t count[NCLASS] = {0}, at[NCLASS], tat[NCLASS], fill[NCLASS];
    const uint32_t V = s->nverts;
    s->order = rpl_alloc(s->mem, sizeof(uint32_t) * (V ? V : 1));
    if (!s->order)
        return RPL_ERR_NOMEM;
#define CLASS(e) (s->flags[e] * (RPL_FRAME_BATCH_RING + 1) + (s->start[(e) + 1] - s->start[e]))
#define BATCHED(e)                                                                            \
    ((s->flags[e] == RPL_FRAME_INTERIOR || s->flags[e] == RPL_FRAME_BOUNDARY) &&             \
     s->start[(e) + 1] - s->start[e] <= RPL_FRAME_BATCH_RING)
    for (uint32_t e = 0; e < V; e++)
        if (BATCHED(e))
            count[CLASS(e)]++;
    uint32_t nb = 0, left = 0, nt = 0;
    for (int c = 0; c < NCLASS; c++) {
        at[c] = 4 * nb;
        fill[c] = 0;
        nb += count[c] / 4;
    }
    for (int c = 0; c < NCLASS; c++) {
        tat[c] = 4 * nb + left;
        left += count[c] % 4;
    }
    s->nbatch = nb;
    s->nbatched = 4 * nb + left;
    uint32_t rest = s->nbatched;
    for (uint32_t e = 0; e < V; e++) {
        if (BATCHED(e)) {
            const uint32_t c = CLASS(e), full = count[c] / 4 * 4;
            const uint32_t i = fill[c]++;
            s->order[i < full ? at[c] + i : tat[c] + (i - full)] = e;
            continue;
        }
        s->order[rest++] = e;
    }
    for (int c = 0; c < NCLASS; c++) {
        const uint32_t r = count[c] % 4;
        for (uint32_t l = 0; r && l < 4; l++)
            s->tail[4 * nt + l] = s->order[tat[c] + (l < r ? l : r - 1)];
        nt += r != 0;
    }
    s->ntail = nt;
#undef CLASS
#undef BATCHED
    return RPL_OK;
}

static int cmp_pair(const void *a, const void *b)
{
    const uint32_t *x = a, *y = b;
    if (x[0] != y[0])
        return (x[0] > y[0]) - (x[0] < y[0]);
    return (x[1] > y[1]) - (x[1] < y[1]);
}

int rpl_frame_stencil_build(rpl_frame_stencil *s, rpl_mem *mem, const rpl_topology *t,
                            const uint32_t *verts, uint32_t nsel)
{
    if (!s)
        return RPL_ERR_INVALID_ARG;
    memset(s, 0, sizeof *s);
    s->mem = mem;
    if (!t)
        return RPL_ERR_INVALID_ARG;
    /* entry e is vertex VERT(e) */
#define VERT(e) (verts ? verts[e] : (e))
    const uint32_t V = verts ? nsel : t->nverts;
    s->stride = 3;
    size_t R = 0;
    for (uint32_t e = 0; e < V; e++) {
        uint32_t v = VERT(e);
        if (v >= t->nverts)
            return RPL_ERR_INVALID_ARG;
        R += t->ring_start[v + 1] - t->ring_start[v];
    }
    if (R > UINT32_MAX)
        return RPL_ERR_NOMEM;
    uint32_t *first = NULL;
    s->nverts = V;
    s->start = rpl_alloc(mem, sizeof(uint32_t) * ((size_t)V + 1));
    s->ring = rpl_alloc(mem, sizeof(uint32_t) * (R ? R : 1));
    s->twoff = rpl_alloc(mem, sizeof(uint32_t) * (V ? V : 1));
    s->tri_start = rpl_alloc(mem, sizeof(uint32_t) * ((size_t)V + 1));
    s->flags = rpl_alloc(mem, V ? V : 1);
    if (verts) {
        s->vert = rpl_alloc(mem, sizeof(uint32_t) * (V ? V : 1));
        if (s->vert)
            memcpy(s->vert, verts, sizeof(uint32_t) * V);
    }
    if (!s->start || !s->ring || !s->twoff || !s->tri_start || !s->flags ||
        (verts && !s->vert))
        goto nomem;

    /* Kinds and triangle counts: a manifold fan has one triangle per consecutive ring pair
     * (n interior, m - 1 boundary); a non-manifold vertex lists its vt triangles. */
    size_t ntri = 0;
    uint32_t maxm = 0, at = 0;
    for (uint32_t e = 0; e < V; e++) {
        uint32_t v = VERT(e);
        uint32_t m = t->ring_start[v + 1] - t->ring_start[v];
        uint8_t f = t->vflags[v];
        uint8_t kind = m == 0                      ? RPL_FRAME_ISOLATED
                       : (f & RPL_VF_NONMANIFOLD) ? RPL_FRAME_NONMANIFOLD
                       : (f & RPL_VF_BOUNDARY)    ? RPL_FRAME_BOUNDARY
                                                   : RPL_FRAME_INTERIOR;
        s->flags[e] = kind;
        s->tri_start[e] = (uint32_t)ntri;
        /* manifold fans' triangles are their ring's consecutive pairs: not stored */
        ntri += kind == RPL_FRAME_NONMANIFOLD ? t->vt_start[v + 1] - t->vt_start[v] : 0;
        s->start[e] = at;
        at += m;
        if (m > maxm)
            maxm = m;
    }
    s->start[V] = at;
    s->tri_start[V] = (uint32_t)ntri; /* <= 3 T < 2^32 */
    s->tri_ab = rpl_alloc(mem, sizeof(uint32_t) * 2 * (ntri ? ntri : 1));
    if (!s->tri_ab)
        goto nomem;

    /* The Loop coefficients depend only on (kind, ring length): one table row per pair that
     * occurs (first[kind][m] is its offset), shared by every entry with that pair. */
    first = rpl_alloc(mem, sizeof(uint32_t) * 4 * ((size_t)maxm + 1));
    if (!first)
        goto nomem;
    memset(first, 0xFF, sizeof(uint32_t) * 4 * ((size_t)maxm + 1));
    size_t ntw = 0;
    for (uint32_t e = 0; e < V; e++) {
        uint32_t m = s->start[e + 1] - s->start[e];
        uint32_t *f = &first[s->flags[e] * ((size_t)maxm + 1) + m];
        if (*f == NONE) {
            *f = (uint32_t)ntw; /* <= R */
            ntw += m;
        }
        s->twoff[e] = *f;
    }
    s->ntw = (uint32_t)ntw;
    s->tw = rpl_alloc(mem, sizeof(double) * (ntw ? ntw : 1));
    s->tw2 = rpl_alloc(mem, sizeof(double) * (ntw ? ntw : 1));
    if (!s->tw || !s->tw2)
        goto nomem;
    for (uint8_t kind = 0; kind < 4; kind++)
        for (uint32_t m = 0; m <= maxm; m++) {
            uint32_t o = first[kind * ((size_t)maxm + 1) + m];
            if (o != NONE)
                loop_coefficients(kind, m, s->tw + o, s->tw2 + o);
        }

    for (uint32_t e = 0; e < V; e++) {
        uint32_t m, a = s->start[e], v = VERT(e);
        const uint32_t *p = rpl_topology_ring(t, v, &m);
        if (m)
            memcpy(s->ring + a, p, sizeof(uint32_t) * m);
        uint8_t kind = s->flags[e];
        uint32_t *ab = s->tri_ab + 2 * (size_t)s->tri_start[e];
        uint32_t nt = s->tri_start[e + 1] - s->tri_start[e];
        if (kind == RPL_FRAME_NONMANIFOLD) {
            for (uint32_t j = 0; j < nt; j++) {
                const uint32_t *tr = t->tris + 3 * (size_t)t->vt[t->vt_start[v] + j];
                unsigned c = tr[0] == v ? 0 : tr[1] == v ? 1 : 2;
                ab[2 * j] = tr[(c + 1) % 3];
                ab[2 * j + 1] = tr[(c + 2) % 3];
            }
            /* Canonical summation order: independent of the triangle list's order. */
            qsort(ab, nt, 2 * sizeof(uint32_t), cmp_pair);
        }
    }
#undef VERT
    rpl_free(mem, first);
    first = NULL;
    if (build_batches(s) < 0)
        goto nomem;
    return RPL_OK;

nomem:
    rpl_free(mem, first);
    rpl_frame_stencil_free(s);
    return RPL_ERR_NOMEM;
}

/* d - (d . n) n */
static inline void project_off(const double d[3], const double n[3], double out[3])
{
    double k = dot3(d, n);
    out[0] = d[0] - k * n[0];
    out[1] = d[1] - k * n[1];
    out[2] = d[2] - k * n[2];
}

static inline void scale_to_unit(double d[3], double len2)
{
    double len = sqrt(len2);
    d[0] /= len;
    d[1] /= len;
    d[2] /= len;
}

/* Rings up to this long keep their differences p_j - v on the stack (the fast path). */
enum { RING_STACK = 32 };

/* t2 = sum_j tw2_j (p_j - v): only the normal fallback needs it, so it is not accumulated
 * with t1 (the same products in the same order: the same bits as summing them together). */
static void loop_t2(const rpl_frame_stencil *s, const double *xyz, uint32_t e, const double *x,
                    double t2[3])
{
    double d[3];
    const double *tw2 = rpl_frame_tw2(s, e) - s->start[e];
    t2[0] = t2[1] = t2[2] = 0.0;
    for (uint32_t i = s->start[e]; i < s->start[e + 1]; i++) {
        sub3(xyz + (size_t)s->stride * s->ring[i], x, d);
        for (int c = 0; c < 3; c++)
            t2[c] += tw2[i] * d[c];
    }
}

/* The frame of entry ei for positions of `stride` doubles per vertex (a constant in each
 * caller below, so the address arithmetic is specialised). */
static inline void frame_one_s(const rpl_frame_stencil *s, const double *xyz, uint32_t ei,
                               double f[9], const size_t stride)
{
    const uint32_t v = s->vert ? s->vert[ei] : ei;
    uint32_t a = s->start[ei], e = s->start[ei + 1];
    double *n = f, *t = f + 3, *b = f + 6;
    if (a == e) {
        static const double ID[9] = {0, 0, 1, 1, 0, 0, 0, 1, 0};
        memcpy(f, ID, sizeof ID);
        return;
    }
    const double *x = xyz + stride * v;
    const uint8_t kind = s->flags[ei];
    const int fan = kind == RPL_FRAME_INTERIOR || kind == RPL_FRAME_BOUNDARY;
    /* a manifold fan's triangles are (v, p_j, p_{j+1 mod m}), j < nt (the ring invariant) */
    const uint32_t m = e - a, nt = kind == RPL_FRAME_INTERIOR   ? m
                                   : kind == RPL_FRAME_BOUNDARY ? m - 1
                                   : s->tri_start[ei + 1] - s->tri_start[ei];
    double l2 = 0.0, t1[3] = {0, 0, 0}, d[3];
    /* Normal: the sum of the triangles' (a - v) x (b - v). */
    double N[3] = {0, 0, 0}, da[3], db[3], c3[3];
    if (m <= RING_STACK && fan) {
        /* A manifold fan's triangles are (v, p_j, p_{j+1 mod m}), j < nt (the stencil's
         * invariant): their differences are the ring's, computed once. */
        double dd[3 * RING_STACK];
        const uint32_t *ring = s->ring + a;
        const double *tw = rpl_frame_tw(s, ei);
        for (uint32_t i = 0; i < m; i++) {
            double *di = dd + 3 * i;
            sub3(xyz + stride * ring[i], x, di);
            l2 += dot3(di, di);
            t1[0] += tw[i] * di[0];
            t1[1] += tw[i] * di[1];
            t1[2] += tw[i] * di[2];
        }
        for (uint32_t j = 0; j < nt; j++) {
            cross3(dd + 3 * j, dd + 3 * (j + 1 < m ? j + 1 : 0), c3);
            N[0] += c3[0];
            N[1] += c3[1];
            N[2] += c3[2];
        }
    } else {
        const double *tw = rpl_frame_tw(s, ei) - a;
        for (uint32_t i = a; i < e; i++) {
            sub3(xyz + stride * s->ring[i], x, d);
            l2 += dot3(d, d);
            for (int c = 0; c < 3; c++)
                t1[c] += tw[i] * d[c];
        }
        const uint32_t *ab = s->tri_ab + 2 * (size_t)s->tri_start[ei];
        for (uint32_t i = 0; i < nt; i++) {
            uint32_t ta = fan ? s->ring[a + i] : ab[2 * i];
            uint32_t tb = fan ? s->ring[a + (i + 1 < m ? i + 1 : 0)] : ab[2 * i + 1];
            sub3(xyz + stride * ta, x, da);
            sub3(xyz + stride * tb, x, db);
            cross3(da, db, c3);
            N[0] += c3[0];
            N[1] += c3[1];
            N[2] += c3[2];
        }
    }
    l2 /= (double)m;

    double en = RPL_FRAME_EPS_NORMAL * l2, nn = dot3(N, N);
    if (!(nn > en * en)) {
        double t2[3];
        loop_t2(s, xyz, ei, x, t2);
        cross3(t1, t2, N); /* the Loop normal */
        nn = dot3(N, N);
        if (!(nn > en * en)) {
            N[0] = 0.0;
            N[1] = 0.0;
            N[2] = 1.0;
            nn = 1.0;
        }
    }
    memcpy(n, N, sizeof N);
    scale_to_unit(n, nn);

    /* Tangent: t1, else the first neighbour, projected off n; else the least aligned axis. */
    double et = RPL_FRAME_EPS_TANGENT * RPL_FRAME_EPS_TANGENT * l2, tt;
    project_off(t1, n, t);
    tt = dot3(t, t);
    if (!(tt > et)) {
        sub3(xyz + stride * s->ring[a], x, d);
        project_off(d, n, t);
        tt = dot3(t, t);
        if (!(tt > et)) {
            int k = 0;
            if (fabs(n[1]) < fabs(n[k]))
                k = 1;
            if (fabs(n[2]) < fabs(n[k]))
                k = 2;
            double ax[3] = {0, 0, 0};
            ax[k] = 1.0;
            project_off(ax, n, t);
            tt = dot3(t, t); /* >= 2/3 */
        }
    }
    scale_to_unit(t, tt);
    /* Gram-Schmidt twice: after one projection of a vector nearly parallel to n, t.n can be
     * far above rounding; the second brings it to ~1e-16. */
    project_off(t, n, d);
    memcpy(t, d, sizeof d);
    scale_to_unit(t, dot3(t, t));
    cross3(n, t, b);
}

static void frame_one(const rpl_frame_stencil *s, const double *xyz, uint32_t e, double f[9])
{
    if (s->stride == 4)
        frame_one_s(s, xyz, e, f, 4);
    else
        frame_one_s(s, xyz, e, f, 3);
}

void rpl_frame_of(const rpl_frame_stencil *s, const double *xyz, uint32_t e, double frame[9])
{
    frame_one(s, xyz, e, frame);
}

void rpl_frames_compute(const rpl_frame_stencil *s, const double *xyz, double *frames)
{
    for (uint32_t v = 0; v < s->nverts; v++)
        frame_one(s, xyz, v, frames + 9 * (size_t)v);
}

void rpl_frames_chunk(const rpl_frame_stencil *s, const double *xyz, uint32_t from,
                      uint32_t count, const uint32_t **off, double *frames)
{
    (void)off; /* the vector kernels' */
    for (uint32_t j = 0; j < count; j++)
        frame_one(s, xyz, s->order[from + j], frames + 9 * (size_t)j);
}

void rpl_frames_details(const rpl_frame_stencil *s, const double *xyz, const int32_t *q,
                        double sn, double st, const double *scale, int tangent, double *g)
{
    const size_t stride = s->stride;
    for (uint32_t e = 0; e < s->nverts; e++) {
        const int32_t *qe = q + 3 * (size_t)e;
        double en, et;
        rpl_shape_steps_at(sn, st, scale, e, tangent, &en, &et);
        double f[9], d[3] = {(double)qe[0] * en, (double)qe[1] * et, (double)qe[2] * et};
        double *ge = g + stride * e;
        frame_one(s, xyz, e, f);
        rpl_frame_local_to_global(f, d, ge);
        if (stride == 4)
            ge[3] = 0.0;
    }
}
