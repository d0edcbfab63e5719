/* Hierarchy adaptation by swaps and representative changes (adapt.h; ALGORITHMS.md §4).
 *
 * State. The working hierarchy is kept twice: in compact form (par[k], isr[k]: each level-k
 * vertex's level-(k+1) cluster and whether it is that cluster's representative, canonical
 * indices) and built (H, from the compact form by rpl_hierarchy_push_level, the decoder's
 * routine), with each level's topology (tl[k]: rings, flags, vertex-triangle lists).
 *
 * A frame. Quadrics of the M_0 vertices from the frame (decimate's), then for each step k =
 * 0 .. L-2, fine to coarse, one pass on level k's clustering: every border vertex's best
 * valid swap and every cluster's best valid representative change go into a max-heap on
 * their gain; popped entries are re-evaluated (gain and validity, since earlier operations
 * may have changed both) and applied only when unchanged, then their neighbourhood is
 * re-scored (lazy deletion by stamps, as in decimate.c). After the pass the levels above k
 * are rebuilt from the compact form (a representative change renames a cluster and so
 * reorders the coarser levels), their topology is compared with the input's (the safety
 * net) and the pass is undone if any differs.
 *
 * Node identity. During pass k a level-(k+1) vertex is its old index ("node"): a swap moves
 * a member between nodes, a representative change gives a node another original vertex.
 * The arrays of the coarser levels stay valid through the pass (indexed by nodes); the
 * rebuild renumbers nodes by their representatives' original indices (the canonical order)
 * and permutes the coarser arrays along.
 *
 * The validity rules of swaps and representative changes are in adapt_valid.c,
 * teleportation in teleport.c.
 */
#include "encode/adapt.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/diag.h"
#include "common/topology.h"
#include "encode/heap.h"
#include "encode/quadric.h"
#include "encode/teleport.h"
#include "encode/adapt_internal.h"

#define NONE UINT32_MAX

void rpl_adapt_default_params(rpl_adapt_params *p)
{
    p->teleport = 1;
    p->min_gain = 1e-7;
    p->max_passes = 2;
    p->max_sweeps = 4;
    p->max_teleports = 8;
    p->neighbour_pinch = 1;
    p->split_pinched = 0;
    p->first_level = 0;
}

/* ---------------------------------------------------------------- small helpers */

static inline void quadric_sub(rpl_quadric *q, const rpl_quadric *r)
{
    q->a00 -= r->a00;
    q->a01 -= r->a01;
    q->a02 -= r->a02;
    q->a11 -= r->a11;
    q->a12 -= r->a12;
    q->a22 -= r->a22;
    q->b0 -= r->b0;
    q->b1 -= r->b1;
    q->b2 -= r->b2;
    q->c -= r->c;
}

uint32_t rpl_adapt_token(uint32_t *tok, uint32_t *mark, size_t n)
{
    if (++*tok == 0) {
        memset(mark, 0, n * sizeof *mark);
        *tok = 1;
    }
    return *tok;
}

static void level_free(rpl_level *l)
{
    free(l->vid);
    free(l->tris);
    free(l->parent);
    free(l->rep);
    memset(l, 0, sizeof *l);
}

/* Drops the levels above k of h (k < nlevels). */
static void truncate_to(rpl_hierarchy *h, uint32_t k)
{
    while (h->nlevels > k + 1)
        level_free(&h->levels[--h->nlevels]);
    free(h->levels[k].parent);
    h->levels[k].parent = NULL;
}

/* The frame's centred positions, normals and M_0 quadrics into a->P, a->VN, a->Q0; kept
 * while the same frame comes again (the blockification calls improve and then error twice
 * on each frame). */
static int load_frame(rpl_adapter *a, const float *xyz)
{
    size_t nf = 3 * (size_t)a->n0;
    if (a->have_frame && memcmp(a->frame, xyz, nf * sizeof *xyz) == 0)
        return RPL_OK;
    for (size_t i = 0; i < nf; i++)
        if (!isfinite(xyz[i]))
            return RPL_ERR_NONFINITE;
    double diag2 = rpl_decimate_center(xyz, a->n0, a->P);
    const rpl_level *L0 = &a->H.levels[0];
    a->area = rpl_decimate_quadrics(&a->t0, L0->tris, L0->ntris, a->P, &a->dp, diag2, a->Q0);
    rpl_decimate_normals(L0->tris, L0->ntris, a->n0, a->P, a->VN);
    memcpy(a->frame, xyz, nf * sizeof *xyz);
    a->have_frame = 1;
    return RPL_OK;
}

