/* Vertex teleportation (teleport.h; Kircher & Garland 2006 §3.5): on level k, merge the
 * cheapest mergeable pair of adjacent level-(k+1) clusters (Y into X) and split a
 * high-error cluster Z elsewhere, reusing Y's node for the new cluster; kept only when the
 * level's error drops by more than the pass threshold, otherwise undone move by move.
 *
 * Scope (so that the coarser levels stay exactly as they are, as for swaps): X and Y have
 * the same level-(k+2) cluster and Y is not its representative, and the new cluster joins
 * Z's level-(k+2) cluster. Then every level-(k+2) triangle survives unchanged (the
 * triangles that change at level k+1 all have two corners in one level-(k+2) cluster), the
 * level-(k+2) cluster sums do not change, and only level k+1's error moves.
 *
 * Split candidates (params.split_pinched). The paper examines only clusters with pinch
 * vertices (Kircher & Garland 2005: a vertex around which the cluster's members form two
 * or more runs); the decimated hierarchies have many (elastic-cow: 424 clusters), and
 * with the neighbour pinch rule the swaps create none (129 are left after adapting). With
 * split_pinched those are the candidates, largest error first; otherwise every cluster is,
 * largest error first (ALGORITHMS.md §4's variant), which lowered the error more in the
 * measurements (docs/adapt.md).
 * The split seeds the new cluster with a border vertex s of Z (the member worst served by
 * Z's representative among those whose removal is a valid vertex split: one run per
 * cluster around s, at least three, the link condition for s-Z), which becomes its
 * representative, then grows it by valid swaps from Z that lower the error — the "special
 * sequence of swaps" of the paper, judged as a whole.
 *
 * Merge validity (an edge collapse Y -> X on level k+1, decimate's rules at cluster
 * granularity): X, Y not frozen, Y's representative not locked; the clusters opposite the
 * coarse edge X-Y (one on a boundary edge, two inside) are exactly the common neighbours
 * of X and Y (link condition); a boundary Y collapses only along a boundary edge;
 * valences stay within [3 (2 on a boundary), max_valence]; Y's surviving coarse triangles
 * pass the geometric rules with X's representative in Y's corner.
 */
#include "encode/teleport.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/topology.h"

#define NONE UINT32_MAX
/* Merges tried per teleport (cheapest first), split candidates tried per merge. */
#define MERGE_TRIES 8
#define SPLIT_TRIES 4
/* Seeds tried per split (worst served first). */
#define SEED_TRIES 4

static inline double node_error(const rpl_pass *p, uint32_t c)
{
    return rpl_quadric_eval(p->a->Qw + p->a->off[p->k + 1] + c, rpl_adapt_pos(p, p->crep[c]));
}

/* May Y merge into X at all (scope and locks)? */
static int merge_allowed(const rpl_pass *p, uint32_t X, uint32_t Y)
{
    const rpl_adapter *a = p->a;
    /* Y on a boundary never merges: splits seed only interior vertices, so the boundary
     * would lose clusters for good (a ratchet the cloth sequences showed) */
    if (p->frozen[X] || p->frozen[Y] || p->cbnd[Y] ||
        (a->lock[p->vid[p->crep[Y]]] & RPL_LOCK_KEEP))
        return 0;
    if (p->k + 2 < a->nlevels) {
        const uint32_t *up = a->par[p->k + 1];
        if (up[X] != up[Y] || a->isr[p->k + 1][Y])
            return 0;
    }
    return 1;
}

/* Coarse neighbours of X marked in mark (token t); returns their number. *b: X has a
 * boundary member. */
static uint32_t mark_nbrs(const rpl_pass *p, uint32_t X, uint32_t *mark, uint32_t t, int *b)
{
    uint32_t cnt = 0;
    *b = 0;
    for (uint32_t m = p->mhead[X]; m != NONE; m = p->mnext[m]) {
        *b |= rpl_adapt_bnd(p, m);
        uint32_t d;
        const uint32_t *r = rpl_topology_ring(p->T, m, &d);
        for (uint32_t i = 0; i < d; i++) {
            uint32_t l = p->lab[r[i]];
            if (l != X && mark[l] != t) {
                mark[l] = t;
                cnt++;
            }
        }
    }
    return cnt;
}

