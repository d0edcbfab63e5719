/* Validity rules of the adapter's swaps and representative changes (adapt.c uses them to
 * accept candidates, teleport.c to seed and grow new clusters; ALGORITHMS.md §4).
 *
 * Swap validity for u: A -> B on level k (the cheap local rules; U is u as its own
 * cluster, the complex M' between "split u off A" and "merge U into B"):
 * - u is not locked, not A's representative, not non-manifold, and no cluster in its ring
 *   holds a non-manifold vertex (so non-manifold stars never change);
 * - a boundary u sits where the boundary passes from A to B (its two boundary neighbours
 *   are one in A, one in B): boundaries only slide along themselves;
 * - no pinch: around u every cluster's neighbours form one contiguous run (which also keeps
 *   A \ {u} connected: its members next to u are one chain of ring edges), and (unless
 *   params.neighbour_pinch is off) around no neighbour of u do the members of A or of B
 *   form more runs after the move than before (no pinch vertex is created). With only A
 *   and B around u the move changes no coarse triangle, and the rules below are moot;
 * - the link condition (Dey et al. 1999, with a dummy vertex for the boundary) for the
 *   edges U-A and U-B in M': both the split and the merge keep the topology;
 * - valences: A, B and the clusters opposite U-B keep at least 3 (2 on a boundary) and
 *   none rises above max_valence;
 * - geometry at the frame, for the coarse triangles that change (decimate's rules): none
 *   degenerate, none facing against the frame's vertex normals at its corners, none turning
 *   by more than acos(min_normal_cos), and the worst quality at least min_aspect unless it
 *   does not get worse;
 * - level k+2's triangles stay the same (coarser_unchanged): the clusterings of the coarser
 *   levels are valid for the level-(k+1) mesh they were made on, and they adapt in their
 *   own passes.
 * Representative change C: r -> r2: r not locked, r2 on a boundary when C has boundary
 * members, and the coarse triangles around C pass the same geometric rules on level k+1,
 * and do not flip on every coarser level where C's node is at C's position (the
 * representative chain).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/topology.h"
#include "common/vec3.h"
#include "encode/adapt_internal.h"

#define NONE UINT32_MAX
#define OMEGA (UINT32_MAX - 1) /* the dummy vertex of the link condition */

/* The runs of labels around x (ring order; cyclic unless x is on a boundary), with u
 * relabelled B: their labels into R (at most the ring length), their number into *m.
 * Returns 0 when a label in `only` (or any label when only == NULL) has two runs. */
int rpl_adapt_ring_runs(rpl_pass *p, uint32_t x, uint32_t u, uint32_t B, const uint32_t *only,
                        uint32_t *R, uint32_t *m)
{
    uint32_t d;
    const uint32_t *r = rpl_topology_ring(p->T, x, &d);
    *m = 0;
    if (d == 0)
        return 1;
    int cyc = !rpl_adapt_bnd(p, x);
    uint32_t i0 = 0;
    if (cyc) {
        uint32_t last = rpl_adapt_lab_after(p, r[d - 1], u, B);
        for (i0 = 0; i0 < d; i0++) {
            uint32_t l = rpl_adapt_lab_after(p, r[i0], u, B);
            if (l != last)
                break;
            last = l;
        }
        if (i0 == d) { /* one label all around */
            if (R)
                R[0] = last;
            *m = 1;
            return 1;
        }
    }
    uint32_t t = rpl_adapt_token(&p->a->tok1, p->a->mark1, p->a->n0);
    uint32_t prev = NONE;
    for (uint32_t s = 0; s < d; s++) {
        uint32_t l = rpl_adapt_lab_after(p, r[(i0 + s) % d], u, B);
        if (s > 0 && l == prev)
            continue;
        prev = l;
        if (!only || l == only[0] || l == only[1]) {
            if (p->a->mark1[l] == t)
                return 0;
            p->a->mark1[l] = t;
        }
        if (R)
            R[*m] = l;
        (*m)++;
    }
    return 1;
}

/* Coarse valence of cluster X once u has moved to B (X == A: without u; X == B: with u).
 * *b: whether X then has a boundary member. */
