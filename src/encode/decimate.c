/* Multilevel hierarchy by greedy half-edge collapses with subset placement; decimate.h and
 * docs/pyramid.md ("Hierarchy") give the cost, the rules and the reasons for the defaults.
 *
 * Outline. Level 0 is the input. For each level k: its topology (rpl_topology, rebuilt per
 * level) gives valences and non-manifold flags; an editable copy of its triangles
 * (rpl_wmesh) takes the collapses; a min-heap holds each removable vertex's cheapest valid
 * collapse. Collapses are applied cheapest first until the level has lost its quota of
 * vertices or no valid collapse is left; the surviving vertices are the next level, each
 * one's cluster the vertices merged into it, and common/hierarchy.c derives the next level
 * from those parents (the same routine the decoder uses).
 *
 * Quadrics live per level-k vertex: the sum over the M_0 vertices of its cluster (so over
 * all levels below) of their planar + boundary + vertex quadrics. A collapse v -> u merges
 * v's into u's.
 *
 * Heap discipline: an entry (cost, v, u, stamp) is a hint. A vertex's stamp is bumped
 * whenever its entry is recomputed, so older entries are skipped; a popped current entry is
 * re-evaluated and applied only when the re-evaluation gives the same target at the same
 * cost (the checks depend on the 2-ring, which the refresh after a collapse, over the
 * survivor's 1-ring, does not cover). When the heap runs dry a fresh sweep re-evaluates
 * every vertex, so a level stops only when no valid collapse is left (or after
 * MAX_SWEEPS sweeps without reaching the quota).
 *
 * Determinism: every loop runs in index or list order (lists depend only on the sequence of
 * operations), the heap order is a strict total order on (cost, v, u), and the arithmetic
 * is double in a fixed order without FMA. The same mesh and parameters give the same
 * hierarchy.
 */
#include "encode/decimate.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/avx2_inline.h"
#include "common/diag.h"
#include "common/kernels.h"
#include "common/topology.h"
#include "common/vec3.h"
#include "encode/heap.h"
#include "encode/quadric.h"
#include "encode/wmesh.h"

#define NONE UINT32_MAX
/* Sweeps per level (see run_level) after which a level that keeps progressing only slowly
 * gives up on its quota: bounds the work on pathological meshes. */
#define MAX_SWEEPS 4
/* Triangle quality from which on the shape penalty is zero (an isosceles right triangle
 * has 0.87, a 1:4 right triangle 0.38). */
#define QUALITY_GOOD 0.5

void rpl_decimate_default_params(rpl_decimate_params *p)
{
    p->remove_fraction = 0.75;
    p->min_vertices = 32;
    p->max_levels = 32;
    p->vertex_weight = 1.0;
    p->boundary_weight = 100.0;
    p->min_aspect = 0.2;
    p->corner_angle_deg = 120.0;
    p->max_valence = 16;
    p->min_normal_cos = 0.2;
    p->quality_weight = 1.0;
    p->per_component = 1;
    p->facing = 0;
}

/* Per level-k vertex state. */
enum {
    VS_ALIVE = 1,                    /* not merged into another vertex yet */
    VS_LOCKED = RPL_LOCK_KEEP,       /* never removed (may absorb others unless VS_NOTARGET) */
    VS_NOTARGET = RPL_LOCK_NOTARGET, /* never takes part in a collapse: non-manifold */
};

typedef struct dctx {
    const rpl_decimate_params *p;
    rpl_decimate_stats *stats;
    const double *P;     /* 3*n0 centred input positions (reference frame) */
    const double *VN;    /* 3*n0 unit area-weighted input vertex normals (0 if undefined) */
    const uint32_t *vid; /* the level's vid */
    rpl_wmesh w;
    uint8_t *vs;         /* n: VS_* */
    uint32_t *into;      /* n: the vertex it was merged into, NONE while alive */
    rpl_quadric *Q;      /* n: cluster quadrics (the array holds n0 entries) */
    uint32_t *stamp;     /* n: version of each vertex's heap entry */
    uint32_t *markv, *cntv, *marku, *cntu; /* n: neighbour sets of v and u, with counts */
    uint32_t tokv, toku; /* current stamps of markv / marku (separate, so that a wrap of one
                            never clears the other while it is in use) */
    uint32_t *nbr;       /* n: v's neighbours (eval) */
    rpl_cand *cands;     /* n: v's candidate collapses, sorted (eval) */
    uint32_t *ring;      /* n: the survivor's neighbours (refresh) */
    rpl_cand_heap heap;
    uint32_t *vcomp;     /* n: the level's component of each vertex (NONE: in none) */
    uint32_t *ctarget;   /* per component: removals still allowed in this level */
    double area;         /* mean triangle area of the input: the scale of length^2 terms */
    double qmin;         /* collapse_ok's worst new triangle quality, for the penalty */
} dctx;

static inline const double *pos(const dctx *D, uint32_t x)
{
    return D->P + 3 * (size_t)D->vid[x];
}

static inline const double *normal(const dctx *D, uint32_t x)
{
    return D->VN + 3 * (size_t)D->vid[x];
}

/* A fresh stamp for a marker array: marks equal to it are the current set. On wrap-around
 * the array is cleared, so no stale mark can equal a new stamp. */
static uint32_t new_token(uint32_t *tok, uint32_t *mark, uint32_t n)
{
    if (++*tok == 0) {
        memset(mark, 0, (size_t)n * sizeof *mark);
        *tok = 1;
    }
    return *tok;
}

/* Twice the area times 2 sqrt 3 over the sum of squared edge lengths: 4 sqrt(3) area /
 * sum(e^2), 1 for an equilateral triangle, 0 for a degenerate one. */
double rpl_decimate_quality(const double *p0, const double *p1, const double *p2)
{
    double e0[3], e1[3], e2[3], n[3];
    sub3(p1, p0, e0);
    sub3(p2, p0, e1);
    sub3(p2, p1, e2);
    cross3(e0, e1, n);
    double s = dot3(e0, e0) + dot3(e1, e1) + dot3(e2, e2);
    if (!(s > 0.0))
        return 0.0;
    return 3.4641016151377544 * sqrt(dot3(n, n)) / s;
}