/* Level j's cluster quadrics: Q0 for level 0 (the frame's, load_frame()), else Qw's. */
static rpl_quadric *level_quadrics(rpl_adapter *a, uint32_t j)
{
    return j == 0 ? a->Q0 : a->Qw + a->off[j];
}

/* Qw[j] for j = from .. L-1 by summing Qw[j-1] over the clusters; vw[j] = the built vids.
 * Level 0's quadrics are Q0 itself (level_quadrics()): Qw's level-0 part is only
 * rpl_adapter_error()'s scratch. */
static void aggregate(rpl_adapter *a, uint32_t from)
{
    if (from == 0)
        from = 1;
    for (uint32_t j = from; j < a->nlevels; j++) {
        rpl_quadric *q = a->Qw + a->off[j];
        const rpl_quadric *f = level_quadrics(a, j - 1);
        uint32_t nf = a->H.levels[j - 1].nverts;
        memset(q, 0, (size_t)a->H.levels[j].nverts * sizeof *q);
        for (uint32_t x = 0; x < nf; x++)
            rpl_quadric_add(&q[a->par[j - 1][x]], &f[x]);
    }
    for (uint32_t j = 0; j < a->nlevels; j++)
        memcpy(a->vw + a->off[j], a->H.levels[j].vid, (size_t)a->H.levels[j].nverts * 4);
}

static double level_error(const rpl_adapter *a, uint32_t j)
{
    const rpl_quadric *q = a->Qw + a->off[j];
    const uint32_t *vid = a->vw + a->off[j];
    double e = 0.0;
    for (uint32_t c = 0; c < a->H.levels[j].nverts; c++)
        e += rpl_quadric_eval(&q[c], a->P + 3 * (size_t)vid[c]);
    return e;
}

static double total_error(rpl_adapter *a)
{
    aggregate(a, 0);
    double e = 0.0;
    for (uint32_t j = 1; j < a->nlevels; j++)
        e += level_error(a, j);
    return e;
}

/* ---------------------------------------------------------------- rebuild and checks */

/* Rebuilds H's levels above k from the compact form, renumbering each level's nodes into
 * the canonical order (by representative) and permuting the coarser arrays along. */
static int rebuild_from(rpl_adapter *a, uint32_t k)
{
    truncate_to(&a->H, k);
    for (uint32_t j = k; j + 1 < a->nlevels; j++) {
        uint32_t n = a->H.levels[j].nverts, nc = a->size[j + 1], cnt = 0;
        uint32_t *p = a->par[j], *ni = a->scratch;
        for (uint32_t x = 0; x < n; x++)
            if (a->isr[j][x]) {
                if (cnt >= nc)
                    return RPL_ERR_FORMAT;
                ni[p[x]] = cnt++;
            }
        if (cnt != nc)
            return RPL_ERR_FORMAT;
        for (uint32_t x = 0; x < n; x++)
            p[x] = ni[p[x]];
        if (j + 2 < a->nlevels) {
            uint32_t *tp = a->scratch + nc;
            uint8_t *tr = (uint8_t *)(a->scratch + 2 * (size_t)nc);
            for (uint32_t c = 0; c < nc; c++) {
                tp[ni[c]] = a->par[j + 1][c];
                tr[ni[c]] = a->isr[j + 1][c];
            }
            memcpy(a->par[j + 1], tp, (size_t)nc * sizeof *tp);
            memcpy(a->isr[j + 1], tr, nc);
        }
        int st = rpl_hierarchy_push_level(&a->H, p, a->isr[j], NULL);
        if (st)
            return st;
    }
    return RPL_OK;
}

/* Rebuilds tl[j] for j > k and checks each against the input: 0 when all match. */
static int check_levels(rpl_adapter *a, uint32_t k, int *ok)
{
    *ok = 1;
    const rpl_mesh_report *r0 = &a->t0.report;
    for (uint32_t j = k + 1; j < a->nlevels; j++) {
        rpl_topology *t = &a->tl[j];
        rpl_topology_free(t);
        const rpl_level *L = &a->H.levels[j];
        int st = rpl_topology_build(t, NULL, L->tris, L->ntris, L->nverts, NULL);
        if (st)
            return st;
        const rpl_mesh_report *r = &t->report;
        if (r->euler != r0->euler || r->boundary_loops != r0->boundary_loops ||
            r->components != r0->components ||
            r->nonmanifold_vertices != r0->nonmanifold_vertices ||
            r->unreferenced_vertices != r0->unreferenced_vertices ||
            r->nonmanifold_edges != 0 || r->duplicate_triangles != 0) {
            *ok = 0;
            continue;
        }
        for (uint32_t x = 0; x < L->nverts; x++) {
            uint8_t m = RPL_VF_NONMANIFOLD | RPL_VF_UNREFERENCED;
            if ((t->vflags[x] & m) != (a->t0.vflags[L->vid[x]] & m)) {
                *ok = 0;
                break;
            }
        }
    }
    return RPL_OK;
}

