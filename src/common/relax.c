/* The relaxation operator: GSS99 divided-difference weights in CSR rows; relax.h states the
 * rule, the fallbacks and the invariants.
 *
 * Passes (V vertices, T triangles, E edges):
 *  1. triangles: quality test (triangles visited from their lowest-index corner, so the
 *     verdict does not depend on corner rotation); each interior edge collects its two
 *     opposite corners and whether a bad triangle touches it.
 *  2. edges: which interior edges' flaps are usable (the area guard, finite coefficients).
 *  3. vertices: E2(i) walked in ring order (spoke j, then link edge j: read from tri_edge
 *     through the ring's triangles, ring_corners()), the products
 *     c_{e,i} c_{e,j} accumulated per neighbour through a per-vertex slot map, then the row is
 *     sorted by neighbour index and normalised. A flap's coefficients are computed where they
 *     are used (up to four vertices use one), always by flap_coefficients() from the edge's
 *     canonical (j, k, l1, l2): the same bits at every use, without a per-edge table of
 *     4 + 1 doubles (the codec's pyramid build peak).
 * Rows are written into arrays sized by an upper bound (2 entries per ring entry: an interior
 * vertex of valence n has at most 2n flap neighbours, a boundary vertex with m neighbours at
 * most 2m - 1) and trimmed once at the end.
 */
#include "common/relax.h"
#include "common/vec3.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

#define NONE UINT32_MAX

/* 4*sqrt(3): q = QUALITY_K * area / (sum of squared edge lengths). */
static const double QUALITY_K = 6.92820323027550917410978536602348946;

/* The flaps of the interior edges, in flat per-edge arrays (compact: pass 1 writes them in
 * triangle order, i.e. scattered): edge e = (j, k) = edge_v[2e], edge_v[2e+1], j < k; its
 * opposite corners l1 <= l2 = opp[2e], opp[2e+1] (ordered so the slot order does not depend
 * on the triangle order); usable[e] nonzero when the flap enters the rows. A usable flap's
 * coefficients c_j, c_k, c_l1, c_l2 and phi are computed once, in pass 2, into coef (40
 * bytes per edge at the build peak) and read by every row the flap enters: the same bits as
 * computing them at each use, without computing them up to four times. */
typedef struct flaps {
    const uint32_t *edge_v;
    uint32_t *opp;
    uint8_t *usable;
    const double *xyz;
    int bilateral; /* RPL_RELAX_BILATERAL: with the flap's edge-stopping weight phi */
    double sigma;  /* its feature_sigma */
    double *coef;  /* 5 per edge: a usable flap's c[0..3] and phi (1 without the bilateral
                      rule), computed once in pass 2 and read by every row the flap enters */
} flaps;

/* One accumulating row entry. */
typedef struct row_entry {
    uint32_t v;
    double w;
} row_entry;

void rpl_relax_default_params(rpl_relax_params *p)
{
    p->rule = RPL_RELAX_GSS99;
    p->min_quality = RPL_RELAX_DEFAULT_MIN_QUALITY;
    p->feature_sigma = RPL_RELAX_DEFAULT_FEATURE_SIGMA;
    p->interp_only = 0;
    p->proto_level = 0;
}

static void rows_free(rpl_mem *m, rpl_relax_rows *rows)
{
    rpl_free(m, rows->start);
    rpl_free(m, rows->nbr);
    rpl_free(m, rows->w);
}

void rpl_relax_free(rpl_relax *r)
{
    if (!r)
        return;
    rows_free(r->mem, &r->interp);
    rows_free(r->mem, &r->smooth);
    rpl_free(r->mem, r->kind);
    memset(r, 0, sizeof *r);
}

/* Twice the area of the triangle (o, o + a, o + b). */
static inline double area2(const double a[3], const double b[3])
{
    double c0 = a[1] * b[2] - a[2] * b[1];
    double c1 = a[2] * b[0] - a[0] * b[2];
    double c2 = a[0] * b[1] - a[1] * b[0];
    return sqrt(c0 * c0 + c1 * c1 + c2 * c2);
}

/* Quality test of triangle tr: 4*sqrt(3)*A >= min_q * (sum of squared lengths), written
 * without a division so a zero-size triangle passes it (the area guard of its flaps rejects
 * it) and NaN positions fail it. Evaluated from the lowest-index corner. */
static int tri_quality_ok(const uint32_t *tr, const double *xyz, double min_q)
{
    unsigned c = 0;
    if (tr[1] < tr[c])
        c = 1;
    if (tr[2] < tr[c])
        c = 2;
    const double *a = xyz + 3 * (size_t)tr[c];
    const double *b = xyz + 3 * (size_t)tr[(c + 1) % 3];
    const double *d = xyz + 3 * (size_t)tr[(c + 2) % 3];
    double ab[3], ad[3], bd[3];
    sub3(b, a, ab);
    sub3(d, a, ad);
    sub3(d, b, bd);
    double s = dot3(ab, ab) + dot3(ad, ad) + dot3(bd, bd);
    double q = QUALITY_K * 0.5 * area2(ab, ad);
    return q >= min_q * s;
}

/* Coefficients c[0..3] of the flap (j, k, l1, l2); 0 when the area guard rejects it. With
 * phi non-NULL also the flap's edge-stopping weight for feature_sigma sigma: the normals
 * n1 = (x_k - x_j) x (x_l1 - x_j) and n2 = (x_l2 - x_j) x (x_k - x_j) are the two triangles'
 * normals oriented by the hinge (equal on a flat flap whatever the mesh's winding), |n1| =
 * 2 A1, |n2| = 2 A2, u = 1 - n1.n2 / (4 A1 A2) clamped to [0, 2], phi = 1 / (1 + (u/sigma)^2)
 * (Perona & Malik's rational edge-stopping function, which needs no libm). */
