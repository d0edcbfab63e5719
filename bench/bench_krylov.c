/* Open-loop comparison of iterations for σ's interpolation system: how close each comes to
 * the Gauss-Seidel sweeps' fixed point, and to the true positions, for a given cost.
 *
 * usage: bench_krylov [--every K] [--ref N] [--only LIST] ANIM
 *   --every  every K-th frame is measured (default 20)
 *   --ref    Gauss-Seidel sweeps of step 1.3 that the library's σ runs to be compared with
 *            the fixed point (default 600; printed once, as a check of the sweeps' limit)
 *   --only   a comma-separated list of families to run (gs, sgs, jcheb, scheb, cg, pcg, tl,
 *            defl, fixed; default all; the library's 9 x 1.3, every ratio's base, always
 *            runs)
 *
 * The system. On level k-1 of σ(M_k) the odd vertices i solve x_i = sum_j w_ij x_j (the
 * interp rows, common/relax.h), the even ones fixed: with W the odd-odd part of the rows and
 * b_i = sum_{j even} w_ij x_j, A x = b with A = I - W. Where the rows are the GSS99 /
 * bilateral ones, w_ij = -H_ij / H_ii with H = sum_e phi_e c_e c_e^T symmetric positive
 * semi-definite, so D A (D = diag(H_ii)) is symmetric: A is symmetrisable, with real
 * eigenvalues, and Chebyshev and CG apply. The program finds such a D from the rows alone (d_j
 * = d_i w_ij / w_ji along a spanning forest of the odd-odd graph) and reports how far every
 * entry is from d_i w_ij = d_j w_ji (boundary rows, uniform fallback rows and the bilateral
 * weights' rounding are what can break it: it counts the asymmetric entries with no row
 * without a negative weight, i.e. neither a boundary nor a fallback row, at either end).
 * The fixed point itself is solved per frame and level to rounding (reference(): Chebyshev-
 * SSOR with the measured bound, then symmetric sweeps; its largest residual is printed).
 * Where the distance left after 9 sweeps sits is printed on gs 9's line: the share of its
 * square on boundary rows, on the worst 1 % and 10 % of the odd vertex-frames, and on the
 * rows that hold no even vertex.
 *
 * The candidates (all start from the codec's start, even-mean; costs in Gauss-Seidel sweep
 * equivalents of level 0: one sweep is nnz(W) multiply-adds plus one blend per unknown, a
 * vector operation one multiply-add per unknown; all per coordinate):
 *   gs     n sweeps of step 1.3, increasing index (the codec's σ; checked against the
 *          library's own at 9)
 *   sgs    n symmetric sweeps (forward then backward) of step w
 *   jcheb  Chebyshev iteration on Jacobi, n matrix-vector products, bounds [a, b]: b from a
 *          power iteration on A (x 1.05), a = b * ratio
 *   scheb  Chebyshev acceleration of SSOR(w) (one symmetric sweep per iteration: 2 sweeps),
 *          bounds [a, 1] of the eigenvalues of M^-1 A (in (0, 1] for a symmetric system),
 *          a = ratio
 *   cg     conjugate gradients in the D inner product (Jacobi-preconditioned CG on H), one
 *          product per iteration, each coordinate its own coefficients: not linear in the
 *          data (reference)
 *   pcg    the same preconditioned by SSOR(1.3) (2 sweeps per iteration; reference)
 *   tl     two-level: nu forward sweeps of 1.3, a coarse correction on aggregates (the odd
 *          vertices of one cluster, level k-1+depth, piecewise constant or smoothed once by
 *          Jacobi) solved exactly (dense LU factors, Galerkin A_c = P^T D A P: its cost is
 *          not counted, the coarse size is printed), nu backward sweeps of 1.3
 *   fixed  the fixed point itself (what any of them converges to)
 *   defl   the same correction on the m slowest error modes of the sweeps (found per level
 *          by sweeping random vectors, a per-block set-up cost not counted), between n1
 *          and n2 forward sweeps of 1.3; its restriction and prolongation (2 m multiply-adds
 *          per unknown) are counted
 * All of gs, sgs, jcheb, scheb, tl and defl are fixed linear maps of the coarser positions.
 * docs/results.md "Fewer passes to the same fixed point" has the table bench/krylov_table.py
 * makes of the outputs.
 *
 * Output, per candidate: its name, its cost, then the RMS over every odd vertex of every level
 * and measured frame, relative to the frame-0 bounding-box diagonal: the distance to the fixed
 * point (all levels), the same on level 0 only, the prediction error (all levels), the
 * prediction error on level 0. The codec's σ otherwise (bilateral rows from frame 0,
 * even-mean start, the default decimation on frame 0). Measurement only: no decoded bit
 * depends on this program. Exit status 1 also when its premises fail: its own 9 sweeps differ
 * from the library's σ (with gs run), or a fixed point's residual exceeds 1e-10. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/io.h>

#include "common/pyramid.h"
#include "encode/decimate.h"

#define NONE UINT32_MAX

/* One level's system over its odd vertices (local indices 0 .. n). */
typedef struct sys {
    uint32_t n, nv;    /* unknowns; level vertices */
    const uint32_t *odd;
    uint32_t *start;   /* n + 1: W's rows (odd-odd entries, in row order) */
    uint32_t *col;
    double *w;
    uint32_t *bstart;  /* n + 1: the even entries (vertex indices) */
    uint32_t *bcol;
    double *bw;
    uint8_t *empty;    /* n: the row is empty (the vertex never moves) */
    uint32_t *dist;    /* n: row steps to an even vertex (1: the row holds one) */
    double *d;         /* n: the symmetrising weights */
    /* the two-level correction */
    uint32_t nagg;
    uint32_t *pstart;  /* n + 1: P's rows */
    uint32_t *pcol;
    double *pw;
    double *lu;        /* nagg x nagg: A_c's LU factors */
    uint32_t *piv;
    double lmax;       /* largest eigenvalue of A (power iteration) */
    double lmin_s1;    /* smallest eigenvalue of M^-1 A for SSOR(1.0) (shifted power iteration) */
    int nref;          /* Chebyshev-SSOR(1.0) iterations of the reference solve */
    uint32_t nasym;    /* odd-odd entries with d_i w_ij != d_j w_ji beyond 1e-9 relative */
    uint32_t nasym_flap; /* those between two rows that each have a negative weight */
} sys;

static void *xcalloc(size_t n, size_t s)
{
    void *p = calloc(n ? n : 1, s);
    if (!p) {
        fprintf(stderr, "bench_krylov: out of memory\n");
        exit(1);
    }
    return p;
}

/* ---- the operators (3 doubles per unknown) ---- */

/* y = b + W x (the Jacobi image; an empty row's image is its b). b NULL: 0. */
static void jacobi(const sys *s, const double *b, const double *x, double *y)
{
    for (uint32_t i = 0; i < s->n; i++) {
        double s0 = b ? b[3 * i] : 0, s1 = b ? b[3 * i + 1] : 0, s2 = b ? b[3 * i + 2] : 0;
        for (uint32_t e = s->start[i]; e < s->start[i + 1]; e++) {
            const double *p = x + 3 * (size_t)s->col[e];
            s0 += s->w[e] * p[0];
            s1 += s->w[e] * p[1];
            s2 += s->w[e] * p[2];
        }
        y[3 * i] = s0;
        y[3 * i + 1] = s1;
        y[3 * i + 2] = s2;
    }
}