/* The worst quality among v's triangles, cached in *q (-1: not computed yet). */
static double worst_quality(const dctx *D, uint32_t v, double *q)
{
    if (*q >= 0.0)
        return *q;
    const rpl_wmesh *w = &D->w;
    const double *pv = pos(D, v);
    double m = 2.0;
    for (uint32_t c = w->head[v]; c != NONE; c = w->cnext[c]) {
        uint32_t a, b;
        rpl_wmesh_others(w, c, &a, &b);
        double x = rpl_decimate_quality(pv, pos(D, a), pos(D, b));
        if (x < m)
            m = x;
    }
    *q = m;
    return m;
}

/* Is the collapse v -> u valid? v's neighbours carry markv == tv with cntv = the number of
 * v's triangles holding them; nv is v's valence, vb whether v is on a boundary, *qold the
 * worst quality among v's triangles or -1 when not computed yet (see worst_quality).
 * Counts the reason of a refusal in the stats. Uses marku (markv must stay intact). */
static int collapse_ok(dctx *D, uint32_t v, uint32_t u, uint32_t tv, uint32_t nv, int vb,
                       double *qold)
{
    const rpl_wmesh *w = &D->w;
    rpl_decimate_stats *st = D->stats;
    uint32_t ce = D->cntv[u]; /* triangles on the edge uv: 1 boundary, 2 interior */

    /* Boundary rules: a boundary vertex moves only along a boundary edge (into a boundary
     * neighbour); an interior edge between two boundary vertices is refused (it would pinch
     * the surface): with v interior that cannot happen, with v on a boundary the first rule
     * already demands a boundary edge. */
    if (ce > 2 || (vb && ce != 1)) {
        st->rejected_link++;
        return 0;
    }
    uint32_t opp[2] = {NONE, NONE}, k = 0;
    for (uint32_t c = w->head[v]; c != NONE; c = w->cnext[c]) {
        uint32_t a, b;
        rpl_wmesh_others(w, c, &a, &b);
        if (k < 2 && (a == u || b == u))
            opp[k++] = a == u ? b : a;
    }
    if (k != ce || (ce == 2 && opp[0] == opp[1])) {
        st->rejected_link++;
        return 0;
    }

    /* Valence: u gets the union of both rings minus u, v and the ce shared opposite
     * vertices (the link condition below makes those the only shared ones); each opposite
     * vertex loses one neighbour. Interior vertices keep 3, boundary vertices 2 (below
     * that they are degenerate: a tetrahedron collapsing into a doubled triangle is caught
     * here). The cap applies to increases only, so inputs with larger valences (poles of
     * UV spheres) can still be decimated around them. */
    uint32_t du = w->deg[u], dnew = du + nv - 2 - ce;
    int ub = du != w->ntri[u];
    if (dnew < (ub ? 2u : 3u) || (dnew > D->p->max_valence && dnew > du)) {
        st->rejected_valence++;
        return 0;
    }
    for (uint32_t j = 0; j < ce; j++) {
        uint32_t x = opp[j], dx = w->deg[x];
        if (dx - 1 < (dx != w->ntri[x] ? 2u : 3u)) {
            st->rejected_valence++;
            return 0;
        }
    }

    /* Link condition (Dey et al. 1999): the common neighbours of u and v are exactly the
     * vertices opposite the edge. Also refused: an isolated triangle (edge uv on the
     * boundary and both other edges of its triangle too), which would vanish. */
    uint32_t tu = new_token(&D->toku, D->marku, w->n), common = 0;
    for (uint32_t c = w->head[u]; c != NONE; c = w->cnext[c]) {
        uint32_t ab[2];
        rpl_wmesh_others(w, c, &ab[0], &ab[1]);
        for (int i = 0; i < 2; i++) {
            uint32_t x = ab[i];
            if (D->marku[x] != tu) {
                D->marku[x] = tu;
                D->cntu[x] = 0;
                common += D->markv[x] == tv && x != v;
            }
            D->cntu[x]++;
        }
    }
    if (common != ce || (ce == 1 && D->cntv[opp[0]] == 1 && D->cntu[opp[0]] == 1)) {
        st->rejected_link++;
        return 0;
    }

    /* Geometry, at the reference positions: each triangle of v that survives, (v, a, b) ->
     * (u, a, b), must keep a non-degenerate area, turn its normal by less than
     * acos(min_normal_cos), and face the way the input surface faces at its corners (a
     * positive dot product with the sum of their unit input vertex normals: the per-step
     * limit alone lets a triangle turn over in several steps); and the collapse may not
     * create a triangle of quality below min_aspect unless it improves on the worst
     * triangle it replaces. */
    const double *pv = pos(D, v), *pu = pos(D, u);
    double qmin = 2.0;
    for (uint32_t c = w->head[v]; c != NONE; c = w->cnext[c]) {
        uint32_t a, b;
        rpl_wmesh_others(w, c, &a, &b);
        if (a == u || b == u)
            continue;
        const double *pa = pos(D, a), *pb = pos(D, b);
        double ea[3], eb[3], n0[3], n1[3];
        sub3(pa, pv, ea);
        sub3(pb, pv, eb);
        cross3(ea, eb, n0);
        sub3(pa, pu, ea);
        sub3(pb, pu, eb);
        cross3(ea, eb, n1);
        double l0 = dot3(n0, n0), l1 = dot3(n1, n1);
        const double *na = normal(D, a), *nb = normal(D, b), *nu = normal(D, u);
        double ref[3] = {na[0] + nb[0] + nu[0], na[1] + nb[1] + nu[1], na[2] + nb[2] + nu[2]};
        if (!(l1 > 0.0) || (l0 > 0.0 && !(dot3(n0, n1) > D->p->min_normal_cos * sqrt(l0 * l1))) ||
            (D->p->facing && !(dot3(n1, ref) > 0.0))) {
            st->rejected_flip++;
            return 0;
        }
        double q = rpl_decimate_quality(pu, pa, pb);
        if (q < qmin)
            qmin = q;
    }
    if (qmin < D->p->min_aspect && qmin < worst_quality(D, v, qold)) {
        st->rejected_aspect++;
        return 0;
    }
    D->qmin = qmin;
    return 1;
}