static int flap_coefficients(double c[4], double *phi, double sigma, uint32_t j, uint32_t k,
                             uint32_t l1, uint32_t l2, const double *xyz)
{
    const double *xj = xyz + 3 * (size_t)j;
    double ek[3], e1[3], e2[3];
    sub3(xyz + 3 * (size_t)k, xj, ek);
    sub3(xyz + 3 * (size_t)l1, xj, e1);
    sub3(xyz + 3 * (size_t)l2, xj, e2);
    double L2 = dot3(ek, ek);
    double A1 = 0.5 * area2(ek, e1), A2 = 0.5 * area2(ek, e2);
    double guard = RPL_RELAX_EPS_AREA * L2;
    /* Negated so that NaN and L == 0 (then A == 0 too) are rejected. */
    if (!(A1 > guard) || !(A2 > guard))
        return 0;
    double L = sqrt(L2);
    double s1 = dot3(e1, ek) / L, s2 = dot3(e2, ek) / L;
    c[0] = -((L - s1) / A1 + (L - s2) / A2);
    c[1] = -(s1 / A1 + s2 / A2);
    c[2] = L / A1;
    c[3] = L / A2;
    if (phi) {
        double n1[3], n2[3];
        cross3(ek, e1, n1);
        cross3(e2, ek, n2);
        double u = 1.0 - dot3(n1, n2) / (4.0 * A1 * A2);
        u = u > 0.0 ? (u < 2.0 ? u : 2.0) : 0.0; /* rounding; NaN -> 0 */
        double r = u / sigma;
        *phi = 1.0 / (1.0 + r * r);
    }
    return isfinite(c[0]) && isfinite(c[1]) && isfinite(c[2]) && isfinite(c[3]);
}

/* Writes a row into rows at *at, sorted by vertex index (keys are distinct: rows are
 * merged). Small rows (the usual ~12 entries) by rank: each entry goes to the position given
 * by the number of smaller keys, counted without branches (an insertion sort's
 * data-dependent branches mispredict on every row); larger ones (a high-valence cone) are
 * qsorted first. The ranks of four entries are counted side by side (GCC / clang vector
 * extensions: each key against four at once; the keys biased by 2^31 so that a signed
 * compare orders them as unsigned); the C loop elsewhere.
 * Integers only: the same rows either way. */
static int cmp_entry(const void *a, const void *b)
{
    uint32_t x = ((const row_entry *)a)->v, y = ((const row_entry *)b)->v;
    return (x > y) - (x < y);
}

#if (defined(__GNUC__) || defined(__clang__)) && !defined(RPL_NO_VECTOR_KERNELS)
#define RANK_VEC 1
typedef int32_t rank_v4 __attribute__((vector_size(16)));
#else
#define RANK_VEC 0
#endif

static void emit_sorted(rpl_relax_rows *rows, uint32_t *at, row_entry *e, uint32_t n)
{
    uint32_t *nbr = rows->nbr + *at;
    double *w = rows->w + *at;
    *at += n;
    if (n > 32) {
        qsort(e, n, sizeof *e, cmp_entry);
        for (uint32_t i = 0; i < n; i++) {
            nbr[i] = e[i].v;
            w[i] = e[i].w;
        }
        return;
    }
#if RANK_VEC
    int32_t key[32];
    const uint32_t n4 = (n + 3) & ~3u;
    for (uint32_t i = 0; i < n; i++)
        key[i] = (int32_t)(e[i].v ^ 0x80000000u);
    for (uint32_t i = n; i < n4; i++)
        key[i] = INT32_MIN; /* a padding entry's rank is computed and dropped */
    int32_t rank[32];
    /* the ranks of four entries at a time: each key j against the four */
    for (uint32_t i = 0; i < n4; i += 4) {
        rank_v4 vi, acc = {0, 0, 0, 0};
        memcpy(&vi, key + i, sizeof vi);
        for (uint32_t j = 0; j < n; j++) {
            const rank_v4 kj = {key[j], key[j], key[j], key[j]};
            acc -= kj < vi; /* -1 where key j is smaller */
        }
        memcpy(rank + i, &acc, sizeof acc);
    }
    for (uint32_t i = 0; i < n; i++) {
        nbr[rank[i]] = e[i].v;
        w[rank[i]] = e[i].w;
    }
#else
    for (uint32_t i = 0; i < n; i++) {
        uint32_t rank = 0, v = e[i].v;
        for (uint32_t j = 0; j < n; j++)
            rank += e[j].v < v;
        nbr[rank] = v;
        w[rank] = e[i].w;
    }
#endif
}

/* Adds w to neighbour v's entry of the row being built (slot[v] is its position, or NONE). */
static inline void row_add(row_entry *row, uint32_t *n, uint32_t *slot, uint32_t v, double w)
{
    uint32_t s = slot[v];
    if (s == NONE) {
        s = (*n)++;
        slot[v] = s;
        row[s].v = v;
        row[s].w = 0.0;
    }
    row[s].w += w;
}

/* Accumulates the flap of edge e into vertex i's row: den += c_i^2, row[j] += c_i c_j, where
 * c_i sums the coefficients of i's slots and i gets no entry. The caller knows which slots
 * hold i, si and sj (sj == si: one; slots 0, 1 are the edge's ends, 2, 3 its opposite
 * corners): a ring's spoke has i at one end and its other neighbours opposite, a link has i
 * opposite, twice only on a two-triangle fan (flap_row()). */
static inline void add_flap(const flaps *fl, uint32_t e, unsigned si, unsigned sj,
                            row_entry *row, uint32_t *n, uint32_t *slot, double *den)
{
    const uint32_t v[4] = {fl->edge_v[2 * (size_t)e], fl->edge_v[2 * (size_t)e + 1],
                           fl->opp[2 * (size_t)e], fl->opp[2 * (size_t)e + 1]};
    /* usable: pass 2 computed these values and found them finite */
    const double *c = fl->coef + 5 * (size_t)e, phi = c[4];
    double ci = 0.0 + c[si]; /* the sum in slot order from 0.0, as over every slot */
    if (sj != si)
        ci += c[sj];
    /* energy weight: phi_e c_i (the GSS99 rows keep their exact bits without it) */
    double fi = fl->bilateral ? phi * ci : ci;
    *den += fi * ci;
    for (unsigned s = 0; s < 4; s++)
        if (s != si && s != sj)
            row_add(row, n, slot, v[s], fi * c[s]);
}