static int merge_ok(rpl_pass *p, uint32_t X, uint32_t Y)
{
    rpl_adapter *a = p->a;
    uint32_t ty = rpl_adapt_token(&a->tok2, a->mark2, a->n0);
    int yb, xb;
    uint32_t ny = mark_nbrs(p, Y, a->mark2, ty, &yb);
    if (a->mark2[X] != ty)
        return 0;
    /* the clusters opposite X-Y: third corners of the coarse triangles holding both */
    uint32_t W[2], ce = 0;
    const rpl_topology *T = p->T;
    for (uint32_t m = p->mhead[Y]; m != NONE; m = p->mnext[m])
        for (uint32_t i = T->vt_start[m]; i < T->vt_start[m + 1]; i++) {
            const uint32_t *tr = p->tris + 3 * (size_t)T->vt[i];
            uint32_t c = tr[0] == m ? 0 : tr[1] == m ? 1 : 2;
            uint32_t la = p->lab[tr[(c + 1) % 3]], lb = p->lab[tr[(c + 2) % 3]];
            uint32_t w = la == X ? lb : lb == X ? la : NONE;
            if (w == NONE || w == X || w == Y)
                continue;
            if ((ce > 0 && W[0] == w) || (ce > 1 && W[1] == w))
                continue;
            if (ce == 2)
                return 0;
            W[ce++] = w;
        }
    if (ce == 0 || (yb ? ce != 1 : ce != 2))
        return 0;
    uint32_t tx = rpl_adapt_token(&a->tok3, a->mark3, a->n0), nx = 0, common = 0;
    xb = 0;
    for (uint32_t m = p->mhead[X]; m != NONE; m = p->mnext[m]) {
        xb |= rpl_adapt_bnd(p, m);
        uint32_t d;
        const uint32_t *r = rpl_topology_ring(p->T, m, &d);
        for (uint32_t i = 0; i < d; i++) {
            uint32_t l = p->lab[r[i]];
            if (l == X || a->mark3[l] == tx)
                continue;
            a->mark3[l] = tx;
            nx++;
            common += l != Y && a->mark2[l] == ty;
        }
    }
    if (common != ce)
        return 0;
    uint32_t deg = (nx - 1) + (ny - 1) - common, maxv = a->dp.max_valence;
    if (deg < ((xb || yb) ? 2u : 3u) || (deg > maxv && deg > nx))
        return 0;
    for (uint32_t j = 0; j < ce; j++) {
        int wb;
        uint32_t dw = rpl_adapt_degree_after(p, W[j], NONE, NONE, NONE, &wb);
        if (dw - 1 < (wb ? 2u : 3u))
            return 0;
    }
    /* geometry: Y's coarse triangles that survive, with X's representative in Y's corner */
    double qold = 2.0, qnew = 2.0;
    const double *px = rpl_adapt_pos(p, p->crep[X]), *py = rpl_adapt_pos(p, p->crep[Y]);
    for (uint32_t m = p->mhead[Y]; m != NONE; m = p->mnext[m])
        for (uint32_t i = T->vt_start[m]; i < T->vt_start[m + 1]; i++) {
            const uint32_t *tr = p->tris + 3 * (size_t)T->vt[i];
            uint32_t c = tr[0] == m ? 0 : tr[1] == m ? 1 : 2;
            uint32_t la = p->lab[tr[(c + 1) % 3]], lb = p->lab[tr[(c + 2) % 3]];
            if (la == lb || la == Y || lb == Y)
                continue;
            const double *o[3] = {py, rpl_adapt_pos(p, p->crep[la]), rpl_adapt_pos(p, p->crep[lb])};
            double q = rpl_decimate_quality(o[0], o[1], o[2]);
            if (q < qold)
                qold = q;
            if (la == X || lb == X)
                continue;
            const double *nw[3] = {px, o[1], o[2]};
            uint32_t vv[3] = {p->vid[p->crep[X]], p->vid[p->crep[la]], p->vid[p->crep[lb]]};
            if (!rpl_adapt_tri_ok(p, o, nw, vv, &qnew))
                return 0;
        }
    return !(qnew < a->dp.min_aspect && qnew < qold);
}