/* v's cheapest valid collapse into *out (stamp not set); 0 when v has none or may not be
 * removed. */
static int eval_vertex(dctx *D, uint32_t v, rpl_cand *out)
{
    uint8_t s = D->vs[v];
    if (!(s & VS_ALIVE) || (s & (VS_LOCKED | VS_NOTARGET)) ||
        D->vcomp[v] == NONE || !D->ctarget[D->vcomp[v]])
        return 0;
    const rpl_wmesh *w = &D->w;
    if (w->head[v] == NONE)
        return 0;
    uint32_t tv = new_token(&D->tokv, D->markv, w->n), nv = 0;
    const double *pv = pos(D, v);
    for (uint32_t c = w->head[v]; c != NONE; c = w->cnext[c]) {
        uint32_t ab[2];
        rpl_wmesh_others(w, c, &ab[0], &ab[1]);
        for (int i = 0; i < 2; i++) {
            uint32_t x = ab[i];
            if (D->markv[x] != tv) {
                D->markv[x] = tv;
                D->cntv[x] = 0;
                D->nbr[nv++] = x;
            }
            D->cntv[x]++;
        }
    }
    /* Every target would get at least nv - 4 + its valence > max_valence neighbours: v
     * cannot go (a high-valence pole keeps until its ring has been thinned). */
    if (nv > 4 && nv - 4 > D->p->max_valence) {
        D->stats->rejected_valence++;
        return 0;
    }
    int vb = nv != w->ntri[v];
    double qold = -1.0; /* worst quality of v's triangles, computed when first needed */
    /* Base costs E(A u B)(x_u) - E(A)(x_u) - E(B)(x_v) = Q_B(x_u) - Q_B(x_v) (B = v's
     * cluster) of every target, sorted by (cost, u) (insertion sort: rings are short), then
     * validated cheapest first. The shape penalty is never negative, so once a valid
     * candidate's penalised cost is at most the next base cost, nothing later can win. */
    double ev = rpl_quadric_eval(&D->Q[v], pv);
    uint32_t nc = 0;
    for (uint32_t i = 0; i < nv; i++) {
        uint32_t u = D->nbr[i];
        if (D->vs[u] & VS_NOTARGET)
            continue;
        rpl_cand c = {rpl_quadric_eval(&D->Q[v], pos(D, u)) - ev, v, u, 0};
        if (isnan(c.cost))
            continue;
        uint32_t j = nc++;
        while (j > 0 && rpl_cand_before(&c, &D->cands[j - 1])) {
            D->cands[j] = D->cands[j - 1];
            j--;
        }
        D->cands[j] = c;
    }
    int found = 0;
    rpl_cand best = {0.0, v, NONE, 0};
    for (uint32_t i = 0; i < nc; i++) {
        rpl_cand c = D->cands[i];
        if (found && !rpl_cand_before(&c, &best))
            break;
        if (!collapse_ok(D, v, c.u, tv, nv, vb, &qold))
            continue;
        /* The shape penalty: up to quality_weight times the length term of moving v by
         * |x_u - x_v|, growing as the worst new triangle falls below QUALITY_GOOD. */
        if (D->qmin < QUALITY_GOOD && D->p->quality_weight > 0.0) {
            double d[3];
            sub3(pos(D, c.u), pv, d);
            c.cost += D->p->quality_weight * D->area * dot3(d, d) *
                      ((QUALITY_GOOD - D->qmin) / QUALITY_GOOD);
        }
        if (!found || rpl_cand_before(&c, &best)) {
            best = c;
            found = 1;
        }
    }
    if (found)
        *out = best;
    return found;
}

/* Recomputes v's heap entry (invalidating older ones). -1 when out of memory. */
static int refresh(dctx *D, uint32_t v)
{
    D->stamp[v]++;
    rpl_cand c;
    if (!eval_vertex(D, v, &c))
        return 0;
    c.stamp = D->stamp[v];
    return rpl_cand_heap_push(&D->heap, &c);
}

/* Applies v -> u and refreshes the entries of u and its new 1-ring. */
static int perform(dctx *D, uint32_t v, uint32_t u)
{
    rpl_wmesh *w = &D->w;
    rpl_wmesh_collapse(w, v, u);
    rpl_quadric_add(&D->Q[u], &D->Q[v]);
    D->ctarget[D->vcomp[v]]--; /* eval_vertex() made sure it was not 0 */
    D->into[v] = u;
    D->vs[v] &= (uint8_t)~VS_ALIVE;
    D->stamp[v]++;
    D->stats->collapses++;

    uint32_t t = new_token(&D->tokv, D->markv, w->n), nr = 0;
    for (uint32_t c = w->head[u]; c != NONE; c = w->cnext[c]) {
        uint32_t ab[2];
        rpl_wmesh_others(w, c, &ab[0], &ab[1]);
        for (int i = 0; i < 2; i++)
            if (D->markv[ab[i]] != t) {
                D->markv[ab[i]] = t;
                D->ring[nr++] = ab[i];
            }
    }
    if (refresh(D, u))
        return -1;
    for (uint32_t i = 0; i < nr; i++)
        if (refresh(D, D->ring[i]))
            return -1;
    return 0;
}

/* The greedy loop of one level: removes up to target vertices, cheapest valid collapse
 * first. A sweep (re-)evaluates every vertex and drains the heap; further sweeps run while
 * the quota is not met and the last sweep made progress (a collapse can make collapses
 * valid two rings away, which the refresh does not see), at most MAX_SWEEPS. Returns the
 * number removed, or -1 when out of memory. */
static int64_t run_level(dctx *D, uint32_t target)
{
    uint32_t n = D->w.n, removed = 0;
    for (int sweep = 0; sweep < MAX_SWEEPS && removed < target; sweep++) {
        rpl_cand_heap_clear(&D->heap);
        for (uint32_t v = 0; v < n; v++)
            if (refresh(D, v))
                return -1;
        uint32_t progress = 0;
        rpl_cand e, c;
        while (removed < target && rpl_cand_heap_pop(&D->heap, &e) == 0) {
            if (e.stamp != D->stamp[e.v])
                continue;
            D->stamp[e.v]++;
            if (!eval_vertex(D, e.v, &c))
                continue;
            if (c.u != e.u || c.cost != e.cost) {
                /* stale: the 2-ring changed since the entry was made */
                c.stamp = D->stamp[e.v];
                if (rpl_cand_heap_push(&D->heap, &c))
                    return -1;
                continue;
            }
            if (perform(D, e.v, e.u))
                return -1;
            removed++;
            progress++;
        }
        if (!progress)
            break;
    }
    return removed;
}