static const uint8_t NEXT[3] = {1, 2, 0};
static const uint8_t PREV[3] = {2, 0, 1};

/* The ring's triangles of manifold vertex i: corner[j] = 3 t + c for the triangle t = (i,
 * p[j], p[j+1]) (cyclically; i its corner c), j < m, or m - 1 at a boundary vertex, whose
 * last neighbour starts no triangle. A manifold vertex's triangles are exactly these, each
 * once (topology.h: consecutive ring neighbours a, b have the triangle (i, a, b), a the
 * corner after i), so each is placed by the position of its corner after i in the ring:
 * slot[] maps the ring's vertices to their positions meanwhile (NONE again on return).
 * The spoke and link edges of every ring entry are then reads of tri_edge, where two
 * binary searches of the edge list per entry found the same edges. */
static void ring_corners(const rpl_topology *t, uint32_t i, const uint32_t *p, uint32_t m,
                         uint32_t *slot, uint32_t *corner)
{
    for (uint32_t j = 0; j < m; j++)
        slot[p[j]] = j;
    for (uint32_t x = t->vt_start[i]; x < t->vt_start[i + 1]; x++) {
        const uint32_t tri = t->vt[x], *tr = t->tris + 3 * (size_t)tri;
        const unsigned c = tr[0] == i ? 0 : tr[1] == i ? 1 : 2;
        corner[slot[tr[NEXT[c]]]] = 3 * tri + c;
    }
    for (uint32_t j = 0; j < m; j++)
        slot[p[j]] = NONE;
}

/* The divided-difference row of manifold vertex i into row (n entries, unsorted); returns 1
 * when usable (den > 0 and every weight finite). slot is reset before returning; corner is
 * scratch for the ring's triangles (the longest ring's length). E2(i) in ring order: the
 * spoke (i, p[j]), then the link edge (p[j], p[j+1]) (none after a boundary vertex's last
 * neighbour, whose spoke is the arriving side of the triangle before it). */
static int flap_row(const rpl_topology *t, const flaps *fl, uint32_t i, row_entry *row,
                    uint32_t *n, uint32_t *slot, uint32_t *corner)
{
    uint32_t m;
    const uint32_t *p = rpl_topology_ring(t, i, &m);
    int interior = !(t->vflags[i] & RPL_VF_BOUNDARY);
    double den = 0.0;
    *n = 0;
    ring_corners(t, i, p, m, slot, corner);
    for (uint32_t j = 0; j < m; j++) {
        const int link = j + 1 < m || interior; /* the triangle (i, p[j], p[j+1]) exists */
        const uint32_t c = corner[link ? j : j - 1], cc = c % 3, base = c - cc;
        uint32_t e = t->tri_edge[link ? c : base + PREV[cc]];
        if (fl->usable[e]) {
            const unsigned si = fl->edge_v[2 * (size_t)e] == i ? 0 : 1;
            add_flap(fl, e, si, si, row, n, slot, &den);
        }
        if (link) {
            e = t->tri_edge[base + NEXT[cc]];
            if (fl->usable[e]) {
                const uint32_t *o = fl->opp + 2 * (size_t)e;
                if (o[0] != o[1]) {
                    const unsigned si = o[0] == i ? 2 : 3;
                    add_flap(fl, e, si, si, row, n, slot, &den);
                } else {
                    add_flap(fl, e, 2, 3, row, n, slot, &den);
                }
            }
        }
    }
    int ok = den > 0.0 && isfinite(den);
    for (uint32_t s = 0; s < *n; s++) {
        slot[row[s].v] = NONE;
        if (ok) {
            row[s].w = -row[s].w / den;
            ok = isfinite(row[s].w);
        }
    }
    return ok;
}

/* MEASUREMENT PROTOTYPE (task `rows`, issue 11; not a stream parameter, not for merging as
 * is): sparser interpolation rows, chosen by the environment so that an encoder and a decoder
 * run with the same variables build the same rows. RPL_ROWS_MODE:
 *   prop:    drop the entries with |w| < RPL_ROWS_T * max|w| of the row, then scale every kept
 *            entry by 1 / (their sum) (the dropped mass given back in proportion);
 *   ring1:   the same drop, the dropped mass given to the kept 1-ring entries (in proportion
 *            to their weights; the kept 2-ring entries keep their values);
 *   onering: keep only the 1-ring entries, scaled by 1 / (their sum);
 *   lsq:     the drop of prop (RPL_ROWS_T, or with RPL_ROWS_ONERING=1 the 1-ring entries
 *            only), then the kept weights corrected by dw_j = |w_j| (a + b . y_j), y_j =
 *            (x_j - x_v) / h (h the kept neighbours' mean distance), a and b solving the 4
 *            equations sum dw_j = 1 - sum w_j (the row sums to 1) and sum dw_j y_j = sum of
 *            the dropped w_j y_j (the row's value on the reference geometry is the full
 *            row's, so affine images of the reference are predicted as before), with a
 *            ridge of 1e-6 times the system's trace (the normal direction is nearly
 *            singular on flat rows); a singular system keeps the row whole.
 * A row whose kept entries would sum (or, ring1, whose kept 1-ring entries would sum) to no
 * more than RPL_START_MIN_WEIGHT's 0.25 keeps all its entries (a fixed branch threshold).
 * Only interior flap rows' interp rows change; boundary rows, uniform rows and the smooth
 * rows are as before. Unset (or another mode): the rows of main, bit for bit. */