uint32_t rpl_adapt_degree_after(rpl_pass *p, uint32_t X, uint32_t u, uint32_t A, uint32_t B,
                                int *b)
{
    rpl_adapter *a = p->a;
    uint32_t t = rpl_adapt_token(&a->tok2, a->mark2, a->n0), deg = 0;
    *b = 0;
    for (int pass = 0; pass < 2; pass++) {
        uint32_t first = pass == 0 ? p->mhead[X] : (X == B && B != NONE ? u : NONE);
        for (uint32_t x = first; x != NONE; x = pass == 0 ? p->mnext[x] : NONE) {
            if (x == u && X == A && B != NONE)
                continue;
            *b |= rpl_adapt_bnd(p, x);
            uint32_t d;
            const uint32_t *r = rpl_topology_ring(p->T, x, &d);
            for (uint32_t i = 0; i < d; i++) {
                uint32_t l = rpl_adapt_lab_after(p, r[i], u, B);
                if (l != X && a->mark2[l] != t) {
                    a->mark2[l] = t;
                    deg++;
                }
            }
        }
    }
    return deg;
}

/* Link condition for the edge U-X in M' (u its own cluster U). R, m: the runs around u. */
int rpl_adapt_link_ok(rpl_pass *p, uint32_t u, uint32_t X, const uint32_t *R, uint32_t m, int ub,
                      uint32_t *opp)
{
    rpl_adapter *a = p->a;
    uint32_t i;
    for (i = 0; i < m && R[i] != X; i++)
        ;
    if (i == m)
        return 0;
    uint32_t left = (i > 0 || !ub) ? R[(i + m - 1) % m] : OMEGA;
    uint32_t right = (i + 1 < m || !ub) ? R[(i + 1) % m] : OMEGA;
    if (left == right)
        return 0; /* both sides boundary (an isolated triangle) or a fold */
    opp[0] = left;
    opp[1] = right;
    uint32_t tu = rpl_adapt_token(&a->tok2, a->mark2, a->n0);
    for (uint32_t j = 0; j < m; j++)
        a->mark2[R[j]] = tu;
    uint32_t tx = rpl_adapt_token(&a->tok3, a->mark3, a->n0), common = 0;
    int xb = 0;
    for (uint32_t x = p->mhead[X]; x != NONE; x = p->mnext[x]) {
        if (x == u)
            continue;
        xb |= rpl_adapt_bnd(p, x);
        uint32_t d;
        const uint32_t *r = rpl_topology_ring(p->T, x, &d);
        for (uint32_t j = 0; j < d; j++) {
            uint32_t y = r[j];
            if (y == u)
                continue;
            uint32_t l = p->lab[y];
            if (l != X && a->mark2[l] == tu && a->mark3[l] != tx) {
                a->mark3[l] = tx;
                common++;
            }
        }
    }
    common += ub && xb;
    return common == 2;
}

/* Geometric rules on one coarse triangle: old corners (o0, o1, o2) (NULL when it did not
 * exist), new corners n0 n1 n2 with their original indices v0 v1 v2 for the normals. */
int rpl_adapt_tri_ok(const rpl_pass *p, const double *const *o, const double *const *nw,
                     const uint32_t *vv, double *qmin)
{
    const rpl_adapter *a = p->a;
    double e1[3], e2[3], n1[3];
    sub3(nw[1], nw[0], e1);
    sub3(nw[2], nw[0], e2);
    cross3(e1, e2, n1);
    double l1 = dot3(n1, n1);
    if (!(l1 > 0.0))
        return 0;
    const double *va = a->VN + 3 * (size_t)vv[0], *vb = a->VN + 3 * (size_t)vv[1],
                 *vc = a->VN + 3 * (size_t)vv[2];
    double ref[3] = {va[0] + vb[0] + vc[0], va[1] + vb[1] + vc[1], va[2] + vb[2] + vc[2]};
    if (a->dp.facing && !(dot3(n1, ref) > 0.0)) /* the build's facing rule (decimate.h) */
        return 0;
    if (o) {
        double n0[3];
        sub3(o[1], o[0], e1);
        sub3(o[2], o[0], e2);
        cross3(e1, e2, n0);
        double l0 = dot3(n0, n0);
        if (l0 > 0.0 && !(dot3(n0, n1) > a->dp.min_normal_cos * sqrt(l0 * l1)))
            return 0;
    }
    double q = rpl_decimate_quality(nw[0], nw[1], nw[2]);
    if (q < *qmin)
        *qmin = q;
    return 1;
}