/* Boundary corners, non-manifold and unreferenced vertices of the input: VS_* bits per
 * original vertex. cos_corner: the cosine of corner_angle_deg. */
static uint32_t input_locks(const rpl_topology *t, const double *P, double cos_corner,
                            uint8_t *lock);

uint32_t rpl_decimate_locks(const rpl_topology *t, const double *P, const rpl_decimate_params *p,
                            uint8_t *lock)
{
    return input_locks(t, P, cos(p->corner_angle_deg * (3.14159265358979323846 / 180.0)),
                       lock);
}

static uint32_t input_locks(const rpl_topology *t, const double *P, double cos_corner,
                            uint8_t *lock)
{
    uint32_t nl = 0;
    for (uint32_t v = 0; v < t->nverts; v++) {
        uint8_t f = t->vflags[v], l = 0;
        if (f & RPL_VF_NONMANIFOLD)
            l = VS_LOCKED | VS_NOTARGET;
        else if (f & RPL_VF_UNREFERENCED)
            l = VS_LOCKED;
        else if (f & RPL_VF_BOUNDARY) {
            uint32_t next, prev;
            if (rpl_topology_boundary_neighbours(t, v, &next, &prev)) {
                double d1[3], d2[3];
                sub3(P + 3 * (size_t)v, P + 3 * (size_t)prev, d1);
                sub3(P + 3 * (size_t)next, P + 3 * (size_t)v, d2);
                double l1 = dot3(d1, d1), l2 = dot3(d2, d2);
                /* the turn between the arriving and the leaving boundary edge; a zero-length
                 * edge has no direction, so its end is kept as a corner */
                if (!(l1 > 0.0 && l2 > 0.0) || dot3(d1, d2) < cos_corner * sqrt(l1 * l2))
                    l = VS_LOCKED;
            }
        }
        lock[v] = l;
        nl += l != 0;
    }
    return nl;
}

/* Unit area-weighted vertex normals of the input (the normalised sum of the cross products of
 * a vertex's triangles); a vertex without a defined normal gets 0. */
static void normals_c(const uint32_t *tris, uint32_t ntris, uint32_t nverts, const double *P,
                      double *VN)
{
    memset(VN, 0, 3 * (size_t)nverts * sizeof *VN);
    for (uint32_t s = 0; s < ntris; s++) {
        const uint32_t *tr = tris + 3 * (size_t)s;
        double e1[3], e2[3], n[3];
        sub3(P + 3 * (size_t)tr[1], P + 3 * (size_t)tr[0], e1);
        sub3(P + 3 * (size_t)tr[2], P + 3 * (size_t)tr[0], e2);
        cross3(e1, e2, n);
        for (int c = 0; c < 3; c++)
            for (int i = 0; i < 3; i++)
                VN[3 * (size_t)tr[c] + i] += n[i];
    }
    for (uint32_t v = 0; v < nverts; v++) {
        double *x = VN + 3 * (size_t)v, l = sqrt(dot3(x, x));
        if (l > 0.0) {
            x[0] /= l;
            x[1] /= l;
            x[2] /= l;
        }
    }
}

#if RPL_KERNELS_AVX2
/* normals_c() with a vertex's 3 doubles as one masked vector (lanes x, y, z; the fourth never
 * read or written): per triangle the same differences and cross product
 * (a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0) from lane rotations, added to its corners in
 * the same order; each length sqrt((x x + y y) + z z) and three IEEE quotients. */
__attribute__((target("avx2"))) static void normals_avx2(const uint32_t *tris, uint32_t ntris,
                                                         uint32_t nverts, const double *P,
                                                         double *VN)
{
    const __m256i m3 = _mm256_set_epi64x(0, -1, -1, -1);
    memset(VN, 0, 3 * (size_t)nverts * sizeof *VN);
    for (uint32_t s = 0; s < ntris; s++) {
        const uint32_t *tr = tris + 3 * (size_t)s;
        const __m256d p0 = _mm256_maskload_pd(P + 3 * (size_t)tr[0], m3),
                      p1 = _mm256_maskload_pd(P + 3 * (size_t)tr[1], m3),
                      p2 = _mm256_maskload_pd(P + 3 * (size_t)tr[2], m3);
        const __m256d n = rpl_avx2_tri_normal(p0, p1, p2);
        for (int c = 0; c < 3; c++) {
            double *x = VN + 3 * (size_t)tr[c];
            _mm256_maskstore_pd(x, m3, _mm256_add_pd(_mm256_maskload_pd(x, m3), n));
        }
    }
    for (uint32_t v = 0; v < nverts; v++) {
        double *x = VN + 3 * (size_t)v;
        const __m256d n = _mm256_maskload_pd(x, m3);
        const double l = sqrt(rpl_avx2_dot3(n, n));
        if (l > 0.0)
            _mm256_maskstore_pd(x, m3, _mm256_div_pd(n, _mm256_set1_pd(l)));
    }
}
#endif

void rpl_decimate_normals_with(unsigned flags, const uint32_t *tris, uint32_t ntris,
                               uint32_t nverts, const double *P, double *VN)
{
#if RPL_KERNELS_AVX2
    if (flags & rpl_cpu_flags() & RPL_CPU_AVX2) {
        normals_avx2(tris, ntris, nverts, P, VN);
        return;
    }
#endif
    (void)flags;
    normals_c(tris, ntris, nverts, P, VN);
}

void rpl_decimate_normals(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                          const double *P, double *VN)
{
    rpl_decimate_normals_with(RPL_CPU_ALL, tris, ntris, nverts, P, VN);
}

/* Triangle s's boundary constraint quadrics (rpl_decimate_quadrics()): for each of its edges
 * that is on the boundary, to both ends. */