enum { SPARSE_OFF = 0, SPARSE_PROP = 1, SPARSE_RING1 = 2, SPARSE_ONERING = 3, SPARSE_LSQ = 4 };
typedef struct sparse_cfg {
    int mode;
    double t;
    int lsq_onering;
    const double *xyz;
} sparse_cfg;

static void sparse_cfg_read(sparse_cfg *c)
{
    const char *m = getenv("RPL_ROWS_MODE"), *t = getenv("RPL_ROWS_T");
    c->mode = SPARSE_OFF;
    c->lsq_onering = 0;
    c->xyz = NULL;
    c->t = t ? strtod(t, NULL) : 0.0;
    if (!m)
        return;
    if (!strcmp(m, "prop"))
        c->mode = SPARSE_PROP;
    else if (!strcmp(m, "ring1"))
        c->mode = SPARSE_RING1;
    else if (!strcmp(m, "onering"))
        c->mode = SPARSE_ONERING;
    else if (!strcmp(m, "lsq"))
        c->mode = SPARSE_LSQ;
    const char *o = getenv("RPL_ROWS_ONERING");
    c->lsq_onering = c->mode == SPARSE_LSQ && o && o[0] == '1';
    if (c->mode != SPARSE_ONERING && !c->lsq_onering && !(c->t > 0.0))
        c->mode = SPARSE_OFF;
}

/* The lsq correction of row[0 .. *n) (see above), keep[] the entries kept (nn = *n). */
static void sparsify_lsq(const sparse_cfg *cfg, uint32_t v, row_entry *row, uint32_t *n,
                         const uint8_t *keep, uint32_t nn)
{
    const double *xv = cfg->xyz + 3 * (size_t)v;
    double h = 0.0, sw = 0.0;
    uint32_t nk = 0;
    for (uint32_t s = 0; s < nn; s++) {
        sw += row[s].w;
        if (!keep[s])
            continue;
        double d[3];
        sub3(cfg->xyz + 3 * (size_t)row[s].v, xv, d);
        h += sqrt(dot3(d, d));
        nk++;
    }
    if (nk < 4 || !(h > 0.0))
        return;
    h /= nk;
    /* M z = r, z = (a, b0, b1, b2): M = sum_kept |w| (1, y)(1, y)^T, r = (sw - sum_kept w
     * ... written as (1 - sum_kept w), sum_dropped w y) */
    double M[4][5];
    memset(M, 0, sizeof M);
    double kept = 0.0;
    for (uint32_t s = 0; s < nn; s++) {
        double y[4] = {1.0, 0, 0, 0}, d[3];
        sub3(cfg->xyz + 3 * (size_t)row[s].v, xv, d);
        y[1] = d[0] / h;
        y[2] = d[1] / h;
        y[3] = d[2] / h;
        if (keep[s]) {
            kept += row[s].w;
            const double a = fabs(row[s].w);
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++)
                    M[i][j] += a * y[i] * y[j];
        } else {
            for (int i = 1; i < 4; i++)
                M[i][4] += row[s].w * y[i];
        }
    }
    (void)sw;
    M[0][4] = 1.0 - kept;
    const double ridge = 1e-6 * (M[0][0] + M[1][1] + M[2][2] + M[3][3]);
    for (int i = 0; i < 4; i++)
        M[i][i] += ridge;
    /* Gaussian elimination with partial pivoting, fixed order */
    for (int c = 0; c < 4; c++) {
        int p = c;
        for (int i = c + 1; i < 4; i++)
            if (fabs(M[i][c]) > fabs(M[p][c]))
                p = i;
        if (!(fabs(M[p][c]) > 0.0))
            return;
        if (p != c)
            for (int j = 0; j < 5; j++) {
                double x = M[c][j];
                M[c][j] = M[p][j];
                M[p][j] = x;
            }
        for (int i = c + 1; i < 4; i++) {
            const double f = M[i][c] / M[c][c];
            for (int j = c; j < 5; j++)
                M[i][j] -= f * M[c][j];
        }
    }
    double z[4];
    for (int i = 3; i >= 0; i--) {
        double x = M[i][4];
        for (int j = i + 1; j < 4; j++)
            x -= M[i][j] * z[j];
        z[i] = x / M[i][i];
    }
    if (!(isfinite(z[0]) && isfinite(z[1]) && isfinite(z[2]) && isfinite(z[3])))
        return;
    double nw[64];
    for (uint32_t s = 0; s < nn; s++) {
        double d[3];
        sub3(cfg->xyz + 3 * (size_t)row[s].v, xv, d);
        nw[s] = row[s].w +
                fabs(row[s].w) * (z[0] + z[1] * (d[0] / h) + z[2] * (d[1] / h) + z[3] * (d[2] / h));
        if (keep[s] && !isfinite(nw[s]))
            return;
    }
    uint32_t out = 0;
    for (uint32_t s = 0; s < nn; s++)
        if (keep[s]) {
            row[out].v = row[s].v;
            row[out++].w = nw[s];
        }
    *n = out;
}

/* Sparsifies row[0 .. *n) of vertex v in place by cfg (see above); ring membership through
 * slot (NONE on entry and on return). */