static double tri_quality_of(const double *const *c)
{
    return rpl_decimate_quality(c[0], c[1], c[2]);
}

/* The coarse triangles of u's fine triangles before and after u: A -> B. */
int rpl_adapt_swap_geometry_ok(const rpl_pass *p, uint32_t u, uint32_t A, uint32_t B)
{
    const rpl_topology *T = p->T;
    double qold = 2.0, qnew = 2.0;
    for (uint32_t i = T->vt_start[u]; i < T->vt_start[u + 1]; i++) {
        const uint32_t *tr = p->tris + 3 * (size_t)T->vt[i];
        uint32_t c = tr[0] == u ? 0 : tr[1] == u ? 1 : 2;
        uint32_t la = p->lab[tr[(c + 1) % 3]], lb = p->lab[tr[(c + 2) % 3]];
        if (la == lb)
            continue;
        const double *o[3] = {rpl_adapt_cpos(p, A), rpl_adapt_cpos(p, la), rpl_adapt_cpos(p, lb)};
        int had = la != A && lb != A;
        if (had) {
            double q = tri_quality_of(o);
            if (q < qold)
                qold = q;
        }
        if (la == B || lb == B)
            continue;
        const double *nw[3] = {rpl_adapt_cpos(p, B), rpl_adapt_cpos(p, la), rpl_adapt_cpos(p, lb)};
        uint32_t vv[3] = {p->vid[p->crep[B]], p->vid[p->crep[la]], p->vid[p->crep[lb]]};
        if (!rpl_adapt_tri_ok(p, had ? o : NULL, nw, vv, &qnew))
            return 0;
    }
    return !(qnew < p->a->dp.min_aspect && qnew < qold);
}

/* An oriented triangle rotated to start at its smallest index (so equal triangles compare
 * equal), into t; 0 when two corners coincide. */
static int canon_tri(uint32_t a, uint32_t b, uint32_t c, uint32_t *t)
{
    if (a == b || b == c || a == c)
        return 0;
    if (a < b && a < c)
        t[0] = a, t[1] = b, t[2] = c;
    else if (b < a && b < c)
        t[0] = b, t[1] = c, t[2] = a;
    else
        t[0] = c, t[1] = a, t[2] = b;
    return 1;
}

static int tri_cmp(const void *x, const void *y)
{
    const uint32_t *a = x, *b = y;
    for (int i = 0; i < 3; i++)
        if (a[i] != b[i])
            return a[i] < b[i] ? -1 : 1;
    return 0;
}

/* Does moving u from A to B leave level k+2's triangles as they are? Level k+1's triangles
 * at u change (the local rules vouch for level k+1); mapped one level further they must
 * give the same triangles, so that the coarser levels' clusterings, valid for the old
 * level-(k+1) mesh, stay valid (they are adapted by their own passes). Always true when A
 * and B share their level-(k+2) cluster. */
static int coarser_unchanged(const rpl_pass *p, uint32_t u, uint32_t A, uint32_t B)
{
    const rpl_adapter *a = p->a;
    if (p->k + 2 >= a->nlevels)
        return 1;
    const uint32_t *up = a->par[p->k + 1];
    if (up[A] == up[B])
        return 1;
    const rpl_topology *T = p->T;
    uint32_t nt = T->vt_start[u + 1] - T->vt_start[u];
    uint32_t *o = a->scratch, *nw = a->scratch + 3 * (size_t)nt, no = 0, nn = 0;
    for (uint32_t i = T->vt_start[u]; i < T->vt_start[u + 1]; i++) {
        const uint32_t *tr = p->tris + 3 * (size_t)T->vt[i];
        uint32_t c = tr[0] == u ? 0 : tr[1] == u ? 1 : 2;
        uint32_t la = p->lab[tr[(c + 1) % 3]], lb = p->lab[tr[(c + 2) % 3]];
        uint32_t t3[3];
        if (la != lb && la != A && lb != A && canon_tri(up[A], up[la], up[lb], t3))
            memcpy(o + 3 * no++, t3, sizeof t3);
        if (la != lb && la != B && lb != B && canon_tri(up[B], up[la], up[lb], t3))
            memcpy(nw + 3 * nn++, t3, sizeof t3);
    }
    if (no != nn)
        return 0;
    qsort(o, no, 3 * sizeof *o, tri_cmp);
    qsort(nw, nn, 3 * sizeof *nw, tri_cmp);
    return memcmp(o, nw, 3 * (size_t)no * sizeof *o) == 0;
}