/* One Gauss-Seidel sweep of step om, forward (dir 1) or backward (dir -1). */
static void gs(const sys *s, const double *b, double *x, double om, int dir)
{
    for (uint32_t t = 0; t < s->n; t++) {
        uint32_t i = dir > 0 ? t : s->n - 1 - t;
        if (s->empty[i]) {
            for (int c = 0; c < 3; c++)
                x[3 * i + c] = b ? b[3 * i + c] : 0;
            continue;
        }
        double s0 = b ? b[3 * i] : 0, s1 = b ? b[3 * i + 1] : 0, s2 = b ? b[3 * i + 2] : 0;
        for (uint32_t e = s->start[i]; e < s->start[i + 1]; e++) {
            const double *p = x + 3 * (size_t)s->col[e];
            s0 += s->w[e] * p[0];
            s1 += s->w[e] * p[1];
            s2 += s->w[e] * p[2];
        }
        double *y = x + 3 * (size_t)i;
        y[0] = (1 - om) * y[0] + om * s0;
        y[1] = (1 - om) * y[1] + om * s1;
        y[2] = (1 - om) * y[2] + om * s2;
    }
}

/* The preconditioned residual z = M^-1 (b - A x) of the splitting kind: 0 Jacobi (z = b + W x
 * - x), 1 SSOR(om) (one forward and one backward sweep from x, minus x). tmp: 3n. */
static void precond_res(const sys *s, int kind, double om, const double *b, const double *x,
                        double *z)
{
    size_t m = 3 * (size_t)s->n;
    if (kind == 0) {
        jacobi(s, b, x, z);
    } else {
        memcpy(z, x, sizeof(double) * m);
        gs(s, b, z, om, 1);
        gs(s, b, z, om, -1);
    }
    for (size_t i = 0; i < m; i++)
        z[i] -= x[i];
}

/* The homogeneous operator B x = M^-1 A x (precond_res with b = 0, negated). */
static void apply_b(const sys *s, int kind, double om, const double *x, double *y)
{
    precond_res(s, kind, om, NULL, x, y);
    for (size_t i = 0; i < 3 * (size_t)s->n; i++)
        y[i] = -y[i];
}

/* D inner product of 3-vectors, per coordinate c (c = 3: all). */
static double dot(const sys *s, const double *x, const double *y, int c)
{
    double r = 0;
    for (uint32_t i = 0; i < s->n; i++)
        for (int k = 0; k < 3; k++)
            if (c == 3 || c == k)
                r += s->d[i] * x[3 * i + k] * y[3 * i + k];
    return r;
}

/* A fixed pseudo-random sequence, uniform in [-0.5, 0.5). */
static double rnd(uint64_t *st)
{
    *st = *st * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*st >> 11) / 9007199254740992.0 - 0.5;
}

/* The eigenvalue of B - shift I of largest magnitude, by power iteration (its iterations)
 * with the D Rayleigh quotient (B is self-adjoint in the D inner product where the system is
 * symmetric). shift 0 gives B's largest eigenvalue, shift >= it gives its smallest minus
 * shift. */
static double power(const sys *s, int kind, double om, double shift, int its)
{
    size_t m = 3 * (size_t)s->n;
    double *x = xcalloc(m, sizeof(double)), *y = xcalloc(m, sizeof(double));
    uint64_t st = 12345;
    for (size_t i = 0; i < m; i++)
        x[i] = s->empty[i / 3] ? 0 : rnd(&st);
    double lam = 0;
    for (int it = 0; it < its; it++) {
        apply_b(s, kind, om, x, y);
        for (size_t i = 0; i < m; i++)
            y[i] -= shift * x[i];
        double xx = dot(s, x, x, 3), xy = dot(s, x, y, 3), yy = dot(s, y, y, 3);
        lam = xx > 0 ? xy / xx : 0;
        double nrm = sqrt(yy);
        if (!(nrm > 0))
            break;
        for (size_t i = 0; i < m; i++)
            x[i] = y[i] / nrm;
    }
    free(x);
    free(y);
    return lam;
}

/* ---- the candidates; each leaves its result in x (which holds the start) ---- */

/* Chebyshev iteration (Saad, Iterative Methods, Alg. 12.1) on M^-1 A x = M^-1 b with the
 * eigenvalue bounds [a, bb]: n applications of the splitting, fixed coefficients. */
static void chebyshev(const sys *s, int kind, double om, const double *b, double *x, int n,
                      double a, double bb)
{
    size_t m = 3 * (size_t)s->n;
    double *r = xcalloc(m, sizeof(double)), *dd = xcalloc(m, sizeof(double));
    const double theta = (bb + a) / 2, delta = (bb - a) / 2, sigma = theta / delta;
    double rho = 1 / sigma;
    precond_res(s, kind, om, b, x, r);
    for (size_t i = 0; i < m; i++)
        dd[i] = r[i] / theta;
    for (int k = 0; k < n; k++) {
        for (size_t i = 0; i < m; i++)
            x[i] += dd[i];
        if (k + 1 == n)
            break;
        precond_res(s, kind, om, b, x, r);
        double rho1 = 1 / (2 * sigma - rho);
        for (size_t i = 0; i < m; i++)
            dd[i] = rho1 * rho * dd[i] + 2 * rho1 / delta * r[i];
        rho = rho1;
    }
    free(r);
    free(dd);
}

/* Preconditioned CG in the D inner product, per coordinate, n iterations (kind: 0 Jacobi, 1
 * SSOR(1.3)). Not linear in b: the coefficients are the data's. */
static void cg(const sys *s, int kind, const double *b, double *x, int n)
{
    size_t m = 3 * (size_t)s->n;
    double *r = xcalloc(m, sizeof(double)), *z = xcalloc(m, sizeof(double));
    double *p = xcalloc(m, sizeof(double)), *q = xcalloc(m, sizeof(double));
    double *t = xcalloc(m, sizeof(double));
    /* r = b - A x = (b + W x) - x; z = M^-1 r */
    jacobi(s, b, x, r);
    for (size_t i = 0; i < m; i++)
        r[i] -= x[i];
    double rz[3];
    for (int k = 0; k < n; k++) {
        if (kind == 0) {
            memcpy(z, r, sizeof(double) * m);
        } else {
            memset(z, 0, sizeof(double) * m);
            gs(s, r, z, 1.3, 1);
            gs(s, r, z, 1.3, -1);
        }
        for (int c = 0; c < 3; c++) {
            double nrz = dot(s, r, z, c);
            double beta = k ? (rz[c] != 0 ? nrz / rz[c] : 0) : 0;
            for (uint32_t i = 0; i < s->n; i++)
                p[3 * i + c] = z[3 * i + c] + beta * p[3 * i + c];
            rz[c] = nrz;
        }
        /* q = A p */
        jacobi(s, NULL, p, t);
        for (size_t i = 0; i < m; i++)
            q[i] = p[i] - t[i];
        for (int c = 0; c < 3; c++) {
            double pq = dot(s, p, q, c), alpha = pq != 0 ? rz[c] / pq : 0;
            for (uint32_t i = 0; i < s->n; i++) {
                x[3 * i + c] += alpha * p[3 * i + c];
                r[3 * i + c] -= alpha * q[3 * i + c];
            }
        }
    }
    free(r);
    free(z);
    free(p);
    free(q);
    free(t);
}