static void sparsify_row(const sparse_cfg *cfg, const rpl_topology *t, uint32_t v,
                         row_entry *row, uint32_t *n, uint32_t *slot)
{
    uint32_t m;
    const uint32_t *ring = rpl_topology_ring(t, v, &m);
    for (uint32_t j = 0; j < m; j++)
        slot[ring[j]] = 0;
    double amax = 0.0;
    for (uint32_t s = 0; s < *n; s++)
        if (fabs(row[s].w) > amax)
            amax = fabs(row[s].w);
    const double cut = cfg->t * amax;
    double k1 = 0.0, k2 = 0.0; /* kept 1-ring, 2-ring sums, in row order */
    uint8_t keep[64];
    const uint32_t nn = *n <= 64 ? *n : 0; /* longer rows (a cone) are kept whole */
    for (uint32_t s = 0; s < nn; s++) {
        const int r1 = slot[row[s].v] != NONE;
        keep[s] = cfg->mode == SPARSE_ONERING || cfg->lsq_onering
                      ? (uint8_t)r1
                      : (uint8_t)!(fabs(row[s].w) < cut);
        if (keep[s]) {
            if (r1)
                k1 += row[s].w;
            else
                k2 += row[s].w;
        }
    }
    for (uint32_t j = 0; j < m; j++)
        slot[ring[j]] = NONE;
    if (cfg->mode == SPARSE_LSQ) {
        sparsify_lsq(cfg, v, row, n, keep, nn);
        return;
    }
    const double base = cfg->mode == SPARSE_RING1 ? k1 : k1 + k2;
    if (!nn || !(base > 0.25))
        return;
    /* ring1: the 1-ring entries scaled so that the row sums to 1 with the kept 2-ring ones */
    const double f1 = cfg->mode == SPARSE_RING1 ? (1.0 - k2) / k1 : 1.0 / base;
    const double f2 = cfg->mode == SPARSE_RING1 ? 1.0 : 1.0 / base;
    for (uint32_t j = 0; j < m; j++)
        slot[ring[j]] = 0;
    uint32_t out = 0;
    for (uint32_t s = 0; s < nn; s++) {
        if (!keep[s])
            continue;
        row_entry e = row[s];
        e.w *= slot[e.v] != NONE ? f1 : f2;
        row[out++] = e;
    }
    for (uint32_t j = 0; j < m; j++)
        slot[ring[j]] = NONE;
    *n = out;
}

/* MEASUREMENT PROTOTYPE (task `rows`): with RPL_ROWS_FOLD set, the odd-neighbour entries of
 * the interior flap rows are folded onto the even vertices through the neighbour's start row
 * (the sweeps then sum fewer entries; the even part is summed once per σ):
 *   RPL_ROWS_FOLD=2: every 2-ring entry whose neighbour q is odd;
 *   RPL_ROWS_FOLD=t: every entry whose neighbour q is odd and |w| < RPL_ROWS_T * max|w|;
 * w_iq x_q becomes w_iq * sum_j s_qj x_j, s_q the start row of q (sp: even vertices only, as
 * the even-mean start has; a q without one keeps its entry). The row still sums to 1 (a
 * start row does) and lists each neighbour once, in increasing index. Entries are summed in
 * row order, each fold in its start row's order. Returns RPL_OK or RPL_ERR_NOMEM. */
static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

int rpl_relax_proto_fold(rpl_relax *r, const rpl_topology *t, const uint8_t *odd,
                         const uint32_t *svert, const uint32_t *sstart, const uint32_t *snbr,
                         const double *sw, uint32_t sn)
{
    const char *f = getenv("RPL_ROWS_FOLD"), *ts = getenv("RPL_ROWS_T");
    if (!f || !odd)
        return RPL_OK;
    const int all2 = f[0] == '2';
    const double th = ts ? strtod(ts, NULL) : 0.0;
    if (!all2 && !(th > 0.0))
        return RPL_OK;
    const uint32_t V = t->nverts;
    uint32_t *srow = malloc(sizeof *srow * (V ? V : 1));
    uint32_t *ringm = malloc(sizeof *ringm * (V ? V : 1));
    uint8_t *have = calloc(V ? V : 1, 1);
    double *acc = malloc(sizeof *acc * (V ? V : 1));
    uint32_t *list = malloc(sizeof *list * (V ? V : 1));
    uint32_t *nstart = malloc(sizeof *nstart * ((size_t)V + 1));
    if (!srow || !ringm || !have || !acc || !list || !nstart) {
        free(srow), free(ringm), free(have), free(acc), free(list), free(nstart);
        return RPL_ERR_NOMEM;
    }
    for (uint32_t v = 0; v < V; v++)
        srow[v] = NONE, ringm[v] = NONE;
    for (uint32_t i = 0; i < sn; i++)
        srow[svert[i]] = i;
    uint32_t *nn = NULL;
    double *nw = NULL;
    int st = RPL_OK;
    /* two passes: the count, then the fill */
    for (int pass = 0; pass < 2; pass++) {
        size_t at = 0;
        for (uint32_t v = 0; v < V; v++) {
            nstart[v] = (uint32_t)at;
            const uint32_t a = r->interp.start[v], b = r->interp.start[v + 1];
            uint32_t nx, pv, m;
            const int foldable = a != b && r->kind[v] == RPL_RELAX_ROW_FLAP &&
                                 !rpl_topology_boundary_neighbours(t, v, &nx, &pv);
            if (!foldable) {
                if (pass)
                    for (uint32_t i = a; i < b; i++)
                        nn[at + i - a] = r->interp.nbr[i], nw[at + i - a] = r->interp.w[i];
                at += b - a;
                continue;
            }
            const uint32_t *ring = rpl_topology_ring(t, v, &m);
            for (uint32_t j = 0; j < m; j++)
                ringm[ring[j]] = v;
            double amax = 0.0;
            for (uint32_t i = a; i < b; i++)
                if (fabs(r->interp.w[i]) > amax)
                    amax = fabs(r->interp.w[i]);
            uint32_t nl = 0;
            for (uint32_t i = a; i < b; i++) {
                const uint32_t q = r->interp.nbr[i];
                const double w = r->interp.w[i];
                const int fold = odd[q] && srow[q] != NONE &&
                                 (all2 ? ringm[q] != v : fabs(w) < th * amax);
                const uint32_t j0 = fold ? sstart[srow[q]] : 0, j1 = fold ? sstart[srow[q] + 1] : 1;
                for (uint32_t j = j0; j < j1; j++) {
                    const uint32_t u = fold ? snbr[j] : q;
                    const double x = fold ? w * sw[j] : w;
                    if (!have[u]) {
                        have[u] = 1;
                        acc[u] = 0.0;
                        list[nl++] = u;
                    }
                    acc[u] += x;
                }
            }
            qsort(list, nl, sizeof *list, cmp_u32);
            if (pass)
                for (uint32_t i = 0; i < nl; i++)
                    nn[at + i] = list[i], nw[at + i] = acc[list[i]];
            at += nl;
            for (uint32_t i = 0; i < nl; i++)
                have[list[i]] = 0;
            for (uint32_t j = 0; j < m; j++)
                ringm[ring[j]] = NONE;
        }
        nstart[V] = (uint32_t)at;
        if (!pass) {
            nn = rpl_alloc(r->mem, sizeof *nn * (at ? at : 1));
            nw = rpl_alloc(r->mem, sizeof *nw * (at ? at : 1));
            if (!nn || !nw) {
                rpl_free(r->mem, nn);
                rpl_free(r->mem, nw);
                st = RPL_ERR_NOMEM;
                break;
            }
        }
    }
    if (st == RPL_OK) {
        rpl_free(r->mem, r->interp.nbr);
        rpl_free(r->mem, r->interp.w);
        r->interp.nbr = nn;
        r->interp.w = nw;
        memcpy(r->interp.start, nstart, sizeof *nstart * ((size_t)V + 1));
    }
    free(srow), free(ringm), free(have), free(acc), free(list), free(nstart);
    return st;
}