static void boundary_quadrics(const rpl_topology *t, const uint32_t *tr, uint32_t s,
                              const double *P, const rpl_decimate_params *p, rpl_quadric *Q)
{
    for (int c = 0; c < 3; c++) {
        uint32_t e = t->tri_edge[3 * (size_t)s + c];
        if (t->edge_ntris[e] != 1)
            continue;
        const double *p0 = P + 3 * (size_t)tr[c], *p1 = P + 3 * (size_t)tr[(c + 1) % 3],
                     *p2 = P + 3 * (size_t)tr[(c + 2) % 3];
        double e1[3], e2[3], fn[3];
        sub3(p1, p0, e1);
        sub3(p2, p0, e2);
        cross3(e1, e2, fn);
        rpl_quadric b;
        memset(&b, 0, sizeof b);
        if (rpl_quadric_add_boundary(&b, p0, p1, fn, p->boundary_weight) == 0) {
            rpl_quadric_add(&Q[tr[c]], &b);
            rpl_quadric_add(&Q[tr[(c + 1) % 3]], &b);
        }
    }
}

/* The face quadrics' loop: the triangles' area sum into *area, their count into *nt. */
static void faces_c(const rpl_topology *t, const uint32_t *tris, uint32_t ntris,
                    const double *P, const rpl_decimate_params *p, rpl_quadric *Q,
                    double *area, uint32_t *nt)
{
    for (uint32_t s = 0; s < ntris; s++) {
        const uint32_t *tr = tris + 3 * (size_t)s;
        rpl_quadric f;
        memset(&f, 0, sizeof f);
        double a = rpl_quadric_add_face(&f, P + 3 * (size_t)tr[0], P + 3 * (size_t)tr[1],
                                        P + 3 * (size_t)tr[2]);
        *area += a;
        (*nt)++;
        for (int c = 0; c < 3; c++)
            rpl_quadric_add(&Q[tr[c]], &f);
        boundary_quadrics(t, tr, s, P, p, Q);
    }
}

#if RPL_KERNELS_AVX2
_Static_assert(sizeof(rpl_quadric) == 10 * sizeof(double), "rpl_quadric: 10 doubles, no padding");

/* faces_c() with rpl_quadric_add_face()'s arithmetic in vectors, each value the same IEEE
 * operations on the same operands: e1 = p1 - p0, e2 = p2 - p0, n = e1 x e2 (lane rotations),
 * len = sqrt((n0 n0 + n1 n1) + n2 n2), n / len, d = -((n0 p0 + n1 p1) + n2 p2), the area
 * 0.5 len, then rpl_quadric_add_plane()'s ten products w n_i n_j, w n_i d, (w d) d (w the
 * area) as three vectors in the struct's order (a00 a01 a02 a11 | a12 a22 b0 b1 | b2 c),
 * each 0 + the product as the zeroed face quadric's sums are, added to the corners' quadrics
 * in the same order. A triangle of no area adds the zero quadric, as faces_c() does. */
__attribute__((target("avx2"))) static void faces_avx2(const rpl_topology *t,
                                                       const uint32_t *tris, uint32_t ntris,
                                                       const double *P,
                                                       const rpl_decimate_params *p,
                                                       rpl_quadric *Q, double *area,
                                                       uint32_t *nt)
{
    const __m256i m3 = _mm256_set_epi64x(0, -1, -1, -1);
    const __m256d zero = _mm256_setzero_pd();
    const __m128d zero2 = _mm_setzero_pd();
    for (uint32_t s = 0; s < ntris; s++) {
        const uint32_t *tr = tris + 3 * (size_t)s;
        const double *q0 = P + 3 * (size_t)tr[0];
        const __m256d p0 = _mm256_maskload_pd(q0, m3),
                      p1 = _mm256_maskload_pd(P + 3 * (size_t)tr[1], m3),
                      p2 = _mm256_maskload_pd(P + 3 * (size_t)tr[2], m3);
        __m256d n = rpl_avx2_tri_normal(p0, p1, p2);
        const double len = sqrt(rpl_avx2_dot3(n, n));
        __m256d fa = zero, fb = zero;
        __m128d fc = zero2;
        double ar = 0.0;
        if (len > 0.0) {
            n = _mm256_div_pd(n, _mm256_set1_pd(len));
            const double d = -rpl_avx2_dot3(n, p0);
            ar = 0.5 * len;
            const __m256d w = _mm256_set1_pd(ar), vd = _mm256_set1_pd(d);
            const __m256d wn = _mm256_mul_pd(w, n); /* (w n0, w n1, w n2, 0) */
            /* a00 a01 a02 a11: (wn0 wn0 wn0 wn1) (n0 n1 n2 n1) */
            const __m256d pa = _mm256_mul_pd(_mm256_permute4x64_pd(wn, 0x40),
                                             _mm256_permute4x64_pd(n, 0x64));
            /* a12 a22 b0 b1: (wn1 wn2 wn0 wn1) (n2 n2 d d) */
            const __m256d nd = _mm256_blend_pd(_mm256_permute4x64_pd(n, 0x0A), vd, 0xC);
            const __m256d pb = _mm256_mul_pd(_mm256_permute4x64_pd(wn, 0x49), nd);
            /* b2 c: (wn2, w d) (d, d) */
            const __m128d wd = _mm_mul_sd(_mm256_castpd256_pd128(w), _mm256_castpd256_pd128(vd));
            const __m128d pc = _mm_mul_pd(_mm_unpacklo_pd(_mm256_extractf128_pd(wn, 1), wd),
                                          _mm256_castpd256_pd128(vd));
            fa = _mm256_add_pd(zero, pa);
            fb = _mm256_add_pd(zero, pb);
            fc = _mm_add_pd(zero2, pc);
        }
        *area += ar;
        (*nt)++;
        for (int c = 0; c < 3; c++) {
            double *q = (double *)&Q[tr[c]];
            _mm256_storeu_pd(q, _mm256_add_pd(_mm256_loadu_pd(q), fa));
            _mm256_storeu_pd(q + 4, _mm256_add_pd(_mm256_loadu_pd(q + 4), fb));
            _mm_storeu_pd(q + 8, _mm_add_pd(_mm_loadu_pd(q + 8), fc));
        }
        const uint32_t *te = t->tri_edge + 3 * (size_t)s;
        if (t->edge_ntris[te[0]] == 1 || t->edge_ntris[te[1]] == 1 || t->edge_ntris[te[2]] == 1)
            boundary_quadrics(t, tr, s, P, p, Q);
    }
}
#endif