/* ---------------------------------------------------------------- one level's pass */

/* Gain of moving u from A to B: the drop of every level's error whose cluster sums change
 * (level k+1, and each coarser level where the ancestors of A and B differ). */
double rpl_adapt_gain_swap(const rpl_pass *p, uint32_t u, uint32_t A, uint32_t B)
{
    const rpl_adapter *a = p->a;
    const rpl_quadric *q = &p->Qk[u];
    double g = rpl_quadric_eval_diff(q, rpl_adapt_cpos(p, A), rpl_adapt_cpos(p, B));
    uint32_t x = A, y = B;
    for (uint32_t j = p->k + 1; j + 1 < a->nlevels; j++) {
        x = a->par[j][x];
        y = a->par[j][y];
        if (x == y)
            break;
        const uint32_t *vw = a->vw + a->off[j + 1];
        g += rpl_quadric_eval_diff(q, a->P + 3 * (size_t)vw[x], a->P + 3 * (size_t)vw[y]);
    }
    return g;
}

/* Gain of making r2 the representative of C: each level where the node is (through the
 * representative chain) at C's position. */
static double gain_rep(const rpl_pass *p, uint32_t C, uint32_t r2)
{
    const rpl_adapter *a = p->a;
    const double *x0 = rpl_adapt_cpos(p, C), *x1 = rpl_adapt_pos(p, r2);
    uint32_t node = C, j = p->k + 1;
    double g = 0.0;
    for (;;) {
        const rpl_quadric *q = a->Qw + a->off[j] + node;
        g += rpl_quadric_eval_diff(q, x0, x1);
        if (j + 1 >= a->nlevels || !a->isr[j][node])
            break;
        node = a->par[j][node];
        j++;
    }
    return g;
}

/* Insertion into the candidate list, best first: (gain desc, target asc). */
static void cand_insert(rpl_cand *c, uint32_t *nc, double g, uint32_t target)
{
    uint32_t j = (*nc)++;
    while (j > 0 && (c[j - 1].cost < g || (c[j - 1].cost == g && c[j - 1].u > target))) {
        c[j] = c[j - 1];
        j--;
    }
    c[j].cost = g;
    c[j].u = target;
}

/* u's best valid swap (cost = -gain) into *out; 0 when none beats the threshold. */
static int eval_swap(rpl_pass *p, uint32_t u, rpl_cand *out)
{
    if (!rpl_adapt_movable(p, u))
        return 0;
    rpl_adapter *a = p->a;
    uint32_t A = p->lab[u], d, nc = 0;
    const uint32_t *r = rpl_topology_ring(p->T, u, &d);
    uint32_t t = rpl_adapt_token(&a->tok3, a->mark3, a->n0);
    for (uint32_t i = 0; i < d; i++) {
        uint32_t B = p->lab[r[i]];
        if (B == A || a->mark3[B] == t)
            continue;
        a->mark3[B] = t;
        double g = rpl_adapt_gain_swap(p, u, A, B);
        if (g > p->thr && !isnan(g))
            cand_insert(a->cands, &nc, g, B);
    }
    for (uint32_t i = 0; i < nc; i++) {
        rpl_cand c = a->cands[i];
        if (rpl_adapt_swap_ok(p, u, c.u)) {
            out->cost = -c.cost;
            out->v = u;
            out->u = c.u;
            return 1;
        }
        p->st->rejected++;
    }
    return 0;
}

/* C's best valid representative change into *out (v = n + C). */
static int eval_rep(rpl_pass *p, uint32_t C, rpl_cand *out)
{
    rpl_adapter *a = p->a;
    uint32_t r = p->crep[C];
    if (p->frozen[C] || (a->lock[p->vid[r]] & RPL_LOCK_KEEP))
        return 0;
    int need_b = p->cbnd[C] > 0;
    uint32_t nc = 0;
    for (uint32_t m = p->mhead[C]; m != NONE; m = p->mnext[m]) {
        if (m == r || (need_b && !rpl_adapt_bnd(p, m)))
            continue;
        double g = gain_rep(p, C, m);
        if (g > p->thr && !isnan(g))
            cand_insert(a->cands, &nc, g, m);
    }
    for (uint32_t i = 0; i < nc; i++) {
        rpl_cand c = a->cands[i];
        if (rpl_adapt_rep_ok(p, C, c.u) || rpl_adapt_reject(&p->st->rejected_geometry)) {
            out->cost = -c.cost;
            out->v = p->n + C;
            out->u = c.u;
            return 1;
        }
        p->st->rejected++;
    }
    return 0;
}