/* MEASUREMENT PROTOTYPE (task `rows`): with RPL_ROWS_STATS set, one line per call on stderr
 * for level `level` (tag names the rule): the interior flap rows' interp entries by ring,
 * the entries whose neighbour is odd (odd: nverts flags; what the sweeps sum with
 * even_first), and |w| / max|w| of the row by ring in bins. */
void rpl_relax_row_stats(const rpl_relax *r, const rpl_topology *t, const uint8_t *odd,
                         unsigned level, const char *tag)
{
    if (!getenv("RPL_ROWS_STATS"))
        return;
    static const double edges[5] = {0.02, 0.05, 0.1, 0.2, 0.5};
    unsigned long long rows = 0, ent[2] = {0, 0}, oddent[2] = {0, 0}, bin[2][6], other = 0,
                       other_ent = 0, ring_sum = 0, neg[2] = {0, 0};
    double mass[2] = {0, 0};
    memset(bin, 0, sizeof bin);
    uint32_t *mark = calloc(t->nverts ? t->nverts : 1, sizeof *mark);
    if (!mark)
        return;
    for (uint32_t v = 0; v < t->nverts; v++) {
        const uint32_t a = r->interp.start[v], b = r->interp.start[v + 1];
        if (a == b)
            continue;
        uint32_t m, nx, pv;
        const uint32_t *ring = rpl_topology_ring(t, v, &m);
        if (r->kind[v] != RPL_RELAX_ROW_FLAP || rpl_topology_boundary_neighbours(t, v, &nx, &pv)) {
            other++;
            other_ent += b - a;
            continue;
        }
        rows++;
        ring_sum += m;
        for (uint32_t j = 0; j < m; j++)
            mark[ring[j]] = v + 1;
        double amax = 0.0;
        for (uint32_t i = a; i < b; i++)
            if (fabs(r->interp.w[i]) > amax)
                amax = fabs(r->interp.w[i]);
        for (uint32_t i = a; i < b; i++) {
            const int g = mark[r->interp.nbr[i]] == v + 1 ? 0 : 1;
            const double q = amax > 0 ? fabs(r->interp.w[i]) / amax : 0;
            unsigned k = 0;
            while (k < 5 && !(q < edges[k]))
                k++;
            ent[g]++;
            bin[g][k]++;
            mass[g] += fabs(r->interp.w[i]);
            neg[g] += r->interp.w[i] < 0;
            if (odd && odd[r->interp.nbr[i]])
                oddent[g]++;
        }
    }
    free(mark);
    fprintf(stderr,
            "rows-stats %s level %u: flaprows %llu ring %.2f entries 1-ring %llu 2-ring %llu "
            "(per row %.2f + %.2f) odd-nbr 1-ring %llu 2-ring %llu; negative 1-ring %llu 2-ring "
            "%llu; sum|w| per row 1-ring %.3f 2-ring %.3f; other rows %llu (%llu entries)",
            tag, level, rows, rows ? (double)ring_sum / rows : 0.0, ent[0], ent[1],
            rows ? (double)ent[0] / rows : 0.0, rows ? (double)ent[1] / rows : 0.0, oddent[0],
            oddent[1], neg[0], neg[1], rows ? mass[0] / rows : 0.0, rows ? mass[1] / rows : 0.0,
            other, other_ent);
    for (int g = 0; g < 2; g++) {
        fprintf(stderr, "; |w|/max %s-ring <.02 %llu <.05 %llu <.1 %llu <.2 %llu <.5 %llu >=.5 %llu",
                g ? "2" : "1", bin[g][0], bin[g][1], bin[g][2], bin[g][3], bin[g][4], bin[g][5]);
    }
    fputc('\n', stderr);
}

static int rows_alloc(rpl_mem *m, rpl_relax_rows *rows, uint32_t nverts, size_t cap)
{
    rows->start = rpl_alloc(m, sizeof(uint32_t) * ((size_t)nverts + 1));
    rows->nbr = rpl_alloc(m, sizeof(uint32_t) * (cap ? cap : 1));
    rows->w = rpl_alloc(m, sizeof(double) * (cap ? cap : 1));
    return rows->start && rows->nbr && rows->w;
}

/* Trims rows to their final size (a failed shrink keeps the larger block). */
static void rows_trim(rpl_mem *m, rpl_relax_rows *rows, uint32_t nverts)
{
    size_t n = rows->start[nverts] ? rows->start[nverts] : 1;
    uint32_t *a = rpl_realloc(m, rows->nbr, sizeof(uint32_t) * n);
    if (a)
        rows->nbr = a;
    double *b = rpl_realloc(m, rows->w, sizeof(double) * n);
    if (b)
        rows->w = b;
}