/* The number of runs of label X around x (ring order, cyclic unless x is on a boundary),
 * with u relabelled B (B == NONE: as it is). */
static uint32_t runs_of(const rpl_pass *p, uint32_t x, uint32_t u, uint32_t B, uint32_t X)
{
    uint32_t d;
    const uint32_t *r = rpl_topology_ring(p->T, x, &d);
    if (d == 0)
        return 0;
    int cyc = !rpl_adapt_bnd(p, x);
    uint32_t n = 0, prev = cyc ? rpl_adapt_lab_after(p, r[d - 1], u, B) : NONE, all = 1;
    for (uint32_t i = 0; i < d; i++) {
        uint32_t l = rpl_adapt_lab_after(p, r[i], u, B);
        all &= l == X;
        n += l == X && prev != X;
        prev = l;
    }
    return all ? 1 : n;
}

int rpl_adapt_swap_ok(rpl_pass *p, uint32_t u, uint32_t B)
{
    rpl_adapter *a = p->a;
    uint32_t A = p->lab[u];
    int ub = rpl_adapt_bnd(p, u);
    if (ub) {
        uint32_t nx, pv;
        if (!rpl_topology_boundary_neighbours(p->T, u, &nx, &pv))
            return rpl_adapt_reject(&p->st->rejected_boundary);
        uint32_t ln = p->lab[nx], lp = p->lab[pv];
        if (!((ln == A && lp == B) || (ln == B && lp == A)))
            return rpl_adapt_reject(&p->st->rejected_boundary);
    }
    if (!coarser_unchanged(p, u, A, B))
        return rpl_adapt_reject(&p->st->rejected_coarser);
    uint32_t *R = a->runs, m;
    if (!rpl_adapt_ring_runs(p, u, u, NONE, NULL, R, &m) || m < 2)
        return rpl_adapt_reject(&p->st->rejected_pinch);
    /* Only A and B around u: none of u's fine triangles has three clusters, before or after
     * (each holds two corners of A or of B), so the coarse mesh does not change at all —
     * only the clusters' shapes, which the pinch rule at the neighbours guards. */
    int trivial = m == 2;
    uint32_t d;
    const uint32_t *r = rpl_topology_ring(p->T, u, &d);
    uint32_t only[2] = {A, B};
    for (uint32_t i = 0; i < d && a->ap.neighbour_pinch; i++) {
        uint32_t mm;
        if (!rpl_adapt_ring_runs(p, r[i], u, B, only, NULL, &mm)) {
            /* allowed when neither A nor B gets more runs there than it had */
            if (runs_of(p, r[i], u, B, A) > runs_of(p, r[i], u, NONE, A) ||
                runs_of(p, r[i], u, B, B) > runs_of(p, r[i], u, NONE, B))
                return rpl_adapt_reject(&p->st->rejected_pinch);
        }
    }
    if (trivial)
        return 1;
    uint32_t oa[2], ob[2];
    if (!rpl_adapt_link_ok(p, u, A, R, m, ub, oa) || !rpl_adapt_link_ok(p, u, B, R, m, ub, ob))
        return rpl_adapt_reject(&p->st->rejected_link);
    /* valences after the move */
    uint32_t maxv = a->dp.max_valence;
    uint32_t cl[4] = {A, B, ob[0], ob[1]};
    for (int i = 0; i < 4; i++) {
        uint32_t X = cl[i];
        if (X == OMEGA || (i >= 2 && (X == A)))
            continue;
        int xb;
        uint32_t da = rpl_adapt_degree_after(p, X, u, A, B, &xb);
        if (da < (xb ? 2u : 3u))
            return rpl_adapt_reject(&p->st->rejected_valence);
        if (da > maxv) {
            int xb0;
            uint32_t db = rpl_adapt_degree_after(p, X, u, A, NONE, &xb0);
            if (da > db)
                return rpl_adapt_reject(&p->st->rejected_valence);
        }
    }
    if (!rpl_adapt_swap_geometry_ok(p, u, A, B))
        return rpl_adapt_reject(&p->st->rejected_geometry);
    return 1;
}