/* The coarse operator A_c y = P^T D A P y (symmetric where D A is). tmp1, tmp2: 3n. */
static void coarse_apply(const sys *s, const double *y, double *out, double *t1, double *t2)
{
    for (uint32_t i = 0; i < s->n; i++) {
        double v[3] = {0, 0, 0};
        for (uint32_t e = s->pstart[i]; e < s->pstart[i + 1]; e++)
            for (int c = 0; c < 3; c++)
                v[c] += s->pw[e] * y[3 * (size_t)s->pcol[e] + c];
        memcpy(t1 + 3 * (size_t)i, v, sizeof v);
    }
    jacobi(s, NULL, t1, t2);
    for (size_t i = 0; i < 3 * (size_t)s->n; i++)
        t2[i] = s->d[i / 3] * (t1[i] - t2[i]);
    memset(out, 0, sizeof(double) * 3 * s->nagg);
    for (uint32_t i = 0; i < s->n; i++)
        for (uint32_t e = s->pstart[i]; e < s->pstart[i + 1]; e++)
            for (int c = 0; c < 3; c++)
                out[3 * (size_t)s->pcol[e] + c] += s->pw[e] * t2[3 * (size_t)i + c];
}

/* A_c = P^T D A P assembled dense (column by column) and factored in place by Gaussian
 * elimination with partial pivoting (row-major s->lu, pivots s->piv): the coarse solve is
 * then exact whether or not the system is symmetric. */
static void lu_build(sys *s)
{
    const uint32_t nc = s->nagg;
    size_t m = 3 * (size_t)s->n, mc = 3 * (size_t)nc;
    free(s->lu);
    free(s->piv);
    s->lu = xcalloc((size_t)nc * nc, sizeof(double));
    s->piv = xcalloc(nc, sizeof(uint32_t));
    double *y = xcalloc(mc, sizeof(double)), *out = xcalloc(mc, sizeof(double));
    double *t1 = xcalloc(m, sizeof(double)), *t2 = xcalloc(m, sizeof(double));
    for (uint32_t j = 0; j < nc; j++) {
        y[3 * (size_t)j] = 1;
        coarse_apply(s, y, out, t1, t2);
        y[3 * (size_t)j] = 0;
        for (uint32_t i = 0; i < nc; i++)
            s->lu[(size_t)i * nc + j] = out[3 * (size_t)i];
    }
    double *L = s->lu;
    for (uint32_t k = 0; k < nc; k++) {
        uint32_t pr = k;
        for (uint32_t i = k + 1; i < nc; i++)
            if (fabs(L[(size_t)i * nc + k]) > fabs(L[(size_t)pr * nc + k]))
                pr = i;
        s->piv[k] = pr;
        if (pr != k)
            for (uint32_t j = 0; j < nc; j++) {
                double t = L[(size_t)k * nc + j];
                L[(size_t)k * nc + j] = L[(size_t)pr * nc + j];
                L[(size_t)pr * nc + j] = t;
            }
        double pv = L[(size_t)k * nc + k];
        if (pv == 0)
            continue;
        for (uint32_t i = k + 1; i < nc; i++) {
            double f = L[(size_t)i * nc + k] / pv;
            L[(size_t)i * nc + k] = f;
            if (f != 0)
                for (uint32_t j = k + 1; j < nc; j++)
                    L[(size_t)i * nc + j] -= f * L[(size_t)k * nc + j];
        }
    }
    free(y);
    free(out);
    free(t1);
    free(t2);
}

/* e = A_c^-1 rc (3 right-hand sides) from the factors; rc is overwritten. */
static void lu_solve(const sys *s, double *rc, double *e)
{
    const uint32_t nc = s->nagg;
    const double *L = s->lu;
    for (uint32_t k = 0; k < nc; k++)
        if (s->piv[k] != k)
            for (int c = 0; c < 3; c++) {
                double t = rc[3 * (size_t)k + c];
                rc[3 * (size_t)k + c] = rc[3 * (size_t)s->piv[k] + c];
                rc[3 * (size_t)s->piv[k] + c] = t;
            }
    for (uint32_t i = 0; i < nc; i++)
        for (uint32_t j = 0; j < i; j++)
            for (int c = 0; c < 3; c++)
                rc[3 * (size_t)i + c] -= L[(size_t)i * nc + j] * rc[3 * (size_t)j + c];
    for (uint32_t i = nc; i-- > 0;) {
        double pv = L[(size_t)i * nc + i];
        for (int c = 0; c < 3; c++) {
            double v = rc[3 * (size_t)i + c];
            for (uint32_t j = i + 1; j < nc; j++)
                v -= L[(size_t)i * nc + j] * e[3 * (size_t)j + c];
            e[3 * (size_t)i + c] = pv != 0 ? v / pv : 0;
        }
    }
}

/* Two-level cycle: nu forward sweeps, the exact coarse correction, nu2 sweeps in direction
 * post_dir. */
static void twolevel(const sys *s, const double *b, double *x, int nu, int nu2, int post_dir)
{
    size_t m = 3 * (size_t)s->n, mc = 3 * (size_t)s->nagg;
    for (int i = 0; i < nu; i++)
        gs(s, b, x, 1.3, 1);
    double *r = xcalloc(m, sizeof(double));
    double *rc = xcalloc(mc, sizeof(double)), *e = xcalloc(mc, sizeof(double));
    if (!s->nagg)
        goto post; /* depth 0: the same sweeps without the correction */
    jacobi(s, b, x, r);
    for (size_t i = 0; i < m; i++)
        r[i] = s->d[i / 3] * (r[i] - x[i]);
    for (uint32_t i = 0; i < s->n; i++)
        for (uint32_t k = s->pstart[i]; k < s->pstart[i + 1]; k++)
            for (int c = 0; c < 3; c++)
                rc[3 * (size_t)s->pcol[k] + c] += s->pw[k] * r[3 * (size_t)i + c];
    /* the coarse system, solved exactly by its LU factors */
    lu_solve(s, rc, e);
    for (uint32_t i = 0; i < s->n; i++)
        for (uint32_t k = s->pstart[i]; k < s->pstart[i + 1]; k++)
            for (int c = 0; c < 3; c++)
                x[3 * (size_t)i + c] += s->pw[k] * e[3 * (size_t)s->pcol[k] + c];
post:
    for (int i = 0; i < nu2; i++)
        gs(s, b, x, 1.3, post_dir);
    free(r);
    free(rc);
    free(e);
}