/* The uniform rule's interpolation rows (interp_only): what pass 3 of
 * rpl_relax_build_some() writes, without its sort. A boundary vertex's row is its two
 * boundary neighbours at 0.5 (as there); any other's is its ring at 1 / m in increasing
 * vertex order, which the topology's edge list gives as it is: edges are sorted by (lo, hi),
 * so v's edges (u, v), u < v, come in increasing u (the buckets before v's) and then v's own
 * (v, w) in increasing w, and a ring holds each neighbour once (topology.h), so walking the
 * edges once and appending each end to the other's row fills every row sorted, as
 * emit_sorted() of the ring would. cursor (V words, NONE on entry): the rows' fill
 * positions. The rows' capacity (2 m per row) holds them. */
static void uniform_interp_rows(rpl_relax *r, const rpl_topology *t, const uint8_t *want,
                                uint32_t *cursor)
{
    const uint32_t V = t->nverts, E = t->nedges;
    uint32_t at = 0;
    for (uint32_t v = 0; v < V; v++) {
        r->interp.start[v] = at;
        const uint32_t m = t->ring_start[v + 1] - t->ring_start[v];
        if (m == 0 || (want && !want[v])) {
            r->kind[v] = RPL_RELAX_ROW_EMPTY;
            continue;
        }
        r->uniform_rows++;
        r->kind[v] = RPL_RELAX_ROW_UNIFORM;
        uint32_t next, prev;
        if (rpl_topology_boundary_neighbours(t, v, &next, &prev)) {
            /* no geometry: both lengths 0, so 0.5 / 0.5 (pass 3's rule) */
            row_entry b[2] = {{next, 0.5}, {prev, 0.5}};
            emit_sorted(&r->interp, &at, b, 2);
            continue;
        }
        const double w = 1.0 / m;
        for (uint32_t j = 0; j < m; j++)
            r->interp.w[at + j] = w;
        cursor[v] = at;
        at += m;
    }
    r->interp.start[V] = at;
    for (uint32_t e = 0; e < E; e++) {
        const uint32_t lo = t->edge_v[2 * (size_t)e], hi = t->edge_v[2 * (size_t)e + 1];
        if (cursor[lo] != NONE)
            r->interp.nbr[cursor[lo]++] = hi;
        if (cursor[hi] != NONE)
            r->interp.nbr[cursor[hi]++] = lo;
    }
}

int rpl_relax_build(rpl_relax *r, rpl_mem *mem, const rpl_topology *t, const double *xyz,
                    const rpl_relax_params *p)
{
    return rpl_relax_build_some(r, mem, t, xyz, p, NULL);
}