/* Representative change C: r -> r2 (the caller checked r is not locked and r2's boundary
 * status): the coarse triangles around C with its representative at r2. */
int rpl_adapt_rep_ok(const rpl_pass *p, uint32_t C, uint32_t r2)
{
    const rpl_topology *T = p->T;
    double qold = 2.0, qnew = 2.0;
    for (uint32_t m = p->mhead[C]; m != NONE; m = p->mnext[m])
        for (uint32_t i = T->vt_start[m]; i < T->vt_start[m + 1]; i++) {
            const uint32_t *tr = p->tris + 3 * (size_t)T->vt[i];
            uint32_t c = tr[0] == m ? 0 : tr[1] == m ? 1 : 2;
            uint32_t la = p->lab[tr[(c + 1) % 3]], lb = p->lab[tr[(c + 2) % 3]];
            if (la == lb || la == C || lb == C)
                continue;
            const double *o[3] = {rpl_adapt_cpos(p, C), rpl_adapt_cpos(p, la),
                                  rpl_adapt_cpos(p, lb)};
            double q = tri_quality_of(o);
            if (q < qold)
                qold = q;
            const double *nw[3] = {rpl_adapt_pos(p, r2), o[1], o[2]};
            uint32_t vv[3] = {p->vid[r2], p->vid[p->crep[la]], p->vid[p->crep[lb]]};
            if (!rpl_adapt_tri_ok(p, o, nw, vv, &qnew))
                return 0;
        }
    if (qnew < p->a->dp.min_aspect && qnew < qold)
        return 0;
    /* the coarser levels where C's node is (through the representative chain) at C's
     * position: their triangles around it move too and must not flip (the quality rule is
     * not applied there: it cost horse-gallop a third of its error drop for few better
     * triangles; the flip rule halves the backward-facing coarse triangles). Their
     * connectivity does not change in this pass, so their built topology (tl) is current,
     * indexed by node. */
    const rpl_adapter *a = p->a;
    const double *x1 = rpl_adapt_pos(p, r2);
    uint32_t node = C;
    for (uint32_t j = p->k + 1; j + 1 < a->nlevels && a->isr[j][node]; j++) {
        node = a->par[j][node];
        const rpl_topology *Tj = &a->tl[j + 1];
        const uint32_t *tj = a->H.levels[j + 1].tris, *vw = a->vw + a->off[j + 1];
        for (uint32_t i = Tj->vt_start[node]; i < Tj->vt_start[node + 1]; i++) {
            const uint32_t *tr = tj + 3 * (size_t)Tj->vt[i];
            uint32_t c = tr[0] == node ? 0 : tr[1] == node ? 1 : 2;
            uint32_t b1 = tr[(c + 1) % 3], b2 = tr[(c + 2) % 3];
            const double *o[3] = {a->P + 3 * (size_t)vw[node], a->P + 3 * (size_t)vw[b1],
                                  a->P + 3 * (size_t)vw[b2]};
            const double *nw[3] = {x1, o[1], o[2]};
            uint32_t vv[3] = {p->vid[r2], vw[b1], vw[b2]};
            if (!rpl_adapt_tri_ok(p, o, nw, vv, &qnew))
                return 0;
        }
    }
    return 1;
}

/* Can u move at all? (not locked, not a representative, not next to a frozen cluster) */
int rpl_adapt_movable(const rpl_pass *p, uint32_t u)
{
    uint32_t A = p->lab[u];
    if (p->crep[A] == u || (p->a->lock[p->vid[u]] & RPL_LOCK_KEEP) ||
        (p->T->vflags[u] & (RPL_VF_NONMANIFOLD | RPL_VF_UNREFERENCED)) || p->frozen[A])
        return 0;
    uint32_t d;
    const uint32_t *r = rpl_topology_ring(p->T, u, &d);
    for (uint32_t i = 0; i < d; i++)
        if (p->frozen[p->lab[r[i]]])
            return 0;
    return 1;
}