static int push_swap(rpl_pass *p, uint32_t u)
{
    rpl_cand c;
    p->a->stamp[u]++;
    if (!eval_swap(p, u, &c))
        return 0;
    c.stamp = p->a->stamp[u];
    return rpl_cand_heap_push(&p->a->heap, &c);
}

static int push_rep(rpl_pass *p, uint32_t C)
{
    rpl_cand c;
    p->a->stamp[p->n + C]++;
    if (!eval_rep(p, C, &c))
        return 0;
    c.stamp = p->a->stamp[p->n + C];
    return rpl_cand_heap_push(&p->a->heap, &c);
}

void rpl_adapt_member_remove(rpl_pass *p, uint32_t x)
{
    uint32_t c = p->lab[x];
    if (p->mprev[x] != NONE)
        p->mnext[p->mprev[x]] = p->mnext[x];
    else
        p->mhead[c] = p->mnext[x];
    if (p->mnext[x] != NONE)
        p->mprev[p->mnext[x]] = p->mprev[x];
    p->touch[c] = p->epoch;
    p->cbnd[c] -= (uint32_t)rpl_adapt_bnd(p, x);
}

void rpl_adapt_member_add(rpl_pass *p, uint32_t x, uint32_t c)
{
    p->lab[x] = c;
    p->mprev[x] = NONE;
    p->mnext[x] = p->mhead[c];
    if (p->mhead[c] != NONE)
        p->mprev[p->mhead[c]] = x;
    p->mhead[c] = x;
    p->cbnd[c] += (uint32_t)rpl_adapt_bnd(p, x);
    p->touch[c] = p->epoch;
}

/* Moves the quadric q from node x to node y on level j and every coarser level where their
 * ancestors differ. */
void rpl_adapt_move_quadric(rpl_pass *p, const rpl_quadric *q, uint32_t x, uint32_t y)
{
    rpl_adapter *a = p->a;
    for (uint32_t j = p->k + 1;; j++) {
        if (x == y)
            break;
        quadric_sub(a->Qw + a->off[j] + x, q);
        rpl_quadric_add(a->Qw + a->off[j] + y, q);
        if (j + 1 >= a->nlevels)
            break;
        x = a->par[j][x];
        y = a->par[j][y];
    }
}

static int apply_swap(rpl_pass *p, uint32_t u, uint32_t B)
{
    uint32_t A = p->lab[u];
    rpl_adapt_move_quadric(p, &p->Qk[u], A, B);
    rpl_adapt_member_remove(p, u);
    rpl_adapt_member_add(p, u, B);
    p->st->swaps++;
    uint32_t d;
    const uint32_t *r = rpl_topology_ring(p->T, u, &d);
    if (push_swap(p, u))
        return -1;
    for (uint32_t i = 0; i < d; i++)
        if (push_swap(p, r[i]))
            return -1;
    if (push_rep(p, A) || push_rep(p, B))
        return -1;
    return 0;
}

/* Sets C's representative to r2, with the working vids of the chain above. */
void rpl_adapt_set_rep(rpl_pass *p, uint32_t C, uint32_t r2)
{
    rpl_adapter *a = p->a;
    p->crep[C] = r2;
    p->touch[C] = p->epoch;
    uint32_t node = C, v = p->vid[r2];
    for (uint32_t j = p->k + 1;; j++) {
        a->vw[a->off[j] + node] = v;
        if (j + 1 >= a->nlevels || !a->isr[j][node])
            break;
        node = a->par[j][node];
    }
}

static int apply_rep(rpl_pass *p, uint32_t C, uint32_t r2)
{
    rpl_adapt_set_rep(p, C, r2);
    p->st->rep_changes++;
    for (uint32_t m = p->mhead[C]; m != NONE; m = p->mnext[m]) {
        if (push_swap(p, m))
            return -1;
        uint32_t d;
        const uint32_t *r = rpl_topology_ring(p->T, m, &d);
        for (uint32_t i = 0; i < d; i++)
            if (p->lab[r[i]] != C && push_swap(p, r[i]))
                return -1;
    }
    return push_rep(p, C);
}