/* The relative residual |b - A x| / |b| (D norm, all coordinates). */
static double rel_residual(const sys *s, const double *b, const double *x)
{
    size_t m = 3 * (size_t)s->n;
    double *r = xcalloc(m, sizeof(double));
    jacobi(s, b, x, r);
    for (size_t i = 0; i < m; i++)
        r[i] -= x[i];
    double rr = dot(s, r, r, 3), bb = dot(s, b, b, 3);
    free(r);
    return bb > 0 ? sqrt(rr / bb) : sqrt(rr);
}

/* The fixed point itself, to rounding: Chebyshev-SSOR(1.0) with the bounds [lmin_s1 / 2, 1]
 * for s->nref iterations (enough for 1e-13 at the bounds' rate), then 20 symmetric sweeps
 * (the system is not exactly symmetric where boundary rows are: the sweeps converge
 * regardless). */
static void reference(const sys *s, const double *b, double *x)
{
    chebyshev(s, 1, 1.0, b, x, s->nref, s->lmin_s1 / 2, 1.0);
    for (int i = 0; i < 20; i++) {
        gs(s, b, x, 1.0, 1);
        gs(s, b, x, 1.0, -1);
    }
}

/* ---- building a level's system ---- */

/* Row i has no negative weight: a boundary row or a uniform fallback row (common/relax.h);
 * the flap rows' 2-ring weights are negative. */
static int positive_row(const sys *s, uint32_t i)
{
    for (uint32_t e = s->start[i]; e < s->start[i + 1]; e++)
        if (s->w[e] < 0)
            return 0;
    for (uint32_t e = s->bstart[i]; e < s->bstart[i + 1]; e++)
        if (s->bw[e] < 0)
            return 0;
    return 1;
}

/* The symmetrising weights: d = 1 at each component's first vertex, d_j = d_i w_ij / w_ji
 * along a breadth-first forest of the entries with both w_ij and w_ji nonzero. Returns the
 * largest relative asymmetry |d_i w_ij - d_j w_ji| / max(|d_i w_ij|, |d_j w_ji|) over every
 * odd-odd entry, and the largest over the entries of rows that are not boundary-like (counted
 * by the caller). */
static double symmetrise(sys *s, double *asym_rms)
{
    const uint32_t n = s->n;
    uint32_t *queue = xcalloc(n, sizeof(uint32_t));
    uint8_t *seen = xcalloc(n, 1);
    /* the transposed entry of each entry: w_ji, found by a scan of row j */
    for (uint32_t r = 0; r < n; r++) {
        if (seen[r])
            continue;
        uint32_t head = 0, tail = 0;
        queue[tail++] = r;
        seen[r] = 1;
        s->d[r] = 1;
        while (head < tail) {
            uint32_t i = queue[head++];
            for (uint32_t e = s->start[i]; e < s->start[i + 1]; e++) {
                uint32_t j = s->col[e];
                if (seen[j] || s->w[e] == 0)
                    continue;
                double wji = 0;
                for (uint32_t f = s->start[j]; f < s->start[j + 1]; f++)
                    if (s->col[f] == i)
                        wji = s->w[f];
                if (wji == 0)
                    continue;
                s->d[j] = s->d[i] * s->w[e] / wji;
                seen[j] = 1;
                queue[tail++] = j;
            }
        }
    }
    double worst = 0, sum = 0;
    size_t cnt = 0;
    for (uint32_t i = 0; i < n; i++)
        for (uint32_t e = s->start[i]; e < s->start[i + 1]; e++) {
            uint32_t j = s->col[e];
            double wji = 0;
            for (uint32_t f = s->start[j]; f < s->start[j + 1]; f++)
                if (s->col[f] == i)
                    wji = s->w[f];
            double a = s->d[i] * s->w[e], c = s->d[j] * wji;
            double m = fabs(a) > fabs(c) ? fabs(a) : fabs(c);
            double rel = m > 0 ? fabs(a - c) / m : 0;
            worst = rel > worst ? rel : worst;
            sum += rel * rel;
            cnt++;
            s->nasym += rel > 1e-9;
            s->nasym_flap += rel > 1e-9 && !positive_row(s, i) && !positive_row(s, j);
        }
    *asym_rms = cnt ? sqrt(sum / (double)cnt) : 0;
    free(queue);
    free(seen);
    return worst;
}

/* The aggregates: odd vertices of one ancestor at level k-1+depth; the prolongation piecewise
 * constant, or smoothed once: P = (I - om A) P0 with om = 4 / (3 lmax). */
static void build_prolongation(sys *s, const rpl_hierarchy *h, uint32_t k, int depth,
                               int smooth)
{
    uint32_t top = k - 1 + (uint32_t)depth;
    if (top >= h->nlevels)
        top = h->nlevels - 1;
    const uint32_t nt = h->levels[top].nverts;
    uint32_t *map = xcalloc(nt, sizeof(uint32_t));
    for (uint32_t v = 0; v < nt; v++)
        map[v] = NONE;
    uint32_t *agg = xcalloc(s->n, sizeof(uint32_t));
    s->nagg = 0;
    for (uint32_t i = 0; i < s->n; i++) {
        uint32_t v = s->odd[i];
        for (uint32_t L = k - 1; L < top; L++)
            v = h->levels[L].parent[v];
        if (map[v] == NONE)
            map[v] = s->nagg++;
        agg[i] = map[v];
    }
    free(s->pstart);
    free(s->pcol);
    free(s->pw);
    s->pstart = xcalloc((size_t)s->n + 1, sizeof(uint32_t));
    if (!smooth) {
        s->pcol = xcalloc(s->n, sizeof(uint32_t));
        s->pw = xcalloc(s->n, sizeof(double));
        for (uint32_t i = 0; i < s->n; i++) {
            s->pstart[i + 1] = i + 1;
            s->pcol[i] = agg[i];
            s->pw[i] = s->empty[i] ? 0 : 1;
        }
    } else {
        const double om = 4.0 / (3.0 * s->lmax);
        size_t cap = (size_t)s->start[s->n] + s->n;
        s->pcol = xcalloc(cap, sizeof(uint32_t));
        s->pw = xcalloc(cap, sizeof(double));
        double *acc = xcalloc(s->nagg, sizeof(double));
        uint32_t *list = xcalloc(s->nagg, sizeof(uint32_t));
        uint8_t *in = xcalloc(s->nagg, 1);
        size_t at = 0;
        for (uint32_t i = 0; i < s->n; i++) {
            uint32_t nl = 0;
            if (!s->empty[i]) {
                /* row i of (I - om (I - W)) P0 = (1 - om) P0(i) + om sum_j w_ij P0(j) */
                list[nl++] = agg[i];
                in[agg[i]] = 1;
                acc[agg[i]] = 1 - om;
                for (uint32_t e = s->start[i]; e < s->start[i + 1]; e++) {
                    uint32_t j = s->col[e], a = agg[j];
                    if (s->empty[j])
                        continue;
                    if (!in[a]) {
                        in[a] = 1;
                        acc[a] = 0;
                        list[nl++] = a;
                    }
                    acc[a] += om * s->w[e];
                }
            }
            for (uint32_t t = 0; t < nl; t++) {
                s->pcol[at] = list[t];
                s->pw[at++] = acc[list[t]];
                in[list[t]] = 0;
            }
            s->pstart[i + 1] = (uint32_t)at;
        }
        free(acc);
        free(list);
        free(in);
    }
    free(map);
    free(agg);
}