/* The per-vertex quadrics of the input (centred positions P): area-weighted face quadrics
 * in full to each corner, boundary constraint quadrics (weight boundary_weight * length^2)
 * to both ends of each boundary edge, and the vertex quadric with weight vertex_weight *
 * mean triangle area (so that vertex_weight is scale-free: both terms are length^4).
 * Returns that mean area. */
double rpl_decimate_quadrics_with(unsigned flags, const rpl_topology *t, const uint32_t *tris,
                                  uint32_t ntris, const double *P, const rpl_decimate_params *p,
                                  double diag2, rpl_quadric *Q)
{
    memset(Q, 0, (size_t)t->nverts * sizeof *Q);
    double area = 0.0;
    uint32_t nt = 0;
#if RPL_KERNELS_AVX2
    if (flags & rpl_cpu_flags() & RPL_CPU_AVX2)
        faces_avx2(t, tris, ntris, P, p, Q, &area, &nt);
    else
#endif
        faces_c(t, tris, ntris, P, p, Q, &area, &nt);
    (void)flags;
    /* mean triangle area; a mesh of zero-area triangles falls back on the bounding box */
    double mean = nt && area > 0.0 ? area / nt : (diag2 > 0.0 ? diag2 : 1.0);
    double wv = p->vertex_weight * mean;
    if (wv > 0.0)
        for (uint32_t v = 0; v < t->nverts; v++)
            rpl_quadric_add_point(&Q[v], P + 3 * (size_t)v, wv);
    return mean;
}

double rpl_decimate_quadrics(const rpl_topology *t, const uint32_t *tris, uint32_t ntris,
                             const double *P, const rpl_decimate_params *p, double diag2,
                             rpl_quadric *Q)
{
    return rpl_decimate_quadrics_with(RPL_CPU_ALL, t, tris, ntris, P, p, diag2, Q);
}

/* Centred positions: the quadrics' constant terms then stay small (less cancellation in
 * Q(p)) on meshes far from the origin. Centre: the bounding-box midpoint. */
static double center_c(const float *xyz, uint32_t nverts, double *P)
{
    size_t n0 = nverts;
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    if (n0)
        for (int c = 0; c < 3; c++)
            lo[c] = hi[c] = xyz[c];
    for (size_t v = 1; v < n0; v++)
        for (int c = 0; c < 3; c++) {
            const double x = xyz[3 * v + c];
            lo[c] = x < lo[c] ? x : lo[c];
            hi[c] = x > hi[c] ? x : hi[c];
        }
    double mid[3], diag2 = 0.0;
    for (int c = 0; c < 3; c++) {
        mid[c] = 0.5 * (lo[c] + hi[c]);
        diag2 += (hi[c] - lo[c]) * (hi[c] - lo[c]);
    }
    for (size_t v = 0; v < n0; v++)
        for (int c = 0; c < 3; c++)
            P[3 * v + c] = (double)xyz[3 * v + c] - mid[c];
    return diag2;
}

#if RPL_KERNELS_AVX2
/* center_c() a vertex to a vector: min_pd(x, lo) is x < lo ? x : lo and max_pd(x, hi)
 * x > hi ? x : hi lane by lane, as the reference's comparisons; the midpoint, the diagonal
 * and the differences the same operations. */
__attribute__((target("avx2"))) static double center_avx2(const float *xyz, uint32_t nverts,
                                                         double *P)
{
    if (!nverts)
        return center_c(xyz, nverts, P);
    const __m256i m3 = _mm256_set_epi64x(0, -1, -1, -1);
    __m256d lo = rpl_avx2_load3f(xyz), hi = lo;
    for (size_t v = 1; v < nverts; v++) {
        const __m256d x = rpl_avx2_load3f(xyz + 3 * v);
        lo = _mm256_min_pd(x, lo);
        hi = _mm256_max_pd(x, hi);
    }
    double l[4], h[4];
    _mm256_storeu_pd(l, lo);
    _mm256_storeu_pd(h, hi);
    double mid[4] = {0, 0, 0, 0}, diag2 = 0.0;
    for (int c = 0; c < 3; c++) {
        mid[c] = 0.5 * (l[c] + h[c]);
        diag2 += (h[c] - l[c]) * (h[c] - l[c]);
    }
    const __m256d m = _mm256_loadu_pd(mid);
    for (size_t v = 0; v + 1 < nverts; v++) /* (a full store: the next vertex's x after) */
        _mm256_storeu_pd(P + 3 * v, _mm256_sub_pd(rpl_avx2_load3f(xyz + 3 * v), m));
    _mm256_maskstore_pd(P + 3 * ((size_t)nverts - 1), m3,
                        _mm256_sub_pd(rpl_avx2_load3f(xyz + 3 * ((size_t)nverts - 1)), m));
    return diag2;
}
#endif

double rpl_decimate_center_with(unsigned flags, const float *xyz, uint32_t nverts, double *P)
{
#if RPL_KERNELS_AVX2
    if (flags & rpl_cpu_flags() & RPL_CPU_AVX2)
        return center_avx2(xyz, nverts, P);
#endif
    (void)flags;
    return center_c(xyz, nverts, P);
}

double rpl_decimate_center(const float *xyz, uint32_t nverts, double *P)
{
    return rpl_decimate_center_with(RPL_CPU_ALL, xyz, nverts, P);
}

/* Removes the coarsest level (k >= 1) of h. */
static void drop_last_level(rpl_hierarchy *h)
{
    rpl_level *c = &h->levels[h->nlevels - 1], *f = &h->levels[h->nlevels - 2];
    free(c->vid);
    free(c->tris);
    free(c->rep);
    free(c->parent);
    memset(c, 0, sizeof *c);
    free(f->parent);
    f->parent = NULL;
    h->nlevels--;
}