/* Sets up the pass on level k (members, representatives, flags, threshold). */
static void pass_init(rpl_adapter *a, uint32_t k, rpl_pass *p, rpl_adapt_stats *st)
{
    memset(p, 0, sizeof *p);
    p->a = a;
    p->k = k;
    p->st = st;
    const rpl_level *L = &a->H.levels[k], *N = &a->H.levels[k + 1];
    p->n = L->nverts;
    p->nc = N->nverts;
    p->vid = L->vid;
    p->tris = L->tris;
    p->T = k == 0 ? &a->t0 : &a->tl[k];
    p->lab = a->par[k];
    p->Qk = level_quadrics(a, k);
    p->crep = a->crep;
    p->mhead = a->mhead;
    p->mnext = a->mnext;
    p->mprev = a->mprev;
    p->cbnd = a->cbnd;
    p->frozen = a->frozen;
    p->touch = a->touch;
    p->epoch = 0;
    p->since = 1;
    for (uint32_t c = 0; c < p->nc; c++) {
        p->crep[c] = N->rep[c];
        p->mhead[c] = NONE;
        p->cbnd[c] = 0;
        p->frozen[c] = (p->T->vflags[N->rep[c]] & RPL_VF_NONMANIFOLD) != 0;
    }
    /* the clusters of a non-manifold vertex's neighbours too: their coarse edges and
     * triangles stay as the build made them, so the non-manifold vertex's star stays
     * intact on the coarser levels as well */
    for (uint32_t c = 0; c < p->nc; c++)
        if (p->T->vflags[N->rep[c]] & RPL_VF_NONMANIFOLD) {
            uint32_t d;
            const uint32_t *r = rpl_topology_ring(p->T, N->rep[c], &d);
            for (uint32_t i = 0; i < d; i++)
                p->frozen[p->lab[r[i]]] |= 2;
        }
    for (uint32_t x = p->n; x-- > 0;) {
        uint32_t c = p->lab[x];
        rpl_adapt_member_add(p, x, c);
    }
    p->thr = a->ap.min_gain * level_error(a, k + 1);
}

/* Writes the pass's representatives back into isr[k]. */
void rpl_adapt_pass_finish(rpl_pass *p)
{
    uint8_t *isr = p->a->isr[p->k];
    for (uint32_t x = 0; x < p->n; x++)
        isr[x] = p->crep[p->lab[x]] == x;
}

/* Was node c, or a node next to level-k vertex x's ring, changed since epoch `since`? */
static int touched_near(const rpl_pass *p, uint32_t x, uint32_t since)
{
    if (p->touch[p->lab[x]] >= since)
        return 1;
    uint32_t d;
    const uint32_t *r = rpl_topology_ring(p->T, x, &d);
    for (uint32_t i = 0; i < d; i++)
        if (p->touch[p->lab[r[i]]] >= since)
            return 1;
    return 0;
}

static int cluster_touched_near(const rpl_pass *p, uint32_t c, uint32_t since)
{
    for (uint32_t m = p->mhead[c]; m != NONE; m = p->mnext[m])
        if (touched_near(p, m, since))
            return 1;
    return 0;
}

/* Sweeps: candidates into the heap, then pop and apply until the heap runs dry; a new
 * sweep finds what the earlier moves made possible (candidates refused or below the
 * threshold when they were last scored), until a sweep applies nothing or the budget is
 * spent. The first sweep scores everything when `full`, else (as every later sweep) only
 * the vertices and clusters next to a node changed since p->since: validity and gains are
 * local, so elsewhere nothing changed. */
int rpl_adapt_run_pass(rpl_pass *p, int full)
{
    rpl_adapter *a = p->a;
    uint64_t budget = (uint64_t)a->ap.max_passes * p->n, done = 0;
    uint64_t pops = 0, maxpops = 16 * budget + 1024;
    for (uint32_t sweep = 0; sweep < a->ap.max_sweeps && done < budget; sweep++) {
        int all = full && sweep == 0;
        uint32_t since = p->since;
        p->since = ++p->epoch; /* changes of this sweep carry this epoch */
        rpl_cand_heap_clear(&a->heap);
        for (uint32_t u = 0; u < p->n; u++)
            if ((all || touched_near(p, u, since)) && push_swap(p, u))
                return -1;
        for (uint32_t c = 0; c < p->nc; c++)
            if ((all || cluster_touched_near(p, c, since)) && push_rep(p, c))
                return -1;
        uint64_t before = done;
        rpl_cand e, c;
        while (done < budget && pops++ < maxpops && rpl_cand_heap_pop(&a->heap, &e) == 0) {
            if (e.stamp != a->stamp[e.v])
                continue;
            int is_rep = e.v >= p->n;
            a->stamp[e.v]++;
            int ok = is_rep ? eval_rep(p, e.v - p->n, &c) : eval_swap(p, e.v, &c);
            if (!ok)
                continue;
            if (c.u != e.u || c.cost != e.cost) {
                c.stamp = a->stamp[e.v];
                if (rpl_cand_heap_push(&a->heap, &c))
                    return -1;
                continue;
            }
            if (is_rep ? apply_rep(p, e.v - p->n, e.u) : apply_swap(p, e.v, e.u))
                return -1;
            done++;
        }
        if (done == before)
            break;
    }
    return 0;
}