/* The prolongation onto the sweeps' slowest error modes: m vectors (at most n) that many
 * homogeneous forward sweeps of 1.3 (30 rounds of 10, D-orthonormalised after each round)
 * leave from random ones; P is dense (n x m). A fixed linear map per block, as the
 * aggregates are. */
static void build_deflation(sys *s, int m)
{
    const uint32_t n = s->n, q = (uint32_t)m < n ? (uint32_t)m : n;
    double **v = xcalloc(q, sizeof(double *));
    uint64_t st = 777;
    for (uint32_t j = 0; j < q; j++) {
        v[j] = xcalloc(3 * (size_t)n, sizeof(double));
        for (uint32_t i = 0; i < n; i++)
            v[j][3 * (size_t)i] = s->empty[i] ? 0 : rnd(&st);
    }
    for (int round = 0; round < 30; round++) {
        for (uint32_t j = 0; j < q; j++)
            for (int it = 0; it < 10; it++)
                gs(s, NULL, v[j], 1.3, 1);
        for (uint32_t j = 0; j < q; j++) {
            for (uint32_t l = 0; l < j; l++) {
                double pr = dot(s, v[j], v[l], 0);
                for (uint32_t i = 0; i < n; i++)
                    v[j][3 * (size_t)i] -= pr * v[l][3 * (size_t)i];
            }
            double nr = sqrt(dot(s, v[j], v[j], 0));
            for (uint32_t i = 0; i < n && nr > 0; i++)
                v[j][3 * (size_t)i] /= nr;
        }
    }
    free(s->pstart);
    free(s->pcol);
    free(s->pw);
    s->pstart = xcalloc((size_t)n + 1, sizeof(uint32_t));
    s->pcol = xcalloc((size_t)n * q, sizeof(uint32_t));
    s->pw = xcalloc((size_t)n * q, sizeof(double));
    for (uint32_t i = 0; i < n; i++) {
        for (uint32_t j = 0; j < q; j++) {
            s->pcol[(size_t)i * q + j] = j;
            s->pw[(size_t)i * q + j] = v[j][3 * (size_t)i];
        }
        s->pstart[i + 1] = (i + 1) * q;
    }
    s->nagg = q;
    for (uint32_t j = 0; j < q; j++)
        free(v[j]);
    free(v);
}

static void build_sys(sys *s, const rpl_pyramid *p, uint32_t k)
{
    memset(s, 0, sizeof *s);
    const rpl_relax_rows *R = &p->relax[k - 1].interp;
    const uint32_t nv = p->h->levels[k - 1].nverts, n = p->nodd[k - 1];
    s->n = n;
    s->nv = nv;
    s->odd = p->odd[k - 1];
    uint32_t *loc = xcalloc(nv, sizeof(uint32_t));
    for (uint32_t v = 0; v < nv; v++)
        loc[v] = NONE;
    for (uint32_t i = 0; i < n; i++)
        loc[s->odd[i]] = i;
    size_t no = 0, ne = 0;
    for (uint32_t i = 0; i < n; i++)
        for (uint32_t e = R->start[s->odd[i]]; e < R->start[s->odd[i] + 1]; e++)
            *(loc[R->nbr[e]] != NONE ? &no : &ne) += 1;
    s->start = xcalloc((size_t)n + 1, sizeof(uint32_t));
    s->col = xcalloc(no, sizeof(uint32_t));
    s->w = xcalloc(no, sizeof(double));
    s->bstart = xcalloc((size_t)n + 1, sizeof(uint32_t));
    s->bcol = xcalloc(ne, sizeof(uint32_t));
    s->bw = xcalloc(ne, sizeof(double));
    s->empty = xcalloc(n, 1);
    s->d = xcalloc(n, sizeof(double));
    no = ne = 0;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t v = s->odd[i];
        s->empty[i] = R->start[v] == R->start[v + 1];
        for (uint32_t e = R->start[v]; e < R->start[v + 1]; e++) {
            if (loc[R->nbr[e]] != NONE) {
                s->col[no] = loc[R->nbr[e]];
                s->w[no++] = R->w[e];
            } else {
                s->bcol[ne] = R->nbr[e];
                s->bw[ne++] = R->w[e];
            }
        }
        s->start[i + 1] = (uint32_t)no;
        s->bstart[i + 1] = (uint32_t)ne;
    }
    free(loc);
    /* breadth-first over the rows from the vertices whose row holds an even */
    s->dist = xcalloc(n, sizeof(uint32_t));
    uint32_t *queue = xcalloc(n, sizeof(uint32_t)), head = 0, tail = 0;
    for (uint32_t i = 0; i < n; i++) {
        s->dist[i] = s->bstart[i + 1] > s->bstart[i] ? 1 : NONE;
        if (s->dist[i] == 1)
            queue[tail++] = i;
    }
    while (head < tail) {
        uint32_t i = queue[head++];
        for (uint32_t e = s->start[i]; e < s->start[i + 1]; e++)
            if (s->dist[s->col[e]] == NONE) {
                s->dist[s->col[e]] = s->dist[i] + 1;
                queue[tail++] = s->col[e];
            }
    }
    free(queue);
}

static void free_sys(sys *s)
{
    free(s->lu);
    free(s->piv);
    free(s->dist);
    free(s->start);
    free(s->col);
    free(s->w);
    free(s->bstart);
    free(s->bcol);
    free(s->bw);
    free(s->empty);
    free(s->d);
    free(s->pstart);
    free(s->pcol);
    free(s->pw);
}

/* b (3n) and the unknowns' start x (3n) from a level array fine (3 per vertex, the start). */
static void rhs(const sys *s, const double *fine, double *b, double *x)
{
    for (uint32_t i = 0; i < s->n; i++) {
        const double *f = fine + 3 * (size_t)s->odd[i];
        double s0 = 0, s1 = 0, s2 = 0;
        for (uint32_t e = s->bstart[i]; e < s->bstart[i + 1]; e++) {
            const double *q = fine + 3 * (size_t)s->bcol[e];
            s0 += s->bw[e] * q[0];
            s1 += s->bw[e] * q[1];
            s2 += s->bw[e] * q[2];
        }
        if (s->empty[i]) {
            s0 = f[0];
            s1 = f[1];
            s2 = f[2];
        }
        b[3 * i] = s0;
        b[3 * i + 1] = s1;
        b[3 * i + 2] = s2;
        memcpy(x + 3 * (size_t)i, f, 3 * sizeof(double));
    }
}

static int cmp_desc(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return a < b ? 1 : a > b ? -1 : 0;
}

/* ---- the candidate table ---- */

enum { F_GS, F_SGS, F_JCHEB, F_SCHEB, F_CG, F_PCG, F_TL, F_DEFL, F_FIXED, F_LIB };