static int params_ok(const rpl_decimate_params *p)
{
    return p->remove_fraction > 0.0 && p->remove_fraction < 1.0 && p->max_levels >= 1 &&
           p->vertex_weight >= 0.0 && isfinite(p->vertex_weight) &&
           p->boundary_weight >= 0.0 && isfinite(p->boundary_weight) &&
           p->min_aspect >= 0.0 && p->min_aspect <= 1.0 && p->corner_angle_deg >= 0.0 &&
           p->corner_angle_deg <= 180.0 && p->max_valence >= 3 &&
           p->min_normal_cos >= -1.0 && p->min_normal_cos < 1.0 &&
           p->quality_weight >= 0.0 && isfinite(p->quality_weight) && p->per_component <= 1 &&
           p->facing <= 1;
}

static void dctx_free(dctx *D)
{
    rpl_wmesh_free(&D->w);
    free(D->vs);
    free(D->into);
    free(D->Q);
    free(D->stamp);
    free(D->markv);
    free(D->cntv);
    free(D->marku);
    free(D->cntu);
    free(D->nbr);
    free(D->cands);
    free(D->ring);
    free(D->vcomp);
    free(D->ctarget);
    rpl_cand_heap_free(&D->heap);
}

/* The vertices a level of n keeps: ceil((1 - remove_fraction) n). */
static uint32_t keep_of(const rpl_decimate_params *p, uint32_t n)
{
    return (uint32_t)ceil((1.0 - p->remove_fraction) * (double)n);
}

/* The smallest piece a component is reduced to: a tetrahedron (a closed piece's minimum; the
 * rules stop open pieces and higher genus before). */
#define MIN_PIECE 4

/* The level's quotas (D->vcomp, D->ctarget) from its topology t: per component (per_component)
 * or for the whole level, keep_of() of its vertices, never below MIN_PIECE per component;
 * none for the components marked stuck (by original index). Returns the level's total;
 * *quota_keep = what the level would keep at the quotas without that floor (the stop rule's
 * measure: for one component, exactly keep_of() of the level). */
static uint32_t level_targets(dctx *D, const rpl_topology *t, const rpl_level *L,
                              const uint8_t *stuck, uint32_t *quota_keep)
{
    const uint32_t n = L->nverts, nc = D->p->per_component ? t->ncomponents : 1;
    for (uint32_t x = 0; x < n; x++)
        D->vcomp[x] = NONE;
    for (uint32_t s = 0; s < t->ntris; s++) {
        const uint32_t c = t->tri_component[s];
        if (c != NONE)
            for (int j = 0; j < 3; j++)
                D->vcomp[t->tris[3 * (size_t)s + j]] = D->p->per_component ? c : 0;
    }
    /* ctarget counts the members first, then becomes the quota */
    memset(D->ctarget, 0, (size_t)nc * sizeof *D->ctarget);
    for (uint32_t x = 0; x < n; x++)
        if (D->vcomp[x] != NONE) {
            if (stuck[L->vid[x]])
                D->vcomp[x] = NONE;
            else
                D->ctarget[D->vcomp[x]]++;
        }
    uint32_t total = 0, members = 0, keep_sum = 0;
    for (uint32_t c = 0; c < nc; c++) {
        const uint32_t m = D->ctarget[c], keep = keep_of(D->p, m);
        const uint32_t kept = keep > MIN_PIECE ? keep : MIN_PIECE;
        members += m;
        keep_sum += keep;
        D->ctarget[c] = m > kept ? m - kept : 0;
        total += D->ctarget[c];
    }
    *quota_keep = n - members + keep_sum;
    return total;
}