/* Puts back the compact form saved before level k's pass and rebuilds from it. On failure
 * (out of memory) the compact form is still the saved, valid one and H is marked stale. */
static int restore_level(rpl_adapter *a, uint32_t k)
{
    for (uint32_t j = k; j + 1 < a->nlevels; j++) {
        memcpy(a->par[j], a->bpar[j], (size_t)a->size[j] * sizeof **a->par);
        memcpy(a->isr[j], a->bisr[j], a->size[j]);
    }
    int ok, s = rebuild_from(a, k);
    if (s == RPL_OK)
        s = check_levels(a, k, &ok);
    a->stale = s != RPL_OK;
    return s;
}

/* One level: pass, teleports, rebuild, check; undone when the check fails (the safety net)
 * or when memory runs out half-way. */
static int improve_level(rpl_adapter *a, uint32_t k, rpl_adapt_stats *st)
{
    for (uint32_t j = k; j + 1 < a->nlevels; j++) {
        memcpy(a->bpar[j], a->par[j], (size_t)a->size[j] * sizeof **a->par);
        memcpy(a->bisr[j], a->isr[j], a->size[j]);
    }
    aggregate(a, k == 0 ? 0 : k);
    rpl_pass p;
    pass_init(a, k, &p, st);
    int s = rpl_adapt_run_pass(&p, 1) ? RPL_ERR_NOMEM : RPL_OK;
    if (s == RPL_OK && a->ap.teleport) {
        uint64_t before = st->teleports;
        s = rpl_adapt_teleport(&p, a->ap.max_teleports);
        /* the new clusters settle by swaps */
        if (s == RPL_OK && st->teleports != before && rpl_adapt_run_pass(&p, 0))
            s = RPL_ERR_NOMEM;
    }
    if (s) {
        restore_level(a, k);
        return s;
    }
    rpl_adapt_pass_finish(&p);
    int ok = 0;
    s = rebuild_from(a, k);
    if (s == RPL_OK)
        s = check_levels(a, k, &ok);
    if (s == RPL_ERR_NOMEM) {
        restore_level(a, k);
        return s;
    }
    if (s || !ok) {
        st->reverted++;
        return restore_level(a, k);
    }
    return RPL_OK;
}

/* ---------------------------------------------------------------- API */

void rpl_adapter_free(rpl_adapter *a)
{
    if (!a)
        return;
    /* a partly created adapter: any of the arrays of arrays may be missing */
    for (uint32_t j = 0; j < a->nlevels; j++) {
        if (a->par)
            free(a->par[j]);
        if (a->bpar)
            free(a->bpar[j]);
        if (a->isr)
            free(a->isr[j]);
        if (a->bisr)
            free(a->bisr[j]);
        if (a->tl)
            rpl_topology_free(&a->tl[j]);
    }
    free(a->par);
    free(a->bpar);
    free(a->isr);
    free(a->bisr);
    free(a->tl);
    free(a->size);
    free(a->off);
    rpl_topology_free(&a->t0);
    rpl_hierarchy_free(&a->H);
    free(a->tris0);
    free(a->lock);
    free(a->P);
    free(a->VN);
    free(a->Q0);
    free(a->Qe);
    free(a->frame);
    free(a->Qw);
    free(a->vw);
    free(a->crep);
    free(a->mhead);
    free(a->mnext);
    free(a->mprev);
    free(a->cbnd);
    free(a->frozen);
    free(a->stamp);
    free(a->mark1);
    free(a->mark2);
    free(a->mark3);
    free(a->runs);
    free(a->cands);
    free(a->scratch);
    free(a->moves);
    free(a->touch);
    free(a->pinned);
    rpl_cand_heap_free(&a->heap);
    free(a);
}

static int params_ok(const rpl_adapt_params *p)
{
    return p->min_gain >= 0.0 && isfinite(p->min_gain) && p->max_passes >= 1 && p->max_sweeps >= 1;
}