/* Moves x to node `to`, recording (x, from) for undo. */
static void move(rpl_pass *p, uint32_t x, uint32_t to, uint32_t *nmoves)
{
    uint32_t from = p->lab[x];
    rpl_adapt_move_quadric(p, &p->Qk[x], from, to);
    rpl_adapt_member_remove(p, x);
    rpl_adapt_member_add(p, x, to);
    p->a->moves[2 * *nmoves] = x;
    p->a->moves[2 * *nmoves + 1] = from;
    (*nmoves)++;
}

/* Undoes the recorded moves from the last back to number `down_to`. */
static void undo_moves(rpl_pass *p, uint32_t *nmoves, uint32_t down_to)
{
    while (*nmoves > down_to) {
        (*nmoves)--;
        uint32_t x = p->a->moves[2 * *nmoves], from = p->a->moves[2 * *nmoves + 1];
        rpl_adapt_move_quadric(p, &p->Qk[x], p->lab[x], from);
        rpl_adapt_member_remove(p, x);
        rpl_adapt_member_add(p, x, from);
    }
}

/* Is s a valid seed for splitting Z into Z and the empty node Y? */
static int seed_ok(rpl_pass *p, uint32_t s, uint32_t Z, uint32_t Y)
{
    rpl_adapter *a = p->a;
    if (rpl_adapt_bnd(p, s) || !rpl_adapt_movable(p, s))
        return 0;
    uint32_t *R = a->runs, m;
    if (!rpl_adapt_ring_runs(p, s, s, NONE, NULL, R, &m) || m < 3)
        return 0;
    uint32_t d;
    const uint32_t *r = rpl_topology_ring(p->T, s, &d);
    uint32_t only[2] = {Z, Y};
    for (uint32_t i = 0; i < d; i++) {
        uint32_t mm;
        if (!rpl_adapt_ring_runs(p, r[i], s, Y, only, NULL, &mm))
            return 0;
    }
    uint32_t opp[2];
    if (!rpl_adapt_link_ok(p, s, Z, R, m, 0, opp))
        return 0;
    int zb;
    uint32_t dz = rpl_adapt_degree_after(p, Z, s, Z, Y, &zb);
    if (dz < (zb ? 2u : 3u) || m > a->dp.max_valence)
        return 0;
    p->crep[Y] = s; /* the geometry rules read the new cluster's position */
    return rpl_adapt_swap_geometry_ok(p, s, Z, Y);
}

/* Splits Z, putting the new cluster in the empty node Y (its level-(k+2) cluster already
 * set to Z's). Returns 1 when a seed was placed. */