typedef struct cand {
    int fam;
    int n;        /* iterations (gs, sgs: sweeps; tl: nu) */
    double om;    /* sgs, scheb: step */
    double ratio; /* jcheb: a / b; scheb: a */
    int depth;    /* tl */
    int smooth;   /* tl */
    int n2;       /* defl: sweeps after the correction */
    int m;        /* defl: slow modes */
    /* results */
    double efix, efix0, epred, epred0, cost;
} cand;

static const char *const fam_names[] = {"gs",  "sgs", "jcheb", "scheb", "cg",
                                        "pcg", "tl",  "defl",  "fixed", "lib"};

static void cand_name(const cand *c, char *buf, size_t len)
{
    switch (c->fam) {
    case F_GS:
        snprintf(buf, len, "gs %dx1.3", c->n);
        break;
    case F_SGS:
        snprintf(buf, len, "sgs %dx%.2g", c->n, c->om);
        break;
    case F_JCHEB:
        snprintf(buf, len, "jcheb n%d a/b=%.3g", c->n, c->ratio);
        break;
    case F_SCHEB:
        snprintf(buf, len, "scheb n%d w%.2g a=%.3g", c->n, c->om, c->ratio);
        break;
    case F_CG:
        snprintf(buf, len, "cg n%d (nonlinear)", c->n);
        break;
    case F_PCG:
        snprintf(buf, len, "pcg-ssor n%d (nonlinear)", c->n);
        break;
    case F_TL:
        if (!c->depth)
            snprintf(buf, len, "tl nu%d none", c->n);
        else
            snprintf(buf, len, "tl nu%d depth%d %s", c->n, c->depth,
                     c->smooth ? "smoothed" : "const");
        break;
    case F_DEFL:
        snprintf(buf, len, "defl m%d %d+%d", c->m, c->n, c->n2);
        break;
    case F_FIXED:
        snprintf(buf, len, "fixed point");
        break;
    default:
        snprintf(buf, len, "lib 9x1.3");
    }
}

/* Cost in level-0 sweep equivalents: products (nnz + n each), vector operations (n each). */
static double cost_of(const cand *c, const sys *s0)
{
    const double nnz = s0->start[s0->n], n = s0->n, sweep = nnz + n;
    switch (c->fam) {
    case F_GS:
    case F_LIB:
        return c->n;
    case F_FIXED:
        return 0; /* not an iteration: the exact solve */
    case F_SGS:
        return 2.0 * c->n;
    case F_JCHEB: /* per iteration: one product (b + W x, then - x), 2 vector ops */
        return c->n * (nnz + 3 * n) / sweep;
    case F_SCHEB: /* per iteration: 2 sweeps, the residual's subtraction, 2 vector ops */
        return c->n * (2 * sweep + 3 * n) / sweep;
    case F_CG: /* product, 3 dots, 3 axpys */
        return c->n * (nnz + 7 * n) / sweep;
    case F_PCG:
        return c->n * (nnz + 2 * sweep + 7 * n) / sweep;
    default: { /* the sweeps, the residual, P^T and P (tl depth 0: the sweeps alone) */
        if (c->fam == F_TL && !c->depth)
            return 2.0 * c->n;
        double pn = s0->pstart ? s0->pstart[s0->n] : n;
        int sw = c->fam == F_TL ? 2 * c->n : c->n + c->n2;
        return (sw * sweep + nnz + 2 * n + 2 * pn) / sweep;
    }
    }
}

static int family_on(const char *only, int fam)
{
    if (!only)
        return 1;
    const char *name = fam_names[fam];
    size_t len = strlen(name);
    for (const char *p = only; *p;) {
        const char *e = strchr(p, ',');
        size_t l = e ? (size_t)(e - p) : strlen(p);
        if (l == len && !strncmp(p, name, len))
            return 1;
        p += l + (e != NULL);
    }
    return 0;
}