int rpl_adapter_create(rpl_adapter **out, const rpl_hierarchy *h, const uint32_t *tris,
                       uint32_t ntris, uint32_t nverts, const float *ref_xyz,
                       const rpl_decimate_params *dp, const rpl_adapt_params *ap,
                       rpl_diag *diag)
{
    if (out)
        *out = NULL;
    rpl_adapt_params defp;
    if (!ap) {
        rpl_adapt_default_params(&defp);
        ap = &defp;
    }
    if (!out || !h || !dp || (ntris && !tris) || !nverts || !ref_xyz || !h->nlevels ||
        h->levels[0].nverts != nverts || !params_ok(ap))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "adapt: missing arguments, parameters out of range (min_gain >= 0, "
                        "max_passes >= 1) or a hierarchy of another mesh");
    int st = rpl_hierarchy_validate(h, diag);
    if (st)
        return st;
    for (size_t i = 0; i < 3 * (size_t)nverts; i++)
        if (!isfinite(ref_xyz[i])) {
            rpl_place at = {-1, -1, -1, -1, (int64_t)(i / 3)};
            return rpl_fail(diag, RPL_ERR_NONFINITE, at,
                            "adapt: reference vertex %zu: coordinate is NaN or infinite", i / 3);
        }
    rpl_adapter *a = calloc(1, sizeof *a);
    if (!a)
        return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "adapt: out of memory");
    a->n0 = nverts;
    a->ntris0 = ntris;
    a->dp = *dp;
    a->ap = *ap;
    uint32_t L = h->nlevels;
    a->nlevels = L;
    size_t n0 = nverts, tot = 0;
    a->tris0 = malloc((ntris ? 3 * (size_t)ntris : 1) * sizeof *a->tris0);
    a->par = calloc(L, sizeof *a->par);
    a->bpar = calloc(L, sizeof *a->bpar);
    a->isr = calloc(L, sizeof *a->isr);
    a->bisr = calloc(L, sizeof *a->bisr);
    a->tl = calloc(L, sizeof *a->tl);
    a->size = calloc(L, sizeof *a->size);
    a->off = calloc(L + 1, sizeof *a->off);
    if (!a->tris0 || !a->par || !a->bpar || !a->isr || !a->bisr || !a->tl || !a->size ||
        !a->off)
        goto nomem;
    if (ntris)
        memcpy(a->tris0, tris, 3 * (size_t)ntris * sizeof *tris);
    for (uint32_t j = 0; j < L; j++) {
        a->size[j] = h->levels[j].nverts;
        a->off[j] = tot;
        tot += a->size[j];
    }
    a->off[L] = tot;
    for (uint32_t j = 0; j + 1 < L; j++) {
        size_t n = a->size[j] ? a->size[j] : 1;
        a->par[j] = malloc(n * sizeof **a->par);
        a->bpar[j] = malloc(n * sizeof **a->bpar);
        a->isr[j] = malloc(n);
        a->bisr[j] = malloc(n);
        if (!a->par[j] || !a->bpar[j] || !a->isr[j] || !a->bisr[j])
            goto nomem;
        memcpy(a->par[j], h->levels[j].parent, a->size[j] * sizeof **a->par);
        for (uint32_t x = 0; x < a->size[j]; x++)
            a->isr[j][x] = (uint8_t)rpl_hierarchy_is_even(h, j + 1, x);
    }
    a->lock = malloc(n0);
    a->P = malloc(3 * n0 * sizeof *a->P);
    a->VN = malloc(3 * n0 * sizeof *a->VN);
    a->Q0 = malloc(n0 * sizeof *a->Q0);
    a->Qe = malloc(n0 * sizeof *a->Qe);
    a->frame = malloc(3 * n0 * sizeof *a->frame);
    a->Qw = malloc(tot * sizeof *a->Qw);
    a->vw = malloc(tot * sizeof *a->vw);
    a->crep = malloc(n0 * sizeof *a->crep);
    a->mhead = malloc(n0 * sizeof *a->mhead);
    a->mnext = malloc(n0 * sizeof *a->mnext);
    a->mprev = malloc(n0 * sizeof *a->mprev);
    a->cbnd = malloc(n0 * sizeof *a->cbnd);
    a->frozen = malloc(n0);
    a->stamp = calloc(2 * n0, sizeof *a->stamp);
    a->mark1 = calloc(n0, sizeof *a->mark1);
    a->mark2 = calloc(n0, sizeof *a->mark2);
    a->mark3 = calloc(n0, sizeof *a->mark3);
    a->runs = malloc(n0 * sizeof *a->runs);
    a->cands = malloc(n0 * sizeof *a->cands);
    /* rebuild_from's permutations (3 * n0) or coarser_unchanged's triangles (6 per
     * triangle at a vertex, at most 6 * ntris) */
    a->scratch = malloc((3 * n0 + 6 * (size_t)ntris) * sizeof *a->scratch);
    a->moves = malloc(2 * n0 * sizeof *a->moves);
    a->touch = malloc(n0 * sizeof *a->touch);
    a->pinned = malloc(n0);
    if (!a->moves || !a->touch || !a->pinned || !a->Qe || !a->frame || !a->lock || !a->P ||
        !a->VN || !a->Q0 || !a->Qw || !a->vw || !a->crep || !a->mhead ||
        !a->mnext || !a->mprev || !a->cbnd || !a->frozen || !a->stamp || !a->mark1 ||
        !a->mark2 || !a->mark3 || !a->runs || !a->cands || !a->scratch)
        goto nomem;
    st = rpl_hierarchy_init(&a->H, NULL, a->tris0, ntris, nverts);
    if (st)
        goto fail;
    st = rpl_topology_build(&a->t0, NULL, a->H.levels[0].tris, a->H.levels[0].ntris, nverts, NULL);
    if (st)
        goto fail;
    rpl_decimate_center(ref_xyz, nverts, a->P);
    rpl_decimate_locks(&a->t0, a->P, dp, a->lock);
    int ok;
    st = rebuild_from(a, 0);
    if (st == RPL_OK)
        st = check_levels(a, 0, &ok);
    if (st)
        goto fail;
    *out = a;
    return RPL_OK;