static int split(rpl_pass *p, uint32_t Z, uint32_t Y, uint32_t *nmoves)
{
    const double *pz = rpl_adapt_pos(p, p->crep[Z]);
    /* seeds: members worst served by Z's representative first (ties: lower index) */
    uint32_t tried = 0, last = NONE;
    double lastq = INFINITY;
    uint32_t s = NONE;
    while (tried < SEED_TRIES) {
        uint32_t best = NONE;
        double bq = -1.0;
        for (uint32_t m = p->mhead[Z]; m != NONE; m = p->mnext[m]) {
            double q = rpl_quadric_eval(&p->Qk[m], pz);
            /* strictly after the last tried in (q desc, index asc) order */
            if (q > lastq || (q == lastq && m <= last))
                continue;
            if (q > bq || (q == bq && m < best)) {
                bq = q;
                best = m;
            }
        }
        if (best == NONE)
            break;
        tried++;
        last = best;
        lastq = bq;
        if (seed_ok(p, best, Z, Y)) {
            s = best;
            break;
        }
    }
    if (s == NONE)
        return 0;
    p->frozen[Y] = 0;
    move(p, s, Y, nmoves);
    rpl_adapt_set_rep(p, Y, s);
    /* grow by swaps Z -> Y that lower the error, until none is left */
    for (int changed = 1; changed;) {
        changed = 0;
        for (uint32_t y = p->mhead[Y]; y != NONE; y = p->mnext[y]) {
            uint32_t d;
            const uint32_t *r = rpl_topology_ring(p->T, y, &d);
            for (uint32_t i = 0; i < d; i++) {
                uint32_t m = r[i];
                if (p->lab[m] != Z || !rpl_adapt_movable(p, m))
                    continue;
                if (!(rpl_adapt_gain_swap(p, m, Z, Y) > 0.0) || !rpl_adapt_swap_ok(p, m, Y))
                    continue;
                move(p, m, Y, nmoves);
                changed = 1;
            }
        }
    }
    return 1;
}

/* pin[c] = 1 for the nodes with a pinch vertex: a level-k vertex around which the node's
 * members form two or more runs (cyclic around interior vertices). */
static void mark_pinched(const rpl_pass *p, uint8_t *pin)
{
    memset(pin, 0, p->nc);
    for (uint32_t w = 0; w < p->n; w++) {
        uint32_t d;
        const uint32_t *r = rpl_topology_ring(p->T, w, &d);
        if (d < 3 || (p->T->vflags[w] & RPL_VF_NONMANIFOLD))
            continue;
        int cyc = !rpl_adapt_bnd(p, w);
        for (uint32_t i = 0; i < d; i++) {
            uint32_t l = p->lab[r[i]];
            int start = i == 0 ? (!cyc || p->lab[r[d - 1]] != l) : p->lab[r[i - 1]] != l;
            if (!start || pin[l])
                continue;
            /* a second run start of l further on */
            for (uint32_t j = i + 1; j < d; j++)
                if (p->lab[r[j]] == l && p->lab[r[j - 1]] != l) {
                    pin[l] = 1;
                    break;
                }
        }
    }
}

/* The SPLIT_TRIES + 2 clusters of largest error (ties: lower index first) into top (with
 * two spare, since X and Y are skipped), among the pinched ones when pin is not NULL;
 * returns how many. */
static uint32_t split_candidates(const rpl_pass *p, const uint8_t *pin, uint32_t *top)
{
    double e[SPLIT_TRIES + 2];
    uint32_t nt = 0;
    for (uint32_t c = 0; c < p->nc; c++) {
        if (p->mhead[c] == NONE || (pin && !pin[c]))
            continue;
        double x = node_error(p, c);
        if (nt == SPLIT_TRIES + 2 && !(x > e[nt - 1]))
            continue;
        uint32_t j = nt < SPLIT_TRIES + 2 ? nt++ : nt - 1;
        while (j > 0 && x > e[j - 1]) {
            e[j] = e[j - 1];
            top[j] = top[j - 1];
            j--;
        }
        e[j] = x;
        top[j] = c;
    }
    return nt;
}

/* Pushes every allowed merge Y -> X of the level into the heap, by cost (the level's error
 * increase), cheapest first. -1 when out of memory. */
