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
        } else if (!both) {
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