int main(int argc, char **argv)
{
    int every = 20, nref = 600, ai = 1;
    const char *only = NULL;
    for (; ai + 1 < argc && !strncmp(argv[ai], "--", 2); ai += 2) {
        const char *o = argv[ai], *v = argv[ai + 1];
        if (!strcmp(o, "--every") && atoi(v) >= 1)
            every = atoi(v);
        else if (!strcmp(o, "--ref") && atoi(v) >= 1)
            nref = atoi(v);
        else if (!strcmp(o, "--only"))
            only = v;
        else {
            fprintf(stderr, "bench_krylov: unknown option or value: %s %s\n", o, v);
            return 2;
        }
    }
    if (argc - ai != 1) {
        fprintf(stderr, "usage: bench_krylov [--every K] [--ref N] [--only LIST] ANIM\n");
        return 2;
    }
    rpl_anim a;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    if (rpl_anim_load(&a, argv[ai], NULL, &dg)) {
        fprintf(stderr, "bench_krylov: %s\n", dg.message);
        return 1;
    }
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    rpl_hierarchy h;
    if (rpl_decimate(&h, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames, &dp, NULL, &dg)) {
        fprintf(stderr, "bench_krylov: %s\n", dg.message);
        return 1;
    }
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (size_t i = 0; i < 3 * (size_t)a.mesh.nverts; i++) {
        double v = a.frames[i];
        lo[i % 3] = v < lo[i % 3] ? v : lo[i % 3];
        hi[i % 3] = v > hi[i % 3] ? v : hi[i % 3];
    }
    double diag = 0;
    for (int c = 0; c < 3; c++)
        diag += (hi[c] - lo[c]) * (hi[c] - lo[c]);
    diag = diag > 0 ? sqrt(diag) : 1.0;

    /* the codec's σ: a full pyramid (stride 3, rows kept) with 0 sweeps gives the start,
     * with nref the fixed point, with 9 x 1.3 the codec's result */
    rpl_pyramid_params pp;
    rpl_pyramid_default_params(&pp);
    pp.start = RPL_START_EVEN_MEAN;
    pp.even_first = 1;
    pp.relax.rule = RPL_RELAX_BILATERAL;
    pp.relax.feature_sigma = RPL_RELAX_DEFAULT_FEATURE_SIGMA;
    pp.jacobi_sweeps = 0;
    pp.gs_step = 1.3;
    rpl_pyramid p0, pref, plib;
    pp.gs_sweeps = 0;
    int st = rpl_pyramid_build(&p0, NULL, &h, a.frames, &pp);
    pp.gs_sweeps = (uint32_t)nref;
    st = st ? st : rpl_pyramid_build(&pref, NULL, &h, a.frames, &pp);
    pp.gs_sweeps = 9;
    st = st ? st : rpl_pyramid_build(&plib, NULL, &h, a.frames, &pp);
    if (st) {
        fprintf(stderr, "bench_krylov: pyramid build failed\n");
        return 1;
    }
    const uint32_t V = h.levels[0].nverts, nl = h.nlevels;
    sys *S = xcalloc(nl, sizeof(sys));
    for (uint32_t k = 1; k < nl; k++) {
        build_sys(&S[k], &p0, k);
        double arms, aw = symmetrise(&S[k], &arms);
        S[k].lmax = power(&S[k], 0, 1.0, 0, 200);
        size_t nb = 0;
        for (uint32_t i = 0; i < S[k].n; i++)
            nb += S[k].start[i + 1] - S[k].start[i] <= 2;
        printf("level %u: %u vertices, %u odd (%zu with <= 2 odd entries), nnz(W) %u (%.1f per row), "
               "asymmetry max %.2e rms %.2e (%u entries > 1e-9, %u of them between rows with "
               "negative weights), lambda_max(A) %.4f\n",
               k - 1, S[k].nv, S[k].n, nb, S[k].start[S[k].n],
               S[k].n ? (double)S[k].start[S[k].n] / S[k].n : 0, aw, arms, S[k].nasym,
               S[k].nasym_flap, S[k].lmax);
    }
    /* eigenvalue bounds per level: lambda_min of A (Jacobi) and of M^-1 A (SSOR 1.3) by
     * shifted power iteration */
    for (uint32_t k = 1; k < nl; k++) {
        double lminj = S[k].lmax * 1.05 + power(&S[k], 0, 1.0, S[k].lmax * 1.05, 3000);
        double lmaxs = power(&S[k], 1, 1.3, 0, 100);
        double lmins = 1.0 + power(&S[k], 1, 1.3, 1.0, 3000);
        S[k].lmin_s1 = 1.0 + power(&S[k], 1, 1.0, 1.0, 3000);
        double q = (sqrt(2 / S[k].lmin_s1) - 1) / (sqrt(2 / S[k].lmin_s1) + 1);
        S[k].nref = (int)ceil(log(1e-14) / log(q));
        S[k].nref = S[k].nref < 20 ? 20 : S[k].nref > 20000 ? 20000 : S[k].nref;
        printf("level %u: Jacobi lambda in [%.3e, %.4f] (kappa %.0f); SSOR(1.3) M^-1 A in "
               "[%.3e, %.4f]; SSOR(1.0) lambda_min %.3e (reference: %d iterations)\n",
               k - 1, lminj, S[k].lmax, S[k].lmax / lminj, lmins, lmaxs, S[k].lmin_s1,
               S[k].nref);
    }
    fflush(stdout);

    /* the candidates */
    cand C[256];
    int nc = 0;
    C[nc++] = (cand){.fam = F_LIB, .n = 9};
    C[nc++] = (cand){.fam = F_FIXED};
    static const int gsn[] = {3, 4, 5, 6, 7, 8, 9, 12, 16};
    for (size_t i = 0; i < sizeof gsn / sizeof *gsn; i++)
        C[nc++] = (cand){.fam = F_GS, .n = gsn[i]};
    for (int n = 2; n <= 4; n++) {
        C[nc++] = (cand){.fam = F_SGS, .n = n, .om = 1.0};
        C[nc++] = (cand){.fam = F_SGS, .n = n, .om = 1.3};
    }
    static const double jr[] = {0.003, 0.01, 0.03, 0.1};
    for (int n = 3; n <= 9; n += 2)
        for (size_t i = 0; i < sizeof jr / sizeof *jr; i++)
            C[nc++] = (cand){.fam = F_JCHEB, .n = n, .ratio = jr[i]};
    static const double sr[] = {0.03, 0.1, 0.2, 0.3, 0.5};
    for (int n = 2; n <= 4; n++)
        for (size_t i = 0; i < sizeof sr / sizeof *sr; i++) {
            C[nc++] = (cand){.fam = F_SCHEB, .n = n, .om = 1.0, .ratio = sr[i]};
            C[nc++] = (cand){.fam = F_SCHEB, .n = n, .om = 1.3, .ratio = sr[i]};
        }
    for (int n = 3; n <= 9; n += 2)
        C[nc++] = (cand){.fam = F_CG, .n = n};
    for (int n = 1; n <= 4; n++)
        C[nc++] = (cand){.fam = F_PCG, .n = n};
    for (int nu = 1; nu <= 2; nu++)
        C[nc++] = (cand){.fam = F_TL, .n = nu, .depth = 0};
    static const int dm[] = {4, 8, 16, 64};
    static const int dn[][2] = {{2, 1}, {2, 2}, {4, 0}, {5, 0}, {6, 0}, {7, 0}, {8, 0}};
    for (size_t i = 0; i < sizeof dm / sizeof *dm; i++)
        for (size_t j = 0; j < sizeof dn / sizeof *dn; j++)
            C[nc++] = (cand){.fam = F_DEFL, .m = dm[i], .n = dn[j][0], .n2 = dn[j][1]};
    for (int d = 1; d <= 2; d++)
        for (int sm = 0; sm <= 1; sm++)
            for (int nu = 1; nu <= 2; nu++)
                C[nc++] = (cand){.fam = F_TL, .n = nu, .depth = d, .smooth = sm};

    double *coarse = xcalloc(3 * (size_t)V, sizeof(double));
    double *fine = xcalloc(3 * (size_t)V, sizeof(double));
    double *libx = xcalloc(3 * (size_t)V, sizeof(double));
    double *tmp = xcalloc(3 * (size_t)V, sizeof(double));
    double *b = xcalloc(3 * (size_t)V, sizeof(double));
    double *x = xcalloc(3 * (size_t)V, sizeof(double));
    double libdiff = 0, refres = 0, refgs = 0, ebnd = 0, eneg = 0;
    size_t nev = 0, evcap = 0, nneg = 0;
    for (uint32_t f = 0; f < a.nframes; f += (uint32_t)every)
        for (uint32_t k = 1; k < nl; k++)
            evcap += S[k].n;
    double *ev = xcalloc(evcap, sizeof(double));
    double *fixall = xcalloc(3 * evcap, sizeof(double));
    size_t nall = 0, n0 = 0;
    for (int ci = 0; ci < nc; ci++) {
        cand *c = &C[ci];
        if (c->fam != F_LIB && !family_on(only, c->fam))
            continue;
        c->efix = c->efix0 = c->epred = c->epred0 = 0;
        size_t at = 0;
        /* the modes once per m (the candidates of one m are consecutive) */
        if (c->fam == F_DEFL && (C[ci - 1].fam != F_DEFL || C[ci - 1].m != c->m))
            for (uint32_t k = 1; k < nl; k++) {
                build_deflation(&S[k], c->m);
                lu_build(&S[k]);
            }
        if (c->fam == F_TL)
            for (uint32_t k = 1; k < nl; k++) {
                build_prolongation(&S[k], &h, k, c->depth, c->smooth);
                if (!c->depth)
                    S[k].nagg = 0;
                lu_build(&S[k]);
            }
        for (uint32_t f = 0; f < a.nframes; f += (uint32_t)every) {
            const float *xyz = a.frames + 3 * (size_t)V * f;
            for (uint32_t k = 1; k < nl; k++) {
                const rpl_level *Lc = &h.levels[k], *Lf = &h.levels[k - 1];
                for (uint32_t v = 0; v < Lc->nverts; v++)
                    for (int q = 0; q < 3; q++)
                        coarse[3 * (size_t)v + q] = xyz[3 * (size_t)Lc->vid[v] + q];
                rpl_pyramid_subdivide(&p0, k, RPL_MODE_WAVELET, coarse, fine, tmp);
                const sys *s = &S[k];
                rhs(s, fine, b, x);
                /* the fixed point (unknowns' order), solved once (by the first candidate)
                 * and kept */
                double *fixedp = fixall + at;
                at += 3 * (size_t)s->n;
                if (ci == 0) {
                    memcpy(fixedp, x, sizeof(double) * 3 * s->n);
                    reference(s, b, fixedp);
                    /* the reference's residual, and the library's nref sweeps against it */
                    double res = rel_residual(s, b, fixedp);
                    rpl_pyramid_subdivide(&pref, k, RPL_MODE_WAVELET, coarse, libx, tmp);
                    double dd = 0;
                    for (uint32_t i = 0; i < s->n; i++)
                        for (int q = 0; q < 3; q++) {
                            double e = libx[3 * (size_t)s->odd[i] + q] - fixedp[3 * i + q];
                            dd += e * e;
                        }
                    refres = res > refres ? res : refres;
                    refgs += dd;
                }
                switch (c->fam) {
                case F_LIB:
                    rpl_pyramid_subdivide(&plib, k, RPL_MODE_WAVELET, coarse, libx, tmp);
                    for (uint32_t i = 0; i < s->n; i++)
                        memcpy(x + 3 * (size_t)i, libx + 3 * (size_t)s->odd[i],
                               3 * sizeof(double));
                    break;
                case F_GS:
                    for (int it = 0; it < c->n; it++)
                        gs(s, b, x, 1.3, 1);
                    if (c->n == 9)
                        rpl_pyramid_subdivide(&plib, k, RPL_MODE_WAVELET, coarse, libx, tmp);
                    if (c->n == 9)
                        for (uint32_t i = 0; i < s->n; i++)
                            for (int q = 0; q < 3; q++) {
                                double dd = fabs(x[3 * i + q] - libx[3 * (size_t)s->odd[i] + q]);
                                libdiff = dd > libdiff ? dd : libdiff;
                            }
                    break;
                case F_SGS:
                    for (int it = 0; it < c->n; it++) {
                        gs(s, b, x, c->om, 1);
                        gs(s, b, x, c->om, -1);
                    }
                    break;
                case F_JCHEB:
                    chebyshev(s, 0, 1.0, b, x, c->n, 1.05 * s->lmax * c->ratio, 1.05 * s->lmax);
                    break;
                case F_SCHEB:
                    chebyshev(s, 1, c->om, b, x, c->n, c->ratio, 1.0);
                    break;
                case F_CG:
                    cg(s, 0, b, x, c->n);
                    break;
                case F_PCG:
                    cg(s, 1, b, x, c->n);
                    break;
                case F_FIXED:
                    memcpy(x, fixedp, sizeof(double) * 3 * s->n);
                    break;
                default:
                    if (c->fam == F_TL)
                        twolevel(s, b, x, c->n, c->n, -1);
                    else
                        twolevel(s, b, x, c->n, c->n2, 1);
                }
                for (uint32_t i = 0; i < s->n; i++) {
                    const float *t = xyz + 3 * (size_t)Lf->vid[s->odd[i]];
                    for (int q = 0; q < 3; q++) {
                        double e = x[3 * i + q] - fixedp[3 * i + q], pe = x[3 * i + q] - t[q];
                        c->efix += e * e;
                        c->epred += pe * pe;
                        if (c->fam == F_GS && c->n == 9) {
                            ev[nev + i] += e * e;
                            if (s->dist[i] >= 2)
                                eneg += e * e;
                        }
                        if (c->fam == F_GS && c->n == 9 &&
                            s->start[i + 1] - s->start[i] + s->bstart[i + 1] - s->bstart[i] <= 2)
                            ebnd += e * e;
                        if (k == 1) {
                            c->efix0 += e * e;
                            c->epred0 += pe * pe;
                        }
                    }
                }
                if (c->fam == F_GS && c->n == 9) {
                    nev += s->n;
                    for (uint32_t i = 0; i < s->n; i++)
                        nneg += s->dist[i] >= 2;
                }
                if (ci == 0) {
                    nall += s->n;
                    n0 += k == 1 ? s->n : 0;
                }
            }
        }
        c->cost = cost_of(c, &S[1]);
        char name[64];
        cand_name(c, name, sizeof name);
        printf("%-36s cost %5.2f fixed %.4e fixed0 %.4e pred %.6e pred0 %.6e", name, c->cost,
               sqrt(c->efix / (double)(nall ? nall : 1)) / diag,
               sqrt(c->efix0 / (double)(n0 ? n0 : 1)) / diag,
               sqrt(c->epred / (double)(nall ? nall : 1)) / diag,
               sqrt(c->epred0 / (double)(n0 ? n0 : 1)) / diag);
        if (c->fam == F_TL)
            printf(" coarse %u", S[1].nagg);
        if (c->fam == F_GS && c->n == 9) {
            /* how concentrated the remaining distance is: the share of the worst 1 % and
             * 10 % of the (vertex, frame) pairs */
            qsort(ev, nev, sizeof *ev, cmp_desc);
            double top1 = 0, top10 = 0;
            for (size_t i = 0; i < nev; i++) {
                top1 += i < nev / 100 ? ev[i] : 0;
                top10 += i < nev / 10 ? ev[i] : 0;
            }
            double tot = c->efix > 0 ? c->efix : 1;
            printf(" (max |gs - lib| %.1e; of the squared distance %.1f %% on boundary rows, "
                   "%.1f %% on the worst 1 %% and %.1f %% on the worst 10 %% of the vertices, "
                   "%.1f %% on the %.1f %% whose row holds no even)",
                   libdiff, 100 * ebnd / tot, 100 * top1 / tot, 100 * top10 / tot,
                   100 * eneg / tot, 100.0 * (double)nneg / (double)(nev ? nev : 1));
        }
        printf("\n");
        if (ci == 0)
            printf("reference: largest relative residual %.1e; %d sweeps of 1.3 are %.3e from "
                   "it\n",
                   refres, nref, sqrt(refgs / (double)(nall ? nall : 1)) / diag);
        fflush(stdout);
    }
    for (uint32_t k = 1; k < nl; k++)
        free_sys(&S[k]);
    free(S);
    free(ev);
    free(coarse);
    free(fine);
    free(fixall);
    free(libx);
    free(tmp);
    free(b);
    free(x);
    rpl_pyramid_free(&p0);
    rpl_pyramid_free(&pref);
    rpl_pyramid_free(&plib);
    rpl_hierarchy_free(&h);
    rpl_anim_free(&a);
    /* the premises of every number above: the tool's sweeps are the library's σ, and the
     * fixed point is one */
    if (libdiff != 0 || !(refres < 1e-10)) {
        fprintf(stderr, "bench_krylov: self-check failed (|gs - lib| %.1e, residual %.1e)\n",
                libdiff, refres);
        return 1;
    }
    return 0;
}