static int merge_candidates(rpl_pass *p)
{
    rpl_adapter *a = p->a;
    const rpl_quadric *QC = a->Qw + a->off[p->k + 1];
    rpl_cand_heap_clear(&a->heap);
    for (uint32_t Y = 0; Y < p->nc; Y++) {
        if (p->mhead[Y] == NONE)
            continue;
        uint32_t t = rpl_adapt_token(&a->tok3, a->mark3, a->n0);
        double ey = node_error(p, Y);
        for (uint32_t m = p->mhead[Y]; m != NONE; m = p->mnext[m]) {
            uint32_t d;
            const uint32_t *r = rpl_topology_ring(p->T, m, &d);
            for (uint32_t i = 0; i < d; i++) {
                uint32_t X = p->lab[r[i]];
                if (X == Y || a->mark3[X] == t)
                    continue;
                a->mark3[X] = t;
                if (!merge_allowed(p, X, Y))
                    continue;
                rpl_cand c = {rpl_quadric_eval(&QC[Y], rpl_adapt_pos(p, p->crep[X])) - ey, Y, X, 0};
                if (!isnan(c.cost) && rpl_cand_heap_push(&a->heap, &c))
                    return -1;
            }
        }
    }
    return 0;
}

/* One teleport from the merge heap (entries re-checked when popped, since earlier
 * teleports change clusters): 1 applied, 0 none found, -1 out of memory. */
static int teleport_once(rpl_pass *p)
{
    rpl_adapter *a = p->a;
    int top = p->k + 2 >= a->nlevels;
    uint32_t *up = top ? NULL : a->par[p->k + 1];
    const rpl_quadric *QC = a->Qw + a->off[p->k + 1];
    uint8_t *pin = NULL;
    if (a->ap.split_pinched) {
        pin = a->pinned;
        mark_pinched(p, pin);
    }
    uint32_t sc[SPLIT_TRIES + 2], nsc = split_candidates(p, pin, sc);
    if (nsc == 0)
        return 0;
    rpl_cand e;
    for (int tries = 0; tries < MERGE_TRIES && rpl_cand_heap_pop(&a->heap, &e) == 0;) {
        uint32_t Y = e.v, X = e.u;
        if (p->mhead[Y] == NONE || p->mhead[X] == NONE || !merge_allowed(p, X, Y))
            continue;
        double cost = rpl_quadric_eval(&QC[Y], rpl_adapt_pos(p, p->crep[X])) - node_error(p, Y);
        if (cost != e.cost) { /* the clusters changed since: re-queue */
            e.cost = cost;
            if (!isnan(cost) && rpl_cand_heap_push(&a->heap, &e))
                return -1;
            continue;
        }
        if (!merge_ok(p, X, Y))
            continue;
        tries++;
        uint32_t oldrep = p->crep[Y], oldup = top ? 0 : up[Y];
        for (uint32_t j = 0, sp = 0; j < nsc && sp < SPLIT_TRIES; j++) {
            uint32_t Z = sc[j];
            if (Z == X || Z == Y)
                continue;
            sp++;
            double before = node_error(p, X) + node_error(p, Y) + node_error(p, Z);
            uint32_t nm = 0;
            while (p->mhead[Y] != NONE)
                move(p, p->mhead[Y], X, &nm);
            uint32_t merged = nm;
            if (!top)
                up[Y] = up[Z];
            if (split(p, Z, Y, &nm)) {
                double after = node_error(p, X) + node_error(p, Y) + node_error(p, Z);
                if (before - after > p->thr) {
                    p->st->teleports++;
                    return 1;
                }
            }
            undo_moves(p, &nm, merged);
            if (!top)
                up[Y] = oldup;
            undo_moves(p, &nm, 0);
            rpl_adapt_set_rep(p, Y, oldrep);
        }
    }
    return 0;
}

int rpl_adapt_teleport(rpl_pass *p, uint32_t max)
{
    if (max == 0)
        return RPL_OK;
    p->since = ++p->epoch; /* the settling pass afterwards looks at what changes here */
    if (merge_candidates(p))
        return RPL_ERR_NOMEM;
    for (uint32_t i = 0; i < max; i++) {
        int r = teleport_once(p);
        if (r < 0)
            return RPL_ERR_NOMEM;
        if (r == 0)
            break;
    }
    return RPL_OK;
}