nomem:
    st = RPL_ERR_NOMEM;
fail:
    rpl_adapter_free(a);
    return rpl_fail(diag, st, RPL_NOWHERE, "adapt: %s", rpl_strerror(st));
}

int rpl_adapter_improve(rpl_adapter *a, const float *xyz, rpl_adapt_stats *st)
{
    if (!a || !xyz)
        return RPL_ERR_INVALID_ARG;
    rpl_adapt_stats local;
    if (!st) {
        memset(&local, 0, sizeof local);
        st = &local;
    }
    int s = load_frame(a, xyz);
    if (s)
        return s;
    if (a->stale) { /* an earlier call ran out of memory while rebuilding */
        int ok;
        s = rebuild_from(a, 0);
        if (s == RPL_OK)
            s = check_levels(a, 0, &ok);
        if (s)
            return s;
        a->stale = 0;
    }
    st->error_before += total_error(a);
    for (uint32_t k = a->ap.first_level; k + 1 < a->nlevels; k++) {
        s = improve_level(a, k, st);
        if (s)
            return s;
    }
    st->error_after += total_error(a);
    return RPL_OK;
}

int rpl_adapter_get(const rpl_adapter *a, rpl_hierarchy *out, rpl_diag *diag)
{
    if (!a || !out)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "adapt: no adapter or output");
    int st = rpl_hierarchy_from_parents(out, NULL, a->tris0, a->ntris0, a->n0, a->nlevels,
                                        (const uint32_t *const *)a->par,
                                        (const uint8_t *const *)a->isr, diag);
    if (st)
        return st;
    st = rpl_hierarchy_validate(out, diag);
    if (st)
        rpl_hierarchy_free(out);
    return st;
}

int rpl_adapter_error(rpl_adapter *a, const rpl_hierarchy *h, const float *xyz, double *err)
{
    if (!a || !h || !xyz || !err || !h->nlevels || h->levels[0].nverts != a->n0)
        return RPL_ERR_INVALID_ARG;
    int s = load_frame(a, xyz);
    if (s)
        return s;
    /* level 0's quadrics stay (the frame cache); ping-pong between two n0-sized arrays */
    const rpl_quadric *qa = a->Q0;
    rpl_quadric *qb = a->Qe;
    double e = 0.0;
    for (uint32_t j = 1; j < h->nlevels; j++) {
        const rpl_level *F = &h->levels[j - 1], *C = &h->levels[j];
        memset(qb, 0, (size_t)C->nverts * sizeof *qb);
        for (uint32_t x = 0; x < F->nverts; x++)
            rpl_quadric_add(&qb[F->parent[x]], &qa[x]);
        for (uint32_t c = 0; c < C->nverts; c++)
            e += rpl_quadric_eval(&qb[c], a->P + 3 * (size_t)C->vid[c]);
        qa = qb;
        qb = qb == a->Qe ? a->Qw : a->Qe;
    }
    *err = e;
    return RPL_OK;
}