int rpl_decimate(rpl_hierarchy *h, const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                 const float *xyz, const rpl_decimate_params *p, rpl_decimate_stats *stats,
                 rpl_diag *diag)
{
    if (!h)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "decimate: no hierarchy");
    memset(h, 0, sizeof *h);
    if (!p || (ntris && !tris) || (nverts && !xyz))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "decimate: missing parameters, triangles or positions");
    if (!params_ok(p))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "decimate: a parameter is out of range (remove_fraction in (0, 1), "
                        "max_levels >= 1, weights >= 0, min_aspect in [0, 1], "
                        "corner_angle_deg in [0, 180], max_valence >= 3, min_normal_cos in "
                        "[-1, 1))");
    rpl_decimate_stats local;
    if (!stats)
        stats = &local;
    memset(stats, 0, sizeof *stats);
    for (size_t i = 0; i < 3 * (size_t)ntris; i++)
        if (tris[i] >= nverts) {
            rpl_place at = {-1, -1, -1, -1, (int64_t)tris[i]};
            return rpl_fail(diag, RPL_ERR_RANGE, at,
                            "decimate: triangle %zu: vertex %u out of range (%u vertices)",
                            i / 3, tris[i], nverts);
        }
    for (size_t i = 0; i < 3 * (size_t)nverts; i++)
        if (!isfinite(xyz[i])) {
            rpl_place at = {-1, -1, -1, -1, (int64_t)(i / 3)};
            return rpl_fail(diag, RPL_ERR_NONFINITE, at,
                            "decimate: vertex %zu: coordinate is NaN or infinite", i / 3);
        }

    int st = rpl_hierarchy_init(h, NULL, tris, ntris, nverts);
    if (st)
        return rpl_fail(diag, st, RPL_NOWHERE, "decimate: %s", rpl_strerror(st));
    const rpl_level *L0 = &h->levels[0];
    rpl_topology t0, tk;
    memset(&tk, 0, sizeof tk);
    st = rpl_topology_build(&t0, NULL, L0->tris, L0->ntris, nverts, NULL);
    if (st) {
        rpl_hierarchy_free(h);
        return rpl_fail(diag, st, RPL_NOWHERE, "decimate: topology: %s", rpl_strerror(st));
    }

    dctx D;
    memset(&D, 0, sizeof D);
    D.p = p;
    D.stats = stats;
    size_t n0 = nverts;
    double *P = malloc((n0 ? n0 : 1) * 3 * sizeof *P);
    double *VN = malloc((n0 ? n0 : 1) * 3 * sizeof *VN);
    uint8_t *lock = malloc(n0 ? n0 : 1);
    uint32_t *lab = malloc((n0 ? n0 : 1) * sizeof *lab);
    D.vs = malloc(n0 ? n0 : 1);
    D.into = malloc((n0 ? n0 : 1) * sizeof *D.into);
    D.Q = malloc((n0 ? n0 : 1) * sizeof *D.Q);
    D.stamp = calloc(n0 ? n0 : 1, sizeof *D.stamp);
    D.markv = calloc(n0 ? n0 : 1, sizeof *D.markv);
    D.cntv = calloc(n0 ? n0 : 1, sizeof *D.cntv);
    D.marku = calloc(n0 ? n0 : 1, sizeof *D.marku);
    D.cntu = calloc(n0 ? n0 : 1, sizeof *D.cntu);
    D.nbr = malloc((n0 ? n0 : 1) * sizeof *D.nbr);
    D.cands = malloc((n0 ? n0 : 1) * sizeof *D.cands);
    D.ring = malloc((n0 ? n0 : 1) * sizeof *D.ring);
    D.vcomp = malloc((n0 ? n0 : 1) * sizeof *D.vcomp);
    D.ctarget = malloc((n0 ? n0 : 1) * sizeof *D.ctarget); /* components <= n0 / 3 */
    uint8_t *stuck = calloc(n0 ? n0 : 1, 1);
    if (!P || !VN || !lock || !lab || !D.vs || !D.into || !D.Q || !D.stamp || !D.markv || !D.cntv ||
        !D.marku || !D.cntu || !D.nbr || !D.cands || !D.ring || !D.vcomp || !D.ctarget || !stuck) {
        st = RPL_ERR_NOMEM;
        goto done;
    }

    {
        double diag2 = rpl_decimate_center(xyz, nverts, P);
        stats->locked_vertices =
            input_locks(&t0, P, cos(p->corner_angle_deg * (3.14159265358979323846 / 180.0)),
                        lock);
        D.area = rpl_decimate_quadrics(&t0, L0->tris, L0->ntris, P, p, diag2, D.Q);
    }
    rpl_decimate_normals(L0->tris, L0->ntris, nverts, P, VN);
    D.P = P;
    D.VN = VN;

    for (uint32_t k = 0; h->nlevels < p->max_levels; k++) {
        const rpl_level *L = &h->levels[k];
        uint32_t n = L->nverts;
        if (n < 2 || keep_of(p, n) >= n)
            break;
        const rpl_topology *t = &t0;
        if (k > 0) {
            rpl_topology_free(&tk);
            st = rpl_topology_build(&tk, NULL, L->tris, L->ntris, n, NULL);
            if (st)
                goto done;
            t = &tk;
            /* Defensive: the collapse rules keep these; a level that broke them is dropped
             * rather than passed on, and counted (tests demand 0). */
            if (tk.report.euler != t0.report.euler ||
                tk.report.boundary_loops != t0.report.boundary_loops ||
                tk.report.components != t0.report.components ||
                tk.report.nonmanifold_vertices != t0.report.nonmanifold_vertices) {
                drop_last_level(h);
                stats->dropped_levels++;
                break;
            }
        }
        uint32_t quota_keep;
        const uint32_t target = level_targets(&D, t, L, stuck, &quota_keep);
        if (!target || quota_keep < p->min_vertices)
            break;
        D.vid = L->vid;
        rpl_wmesh_free(&D.w);
        if (rpl_wmesh_init(&D.w, L->tris, L->ntris, n)) {
            st = RPL_ERR_NOMEM;
            goto done;
        }
        /* States: the input's locks by original index; this level's non-manifold vertices
         * take part in nothing, and their neighbours are never removed, so the closed star
         * of a non-manifold vertex never changes (the link condition only vouches for
         * manifold neighbourhoods). */
        for (uint32_t x = 0; x < n; x++) {
            D.vs[x] = (uint8_t)(VS_ALIVE | lock[L->vid[x]]);
            D.into[x] = NONE;
            if (t->vflags[x] & RPL_VF_NONMANIFOLD)
                D.vs[x] |= VS_LOCKED | VS_NOTARGET;
        }
        for (uint32_t x = 0; x < n; x++)
            if (t->vflags[x] & RPL_VF_NONMANIFOLD) {
                uint32_t nr;
                const uint32_t *r = rpl_topology_ring(t, x, &nr);
                for (uint32_t i = 0; i < nr; i++)
                    D.vs[r[i]] |= VS_LOCKED;
            }
        int64_t removed = run_level(&D, target);
        if (removed < 0) {
            st = RPL_ERR_NOMEM;
            goto done;
        }
        if (removed == 0)
            break;
        /* A piece that missed its quota has no valid collapse left (or made too little
         * progress in MAX_SWEEPS sweeps): the next level, on the same mesh, would fare no
         * better, so it takes no further part. */
        for (uint32_t x = 0; x < n; x++)
            if (D.vcomp[x] != NONE && D.ctarget[D.vcomp[x]])
                stuck[L->vid[x]] = 1;
        /* Parents: the survivor each vertex was merged into, following chains (a vertex
         * that absorbed others and was removed later) with path halving; representatives:
         * the survivors. */
        for (uint32_t x = 0; x < n; x++) {
            uint32_t r = x;
            while (D.into[r] != NONE) {
                if (D.into[D.into[r]] != NONE)
                    D.into[r] = D.into[D.into[r]];
                r = D.into[r];
            }
            lab[x] = r;
            D.vs[x] = (D.vs[x] & VS_ALIVE) ? 1 : 0; /* reused as is_rep */
        }
        st = rpl_hierarchy_push_level(h, lab, D.vs, diag);
        if (st)
            goto done;
        /* The next level's quadrics: its vertex j is level-k vertex rep[j] >= j, so the
         * forward in-place copy never overwrites one still needed. */
        const rpl_level *N = &h->levels[k + 1];
        for (uint32_t j = 0; j < N->nverts; j++)
            D.Q[j] = D.Q[N->rep[j]];
    }

done:
    rpl_topology_free(&t0);
    rpl_topology_free(&tk);
    dctx_free(&D);
    free(P);
    free(VN);
    free(lock);
    free(lab);
    free(stuck);
    if (st) {
        rpl_hierarchy_free(h);
        if (st == RPL_ERR_NOMEM)
            rpl_fail(diag, st, RPL_NOWHERE, "decimate: out of memory");
    }
    return st;
}