int rpl_relax_build_some(rpl_relax *r, rpl_mem *mem, const rpl_topology *t, const double *xyz,
                         const rpl_relax_params *p, const uint8_t *want)
{
    if (!r)
        return RPL_ERR_INVALID_ARG;
    memset(r, 0, sizeof *r);
    r->mem = mem;
    rpl_relax_params def;
    if (!p) {
        rpl_relax_default_params(&def);
        p = &def;
    }
    const int uniform = p->rule == RPL_RELAX_UNIFORM;
    const int bilateral = p->rule == RPL_RELAX_BILATERAL;
    const int both = !p->interp_only; /* also the smooth rows */
    if (!t || (!xyz && !uniform) || (unsigned)p->rule >= RPL_RELAX_RULE_COUNT ||
        !(p->min_quality >= 0.0) ||
        (bilateral && !(p->feature_sigma > 0.0 && p->feature_sigma < INFINITY)))
        return RPL_ERR_INVALID_ARG;

    const uint32_t V = t->nverts, E = t->nedges;
    /* the uniform rule's interpolation rows alone (uniform_interp_rows()) have known sizes,
     * a boundary vertex's 2 and another's its ring: allocated exactly, not trimmed; other
     * rows get 2 entries per ring entry (a flap row's most) and are trimmed once built */
    const int exact = uniform && !both;
    size_t cap = 0;
    uint32_t maxring = 0;
    for (uint32_t v = 0; v < V; v++) {
        uint32_t m = t->ring_start[v + 1] - t->ring_start[v];
        if (m > maxring)
            maxring = m;
        if (want && !want[v])
            continue;
        uint32_t next, prev;
        cap += !exact ? 2 * (size_t)m
               : m && rpl_topology_boundary_neighbours(t, v, &next, &prev) ? 2
                                                                          : m;
    }
    if (cap > UINT32_MAX) /* row offsets are uint32 */
        return RPL_ERR_NOMEM;
    flaps fl = {t->edge_v, rpl_alloc(mem, sizeof(uint32_t) * 2 * (E ? E : 1)),
                rpl_calloc(mem, E ? E : 1, 1), xyz, bilateral, p->feature_sigma,
                uniform ? NULL : rpl_alloc(mem, sizeof(double) * 5 * (E ? E : 1))};
    uint32_t *slot = rpl_alloc(mem, sizeof *slot * (V ? V : 1));
    row_entry *row = rpl_alloc(mem, sizeof *row * (2 * (size_t)maxring + 1));
    uint32_t *corner = rpl_alloc(mem, sizeof *corner * (maxring ? maxring : 1));
    r->nverts = V;
    r->kind = rpl_alloc(mem, V ? V : 1);
    int ok = fl.opp && fl.usable && (uniform || fl.coef) && slot && row && corner && r->kind &&
             (!both || rows_alloc(mem, &r->smooth, V, cap)) && rows_alloc(mem, &r->interp, V, cap);
    if (!ok) {
        rpl_free(mem, fl.opp);
        rpl_free(mem, fl.usable);
        rpl_free(mem, fl.coef);
        rpl_free(mem, slot);
        rpl_free(mem, row);
        rpl_free(mem, corner);
        rpl_relax_free(r);
        return RPL_ERR_NOMEM;
    }

    /* Pass 1: opposite corners of interior edges; usable[e] = 1 marks a bad triangle. The
     * uniform rule uses no flap (and no geometry). */
    memset(fl.opp, 0xFF, sizeof(uint32_t) * 2 * (size_t)E);
    for (uint32_t tri = 0; tri < (uniform ? 0 : t->ntris); tri++) {
        const uint32_t *tr = t->tris + 3 * (size_t)tri;
        if (t->tri_edge[3 * (size_t)tri] == NONE)
            continue; /* degenerate by index: in no edge */
        uint8_t bad = !tri_quality_ok(tr, xyz, p->min_quality);
        for (unsigned c = 0; c < 3; c++) {
            uint32_t e = t->tri_edge[3 * (size_t)tri + c];
            if (t->edge_ntris[e] != 2)
                continue;
            fl.usable[e] |= bad;
            uint32_t *o = fl.opp + 2 * (size_t)e;
            o[o[0] != NONE] = tr[PREV[c]];
        }
    }

    /* Pass 2: flap coefficients, in edge order. */
    for (uint32_t e = 0; e < (uniform ? 0 : E); e++) {
        if (t->edge_ntris[e] != 2)
            continue;
        uint32_t *o = fl.opp + 2 * (size_t)e;
        if (o[0] > o[1]) {
            uint32_t x = o[0];
            o[0] = o[1];
            o[1] = x;
        }
        const uint32_t *jk = t->edge_v + 2 * (size_t)e;
        double *c = fl.coef + 5 * (size_t)e;
        c[4] = 1.0;
        int good = !fl.usable[e] && flap_coefficients(c, bilateral ? &c[4] : NULL, p->feature_sigma,
                                                      jk[0], jk[1], o[0], o[1], xyz);
        fl.usable[e] = (uint8_t)good;
        if (good)
            r->flaps++;
        else
            r->skipped_flaps++;
    }

    /* Pass 3: rows. */
    sparse_cfg sparse_on;
    sparse_cfg_read(&sparse_on);
    sparse_on.xyz = xyz;
    {
        /* RPL_ROWS_LEVELS: a bit mask of the levels that are sparsified (unset: all) */
        const char *lv = getenv("RPL_ROWS_LEVELS");
        if (lv && p->proto_level < 32 && !((strtoul(lv, NULL, 0) >> p->proto_level) & 1))
            sparse_on.mode = SPARSE_OFF;
    }
    for (uint32_t v = 0; v < V; v++)
        slot[v] = NONE;
    uint32_t at_s = 0, at_i = 0;
    if (exact) {
        uniform_interp_rows(r, t, want, slot);
        goto rows_done;
    }
    for (uint32_t v = 0; v < V; v++) {
        if (both)
            r->smooth.start[v] = at_s;
        r->interp.start[v] = at_i;
        uint32_t m, n = 0;
        const uint32_t *ring = rpl_topology_ring(t, v, &m);
        if (m == 0 || (want && !want[v])) {
            r->kind[v] = RPL_RELAX_ROW_EMPTY;
            continue;
        }
        uint8_t kind = RPL_RELAX_ROW_UNIFORM;
        if (!uniform && !(t->vflags[v] & RPL_VF_NONMANIFOLD) &&
            flap_row(t, &fl, v, row, &n, slot, corner))
            kind = RPL_RELAX_ROW_FLAP;
        if (kind == RPL_RELAX_ROW_UNIFORM) {
            r->uniform_rows++;
            double w = 1.0 / m;
            for (uint32_t j = 0; j < m; j++) {
                row[j].v = ring[j];
                row[j].w = w;
            }
            n = m;
        }
        r->kind[v] = kind;
        uint32_t first = at_s;
        if (both)
            emit_sorted(&r->smooth, &at_s, row, n);
        int sparse = 0; /* the prototype changed the interp row: emitted from row */
        if (sparse_on.mode != SPARSE_OFF && kind == RPL_RELAX_ROW_FLAP &&
            !(t->vflags[v] & RPL_VF_BOUNDARY)) {
            sparsify_row(&sparse_on, t, v, row, &n, slot);
            sparse = 1;
        }

        uint32_t next, prev;
        if (rpl_topology_boundary_neighbours(t, v, &next, &prev)) {
            /* Inverse edge-length weights: w_next = (1/dn) / (1/dn + 1/dp) = dp / (dn + dp),
             * finite for any lengths; both 0 (neighbours on top of v) -> 0.5 / 0.5. */
            double wn = 0.5, wp = 0.5, dn = 0, dp = 0;
            if (!uniform) {
                double d[3];
                sub3(xyz + 3 * (size_t)next, xyz + 3 * (size_t)v, d);
                dn = sqrt(dot3(d, d));
                sub3(xyz + 3 * (size_t)prev, xyz + 3 * (size_t)v, d);
                dp = sqrt(dot3(d, d));
            }
            double sum = dn + dp;
            if (sum > 0.0 && isfinite(sum)) {
                wn = dp / sum;
                wp = dn / sum;
            }
            row_entry b[2] = {{next, wn}, {prev, wp}};
            emit_sorted(&r->interp, &at_i, b, 2);
        } else if (!both || sparse) {
            emit_sorted(&r->interp, &at_i, row, n); /* the same entries the copy gives */
        } else {
            for (uint32_t i = 0; i < n; i++) {
                r->interp.nbr[at_i + i] = r->smooth.nbr[first + i];
                r->interp.w[at_i + i] = r->smooth.w[first + i];
            }
            at_i += n;
        }
    }
    r->interp.start[V] = at_i;
rows_done:
    /* the scratch first: the trims below may move the rows (a context's realloc) */
    rpl_free(mem, fl.opp);
    rpl_free(mem, fl.usable);
    rpl_free(mem, fl.coef);
    rpl_free(mem, slot);
    rpl_free(mem, row);
    rpl_free(mem, corner);
    if (both) {
        r->smooth.start[V] = at_s;
        rows_trim(mem, &r->smooth, V);
    }
    if (!exact)
        rows_trim(mem, &r->interp, V);
    return RPL_OK;
}
