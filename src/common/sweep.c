/* The start rows and the wave schedule of σ(M_k)'s Gauss-Seidel sweeps; sweep.h states why
 * the schedule gives the sequential sweep's bits. */
#include "common/sweep.h"

#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

#define NONE UINT32_MAX
#define LANES RPL_SWEEP_LANES

void rpl_sweep_plan_free(rpl_sweep_plan *s)
{
    if (!s)
        return;
    rpl_mem *m = s->mem;
    rpl_free(m, s->gstart);
    rpl_free(m, s->vert);
    rpl_free(m, s->nbr);
    rpl_free(m, s->w);
    rpl_free(m, s->bvert);
    rpl_free(m, s->bstart);
    rpl_free(m, s->bnbr);
    rpl_free(m, s->bw);
    rpl_free(m, s->voff);
    memset(s, 0, sizeof *s);
}

/* A scheduled vertex: its wave, the lengths of its row's swept and fixed parts, and its
 * position in the sweep order. */
typedef struct sched {
    uint32_t wave, len, blen, i;
} sched;

static void permute_sched(sched *q, uint32_t nq, uint32_t *perm);

/* Sorts q[0 .. nq), built in increasing i, by (wave, len, i) in linear time, with no memory
 * of its own: a stable counting sort of the indices by len, then one by wave (LSD radix;
 * i is unique, so this is the order any sort on (wave, len, i) gives), then q permuted in
 * place. by_len, by_wave: nq entries of scratch; count: max(nwaves, maxlen + 1) entries. */
static void sort_sched(sched *q, uint32_t nq, uint32_t nwaves, uint32_t maxlen,
                       uint32_t *by_len, uint32_t *by_wave, uint32_t *count)
{
    memset(count, 0, sizeof *count * ((size_t)maxlen + 1));
    for (uint32_t n = 0; n < nq; n++)
        count[q[n].len]++;
    for (uint32_t k = 0, sum = 0; k <= maxlen; k++) {
        uint32_t c = count[k];
        count[k] = sum;
        sum += c;
    }
    for (uint32_t n = 0; n < nq; n++)
        by_len[count[q[n].len]++] = n;
    memset(count, 0, sizeof *count * (size_t)nwaves);
    for (uint32_t n = 0; n < nq; n++)
        count[q[n].wave]++;
    for (uint32_t k = 0, sum = 0; k < nwaves; k++) {
        uint32_t c = count[k];
        count[k] = sum;
        sum += c;
    }
    for (uint32_t n = 0; n < nq; n++)
        by_wave[count[q[by_len[n]].wave]++] = by_len[n];
    permute_sched(q, nq, by_wave);
}

/* Entry j of row v enters the sweep groups (not the even part). */
#define SWEPT(j) (!fixed || !fixed[rows->nbr[j]])

/* Vertices q[x] and q[y] (the rows of odd[q[.].i]) conflict: one's row holds the other. */
static int conflict(const sched *qx, const sched *qy, const rpl_relax_rows *rows,
                    const uint32_t *odd)
{
    const uint32_t vx = odd[qx->i], vy = odd[qy->i];
    for (uint32_t j = rows->start[vx]; j < rows->start[vx + 1]; j++)
        if (rows->nbr[j] == vy)
            return 1;
    for (uint32_t j = rows->start[vy]; j < rows->start[vy + 1]; j++)
        if (rows->nbr[j] == vx)
            return 1;
    return 0;
}

/* Candidates of the next wave a wave's last group looks at. */
#define PULL_TRIES 32

/* The groups of q (sorted by wave, len, i): each wave's vertices LANES at a time, and a
 * wave's last group, when it has lanes left, takes vertices of the next wave (wave + 1) that
 * conflict with none of its members and whose rows are no longer than its longest (so the
 * group gains no entry row). Such a vertex may run there: every vertex it conflicts with
 * is in a wave below (in an earlier group, or pulled into one) or above (later), since a
 * vertex's wave is above every earlier and below every later one it conflicts with, so the
 * sweep's order between conflicting vertices is kept and the bits are the sequential
 * sweep's. Writes the new order of q's entries into perm and each group's end (in that
 * order) into gend; returns the group count. mark: nq words of scratch. */
static uint32_t pack_groups(const sched *q, uint32_t nq, const rpl_relax_rows *rows,
                            const uint32_t *odd, uint32_t *perm, uint32_t *gend,
                            uint32_t *mark)
{
    memset(mark, 0, sizeof *mark * (size_t)nq);
    uint32_t out = 0, ng = 0;
    for (uint32_t a = 0, b; a < nq; a = b) {
        for (b = a; b < nq && q[b].wave == q[a].wave; b++)
            ;
        uint32_t in_group = 0;
        for (uint32_t x = a; x < b; x++) {
            if (mark[x])
                continue;
            perm[out++] = x;
            if (++in_group == LANES) {
                gend[ng++] = out;
                in_group = 0;
            }
        }
        if (!in_group)
            continue;
        /* the last group: its members are perm[out - in_group .. out), the longest last */
        const uint32_t g0 = out - in_group, longest = q[perm[out - 1]].len;
        uint32_t c = b, e = b;
        while (e < nq && q[e].wave == q[a].wave + 1)
            e++;
        for (uint32_t y = e, tries = 0; y-- > c && in_group < LANES && tries < PULL_TRIES;) {
            if (q[y].len > longest)
                continue;
            tries++;
            int free = 1;
            for (uint32_t m = g0; m < out && free; m++)
                free = !conflict(&q[perm[m]], &q[y], rows, odd);
            if (free) {
                mark[y] = 1;
                perm[out++] = y;
                in_group++;
            }
        }
        gend[ng++] = out;
    }
    return ng;
}

/* Reorders q in place so that q[n] is the old q[perm[n]] (perm is used up). */
static void permute_sched(sched *q, uint32_t nq, uint32_t *perm)
{
    for (uint32_t n = 0; n < nq; n++) {
        if (perm[n] == n)
            continue;
        sched first = q[n];
        uint32_t j = n;
        for (;;) {
            uint32_t k = perm[j];
            perm[j] = j;
            if (k == n) {
                q[j] = first;
                break;
            }
            q[j] = q[k];
            j = k;
        }
    }
}

/* The longest row of group q[g0 .. g1). */
static uint32_t group_len(const sched *q, uint32_t g0, uint32_t g1)
{
    uint32_t n = 0;
    for (uint32_t x = g0; x < g1; x++)
        if (q[x].len > n)
            n = q[x].len;
    return n;
}

/* The lane offsets of stride 4 (rpl_sweep_plan.voff) of a plan built with stride 4; called
 * once its build's scratch is freed, as rpl_sweep_plan_set_stride() would be (the same
 * allocations in the same order: src/decode/memory.c's count). Vertices are below nverts <=
 * UINT32_MAX / 4 (the build's test), so 4 * v fits. */
static int make_voff(rpl_sweep_plan *s)
{
    s->voff = rpl_alloc(s->mem, sizeof(uint32_t) * LANES * (s->ngroups ? s->ngroups : 1));
    if (!s->voff)
        return RPL_ERR_NOMEM;
    for (size_t i = 0; i < (size_t)LANES * s->ngroups; i++)
        s->voff[i] = 4 * (s->vert[i] != RPL_SWEEP_NONE ? s->vert[i] : s->vert[i - i % LANES]);
    return RPL_OK;
}

int rpl_sweep_plan_build(rpl_sweep_plan *s, rpl_mem *mem, const rpl_relax_rows *rows,
                         uint32_t nverts, const uint32_t *odd, uint32_t nodd,
                         const uint8_t *fixed)
{
    return rpl_sweep_plan_build_at(s, mem, rows, nverts, odd, nodd, fixed, 3);
}

int rpl_sweep_plan_build_at(rpl_sweep_plan *s, rpl_mem *mem, const rpl_relax_rows *rows,
                            uint32_t nverts, const uint32_t *odd, uint32_t nodd,
                            const uint8_t *fixed, uint32_t stride)
{
    memset(s, 0, sizeof *s);
    s->mem = mem;
    if (stride != 3 && stride != 4)
        return RPL_ERR_INVALID_ARG;
    if (nverts > UINT32_MAX / 4) /* entries hold the stride (3 or 4) * the neighbour's index */
        return RPL_ERR_NOMEM;
    s->stride = stride;
    uint32_t *pos = rpl_alloc(mem, sizeof(uint32_t) * (nverts ? nverts : 1));
    uint32_t *wave = rpl_alloc(mem, sizeof(uint32_t) * (nodd ? nodd : 1));
    uint32_t *minw = rpl_calloc(mem, nodd ? nodd : 1, sizeof(uint32_t));
    sched *q = rpl_alloc(mem, sizeof *q * (nodd ? nodd : 1));
    uint32_t maxlen = 0;
    int st = RPL_ERR_NOMEM;
    if (!pos || !wave || !minw || !q)
        goto done;
    for (uint32_t v = 0; v < nverts; v++)
        pos[v] = NONE;
    for (uint32_t i = 0; i < nodd; i++)
        pos[odd[i]] = i;
    /* The schedule: q[0 .. nq) are the vertices with a non-empty row, in sweep order (an
     * empty row never moves its vertex), each with its wave: above every earlier
     * conflicting vertex (a row containing the other, either way). Everything below is
     * counted and filled from q alone. */
    uint32_t nq = 0;
    for (uint32_t i = 0; i < nodd; i++) {
        uint32_t a = rows->start[odd[i]], b = rows->start[odd[i] + 1];
        if (a == b) {
            wave[i] = NONE;
            continue;
        }
        uint32_t lev = minw[i];
        for (uint32_t j = a; j < b; j++) {
            uint32_t pi = pos[rows->nbr[j]];
            if (pi < i && wave[pi] != NONE && wave[pi] + 1 > lev)
                lev = wave[pi] + 1;
        }
        wave[i] = lev;
        uint32_t len = 0;
        for (uint32_t j = a; j < b; j++) {
            uint32_t pi = pos[rows->nbr[j]];
            if (pi != NONE && pi > i && minw[pi] < lev + 1)
                minw[pi] = lev + 1;
            len += SWEPT(j);
        }
        q[nq].wave = lev;
        q[nq].len = len;
        q[nq].blen = (b - a) - len;
        q[nq].i = i;
        nq++;
        if (len > maxlen)
            maxlen = len;
        if (lev + 1 > s->nwaves)
            s->nwaves = lev + 1;
    }
    if (fixed) {
        /* the fixed part of every scheduled row, in sweep order (q is not sorted yet) */
        size_t nb = 0;
        for (uint32_t n = 0; n < nq; n++)
            nb += q[n].blen;
        if (nb > UINT32_MAX)
            goto done;
        s->nbase = nq;
        s->bvert = rpl_alloc(mem, sizeof(uint32_t) * (nq ? nq : 1));
        s->bstart = rpl_alloc(mem, sizeof(uint32_t) * ((size_t)nq + 1));
        s->bnbr = rpl_alloc(mem, sizeof(uint32_t) * (nb ? nb : 1));
        s->bw = rpl_alloc(mem, sizeof(double) * (nb ? nb : 1));
        if (!s->bvert || !s->bstart || !s->bnbr || !s->bw)
            goto done;
        uint32_t at = 0;
        for (uint32_t n = 0; n < nq; n++) {
            uint32_t v = odd[q[n].i];
            s->bvert[n] = v;
            s->bstart[n] = at;
            for (uint32_t j = rows->start[v]; j < rows->start[v + 1]; j++)
                if (!SWEPT(j)) {
                    s->bnbr[at] = stride * rows->nbr[j];
                    s->bw[at++] = rows->w[j];
                }
        }
        s->bstart[nq] = at;
    }
    /* wave, minw and pos are free now: the sort's scratch (nq <= nodd; a row's swept
     * entries are distinct vertices other than its own, so maxlen < nverts, and the waves
     * nwaves <= nq) */
    sort_sched(q, nq, s->nwaves, maxlen, wave, minw, pos);
    /* Groups (wave: their ends, minw: the order, pos: the marks): a group is as long as
     * its longest row */
    const uint32_t ngroups = pack_groups(q, nq, rows, odd, minw, wave, pos);
    permute_sched(q, nq, minw);
    const uint32_t *gend = wave;
    size_t nrows = 0;
    for (uint32_t g = 0, g0 = 0; g < ngroups; g0 = gend[g++])
        nrows += group_len(q, g0, gend[g]);
    if (nrows > UINT32_MAX)
        goto done;
    s->ngroups = ngroups;
    s->gstart = rpl_alloc(mem, sizeof(uint32_t) * ((size_t)ngroups + 1));
    s->vert = rpl_alloc(mem, sizeof(uint32_t) * LANES * (ngroups ? ngroups : 1));
    s->nbr = rpl_alloc(mem, sizeof(uint32_t) * LANES * (nrows ? nrows : 1));
    s->w = rpl_alloc(mem, sizeof(double) * LANES * (nrows ? nrows : 1));
    if (!s->gstart || !s->vert || !s->nbr || !s->w)
        goto done;
    uint32_t r0 = 0;
    for (uint32_t g = 0, g0 = 0; g < ngroups; g++) {
        const uint32_t g1 = gend[g], len = group_len(q, g0, g1);
        s->gstart[g] = r0;
        for (uint32_t l = 0; l < LANES; l++) {
            /* an unused lane repeats lane 0's neighbours with weight 0; padding repeats a
             * neighbour of the lane's row (scheduled rows are not empty) with weight 0 */
            uint32_t v = odd[q[g0 + (l < g1 - g0 ? l : 0)].i];
            uint32_t a = rows->start[v], b = rows->start[v + 1], j = a, pad = rows->nbr[a];
            s->vert[(size_t)g * LANES + l] = l < g1 - g0 ? v : RPL_SWEEP_NONE;
            for (uint32_t r = 0; r < len; r++) {
                size_t at = ((size_t)r0 + r) * LANES + l;
                while (j < b && !SWEPT(j))
                    j++;
                if (j < b) {
                    pad = rows->nbr[j];
                    s->nbr[at] = stride * rows->nbr[j];
                    s->w[at] = l < g1 - g0 ? rows->w[j] : 0.0;
                    j++;
                } else {
                    s->nbr[at] = stride * pad;
                    s->w[at] = 0.0;
                }
            }
        }
        r0 += len;
        g0 = g1;
    }
    s->gstart[ngroups] = r0;
    st = RPL_OK;
done:
    rpl_free(mem, pos);
    rpl_free(mem, wave);
    rpl_free(mem, minw);
    rpl_free(mem, q);
    if (st >= 0 && stride == 4)
        st = make_voff(s);
    if (st < 0)
        rpl_sweep_plan_free(s);
    return st;
}

int rpl_sweep_plan_set_stride(rpl_sweep_plan *s, uint32_t stride)
{
    if (stride != 3 && stride != 4)
        return RPL_ERR_INVALID_ARG;
    const size_t n = (size_t)s->gstart[s->ngroups] * LANES, nb = s->nbase ? s->bstart[s->nbase] : 0;
    if (stride == s->stride)
        return RPL_OK;
    /* from 4 to 3 offsets shrink; from 3 to 4 they grow by 4/3 (checked) */
    for (size_t i = 0; stride == 4 && i < n; i++)
        if (s->nbr[i] / 3 > UINT32_MAX / 4)
            return RPL_ERR_NOMEM;
    for (size_t i = 0; stride == 4 && i < nb; i++)
        if (s->bnbr[i] / 3 > UINT32_MAX / 4)
            return RPL_ERR_NOMEM;
    uint32_t *voff = NULL;
    if (stride == 4) {
        voff = rpl_alloc(s->mem, sizeof(uint32_t) * LANES * (s->ngroups ? s->ngroups : 1));
        if (!voff)
            return RPL_ERR_NOMEM;
        for (size_t i = 0; i < (size_t)LANES * s->ngroups; i++) {
            uint32_t v = s->vert[i] != RPL_SWEEP_NONE ? s->vert[i] : s->vert[i - i % LANES];
            if (v > UINT32_MAX / 4) {
                rpl_free(s->mem, voff);
                return RPL_ERR_NOMEM;
            }
            voff[i] = 4 * v;
        }
    }
    rpl_free(s->mem, s->voff);
    s->voff = voff;
    /* offsets are stride * index: constant divisors (a multiply each, not a division) */
    if (stride == 4) {
        for (size_t i = 0; i < n; i++)
            s->nbr[i] = s->nbr[i] / 3 * 4;
        for (size_t i = 0; i < nb; i++)
            s->bnbr[i] = s->bnbr[i] / 3 * 4;
    } else {
        for (size_t i = 0; i < n; i++)
            s->nbr[i] = s->nbr[i] / 4 * 3;
        for (size_t i = 0; i < nb; i++)
            s->bnbr[i] = s->bnbr[i] / 4 * 3;
    }
    s->stride = stride;
    return RPL_OK;
}

/* One lane's products of entry row r (spelt out: the compiler keeps the 12 sums in registers;
 * with arrays indexed by a lane loop gcc keeps them in memory, and every addition then waits
 * on a store). */
#define LANE(l, s0, s1, s2)                                                                   \
    do {                                                                                      \
        const double *p_ = x + nb[l];                                                         \
        const double w_ = w[l];                                                               \
        s0 += w_ * p_[0];                                                                     \
        s1 += w_ * p_[1];                                                                     \
        s2 += w_ * p_[2];                                                                     \
    } while (0)

/* The C reference reads and writes the first three doubles of a vertex only (with stride 4
 * the fourth stays what it was: 0 in the pyramid's arrays, as the vector kernels keep it). */
static inline void put(double *x, size_t stride, uint32_t v, double step, double s0, double s1,
                       double s2)
{
    if (v == RPL_SWEEP_NONE)
        return;
    double *y = x + stride * v;
    if (step == 1.0) {
        y[0] = s0;
        y[1] = s1;
        y[2] = s2;
    } else {
        y[0] = (1.0 - step) * y[0] + step * s0;
        y[1] = (1.0 - step) * y[1] + step * s1;
        y[2] = (1.0 - step) * y[2] + step * s2;
    }
}

#if RPL_SWEEP_LANES != 4
#error "rpl_sweep_run is written for 4 lanes"
#endif

void rpl_sweep_base(const rpl_sweep_plan *s, const double *x, double *base)
{
    for (uint32_t i = 0; i < s->nbase; i++) {
        double s0 = 0, s1 = 0, s2 = 0;
        for (uint32_t j = s->bstart[i]; j < s->bstart[i + 1]; j++) {
            const double *p = x + s->bnbr[j];
            s0 += s->bw[j] * p[0];
            s1 += s->bw[j] * p[1];
            s2 += s->bw[j] * p[2];
        }
        double *y = base + (size_t)s->stride * s->bvert[i];
        y[0] = s0;
        y[1] = s1;
        y[2] = s2;
    }
}

/* The initial value of a lane's sums: its fixed part, or 0. */
#define INIT(l, s0, s1, s2)                                                                   \
    do {                                                                                      \
        if (base && vert[l] != RPL_SWEEP_NONE) {                                              \
            const double *b_ = base + stride * vert[l];                                       \
            s0 = b_[0];                                                                       \
            s1 = b_[1];                                                                       \
            s2 = b_[2];                                                                       \
        }                                                                                     \
    } while (0)

void rpl_sweep_run(const rpl_sweep_plan *s, double step, double *x, const double *base)
{
    const size_t stride = s->stride;
    const uint32_t *vert = s->vert;
    for (uint32_t g = 0; g < s->ngroups; g++, vert += LANES) {
        const uint32_t r0 = s->gstart[g], r1 = s->gstart[g + 1];
        const uint32_t *nb = s->nbr + (size_t)r0 * LANES;
        const double *w = s->w + (size_t)r0 * LANES;
        /* 4 independent sums per coordinate: each one's additions in its row's order. */
        double a0 = 0, a1 = 0, a2 = 0, b0 = 0, b1 = 0, b2 = 0;
        double c0 = 0, c1 = 0, c2 = 0, d0 = 0, d1 = 0, d2 = 0;
        INIT(0, a0, a1, a2);
        INIT(1, b0, b1, b2);
        INIT(2, c0, c1, c2);
        INIT(3, d0, d1, d2);
        for (uint32_t r = r0; r < r1; r++, nb += LANES, w += LANES) {
            LANE(0, a0, a1, a2);
            LANE(1, b0, b1, b2);
            LANE(2, c0, c1, c2);
            LANE(3, d0, d1, d2);
        }
        put(x, stride, vert[0], step, a0, a1, a2);
        put(x, stride, vert[1], step, b0, b1, b2);
        put(x, stride, vert[2], step, c0, c1, c2);
        put(x, stride, vert[3], step, d0, d1, d2);
    }
}

#undef LANE
#undef INIT
#undef SWEPT

void rpl_start_plan_free(rpl_start_plan *s)
{
    if (!s)
        return;
    rpl_free(s->mem, s->vert);
    rpl_free(s->mem, s->start);
    rpl_free(s->mem, s->nbr);
    rpl_free(s->mem, s->w);
    rpl_free(s->mem, s->cluster);
    memset(s, 0, sizeof *s);
}

/* Appends vertex v's start row: its interp row restricted to the placed vertices,
 * renormalised (when row_first and the kept weights exceed RPL_START_MIN_WEIGHT), else the
 * mean of its placed 1-ring neighbours, else nothing (v keeps its cluster's position). With
 * s->nbr NULL only counts (*at entries, s->n rows): the sizing pass. */
static void start_row(rpl_start_plan *s, uint32_t *at, uint32_t v, int row_first,
                      const uint8_t *placed, const rpl_topology *t, const rpl_relax_rows *rows)
{
    const int fill = s->nbr != NULL;
    uint32_t b0 = *at;
    if (row_first) {
        double sum = 0.0;
        for (uint32_t j = rows->start[v]; j < rows->start[v + 1]; j++)
            if (placed[rows->nbr[j]])
                sum += rows->w[j];
        if (sum > RPL_START_MIN_WEIGHT) {
            for (uint32_t j = rows->start[v]; j < rows->start[v + 1]; j++)
                if (placed[rows->nbr[j]]) {
                    if (fill) {
                        s->nbr[*at] = rows->nbr[j];
                        s->w[*at] = rows->w[j] / sum;
                    }
                    (*at)++;
                }
        }
    }
    if (*at == b0) {
        /* the placed neighbours in ring order, then their weight (one ring scan a pass) */
        uint32_t m, cnt = 0;
        const uint32_t *ring = rpl_topology_ring(t, v, &m);
        if (fill) {
            uint32_t *nbr = s->nbr + *at;
            for (uint32_t j = 0; j < m; j++)
                if (placed[ring[j]])
                    nbr[cnt++] = ring[j];
            const double w = cnt ? 1.0 / cnt : 0.0;
            for (uint32_t j = 0; j < cnt; j++)
                s->w[*at + j] = w;
        } else {
            for (uint32_t j = 0; j < m; j++)
                cnt += placed[ring[j]] != 0;
        }
        *at += cnt;
    }
    if (*at == b0)
        return;
    if (fill) {
        s->vert[s->n] = v;
        s->start[s->n] = b0;
    }
    s->n++;
}

/* RPL_START_PROPAGATE's layers: the odd vertices in order of their 1-ring distance to the
 * evens, then of index: order[lstart[L - 1] .. lstart[L]) is layer L (L >= 1; vertices that
 * no path of odd vertices connects to an even are in none). One breadth-first search, so
 * linear time whatever the hierarchy (the layer-by-layer rescans this replaces took
 * quadratic time on long chains of odd vertices). */
typedef struct layers {
    rpl_mem *mem;
    uint32_t n;       /* layers */
    uint32_t *order;  /* nodd */
    uint32_t *lstart; /* n + 1 */
} layers;

static void layers_free(layers *y)
{
    rpl_free(y->mem, y->order);
    rpl_free(y->mem, y->lstart);
}

static int layers_build(layers *y, rpl_mem *mem, const rpl_hierarchy *h, uint32_t k,
                        const rpl_topology *t, const uint32_t *odd, uint32_t nodd)
{
    const uint32_t V = t->nverts;
    memset(y, 0, sizeof *y);
    y->mem = mem;
    uint32_t *dist = rpl_alloc(mem, sizeof(uint32_t) * (V ? V : 1));
    uint32_t *queue = rpl_alloc(mem, sizeof(uint32_t) * (V ? V : 1));
    y->order = rpl_alloc(mem, sizeof(uint32_t) * (nodd ? nodd : 1));
    y->lstart = rpl_calloc(mem, (size_t)nodd + 2, sizeof(uint32_t));
    if (!dist || !queue || !y->order || !y->lstart) {
        rpl_free(mem, dist);
        rpl_free(mem, queue);
        layers_free(y);
        return RPL_ERR_NOMEM;
    }
    uint32_t head = 0, tail = 0;
    for (uint32_t v = 0; v < V; v++) {
        dist[v] = rpl_hierarchy_is_even(h, k, v) ? 0 : NONE;
        if (!dist[v])
            queue[tail++] = v;
    }
    while (head < tail) {
        uint32_t u = queue[head++], m;
        const uint32_t *ring = rpl_topology_ring(t, u, &m);
        for (uint32_t j = 0; j < m; j++)
            if (dist[ring[j]] == NONE) {
                dist[ring[j]] = dist[u] + 1;
                queue[tail++] = ring[j];
            }
    }
    /* counting sort of the reached odd vertices by layer, stable (increasing index) */
    for (uint32_t i = 0; i < nodd; i++) {
        uint32_t L = dist[odd[i]];
        if (L != NONE) {
            y->lstart[L]++; /* L <= nodd: each layer holds an odd vertex */
            if (L > y->n)
                y->n = L;
        }
    }
    /* lstart[L] becomes layer L's start, the cursor of the fill, which leaves it at the
     * layer's end: the start of layer L + 1, as the layout wants (lstart[0] stays 0) */
    for (uint32_t L = 1, sum = 0; L <= y->n; L++) {
        uint32_t c = y->lstart[L];
        y->lstart[L] = sum;
        sum += c;
    }
    for (uint32_t i = 0; i < nodd; i++) {
        uint32_t L = dist[odd[i]];
        if (L != NONE)
            y->order[y->lstart[L]++] = odd[i];
    }
    rpl_free(mem, dist);
    rpl_free(mem, queue);
    return RPL_OK;
}

/* Every start row of the level into s (or, with s->nbr NULL, their count); placed starts as
 * the even flags and ends with every vertex placed that the mode places. */
static void start_rows(rpl_start_plan *s, uint32_t *at, rpl_sweep_start mode,
                       const rpl_hierarchy *h, uint32_t k, const rpl_topology *t,
                       const rpl_relax_rows *rows, const uint32_t *odd, uint32_t nodd,
                       const layers *y, uint8_t *placed)
{
    for (uint32_t v = 0; v < t->nverts; v++)
        placed[v] = (uint8_t)rpl_hierarchy_is_even(h, k, v);
    s->n = 0;
    *at = 0;
    if (mode == RPL_START_EVEN_ROW || mode == RPL_START_EVEN_MEAN) {
        for (uint32_t i = 0; i < nodd; i++)
            start_row(s, at, odd[i], mode == RPL_START_EVEN_ROW, placed, t, rows);
    } else if (mode == RPL_START_PROPAGATE) {
        /* layer by layer, in increasing index, each from the vertices placed before its
         * layer */
        for (uint32_t L = 0; L < y->n; L++) {
            for (uint32_t i = y->lstart[L]; i < y->lstart[L + 1]; i++)
                start_row(s, at, y->order[i], 1, placed, t, rows);
            for (uint32_t i = y->lstart[L]; i < y->lstart[L + 1]; i++)
                placed[y->order[i]] = 1;
        }
    }
}

/* The plan's cluster list (sweep.h): the rows in order, a vertex read while not yet written
 * keeps its cluster position; so does a vertex no row writes. flag: V bytes of scratch. */
static int cluster_list(rpl_start_plan *s, uint32_t V, uint8_t *flag)
{
    enum { WRITTEN = 1, READ = 2 };
    s->ncluster = V;
    s->cluster = NULL;
    memset(flag, 0, V);
    for (uint32_t i = 0; i < s->n; i++) {
        for (uint32_t j = s->start[i]; j < s->start[i + 1]; j++)
            if (!(flag[s->nbr[j]] & WRITTEN))
                flag[s->nbr[j]] |= READ;
        flag[s->vert[i]] |= WRITTEN;
    }
    uint32_t n = 0;
    for (uint32_t v = 0; v < V; v++)
        n += flag[v] != WRITTEN;
    if (n == V)
        return RPL_OK; /* every vertex (RPL_START_CLUSTER's empty plan) */
    s->cluster = rpl_alloc(s->mem, sizeof(uint32_t) * (n ? n : 1));
    if (!s->cluster)
        return RPL_ERR_NOMEM;
    s->ncluster = n;
    n = 0;
    for (uint32_t v = 0; v < V; v++)
        if (flag[v] != WRITTEN)
            s->cluster[n++] = v;
    return RPL_OK;
}

int rpl_start_plan_build(rpl_start_plan *s, rpl_mem *mem, rpl_sweep_start mode,
                         const rpl_hierarchy *h, uint32_t k, const rpl_topology *t,
                         const rpl_relax_rows *rows, const uint32_t *odd, uint32_t nodd)
{
    memset(s, 0, sizeof *s);
    s->mem = mem;
    s->stride = 3;
    if ((unsigned)mode >= RPL_START_COUNT)
        return RPL_ERR_INVALID_ARG;
    const uint32_t V = t->nverts;
    layers y;
    memset(&y, 0, sizeof y);
    if (mode == RPL_START_PROPAGATE && layers_build(&y, mem, h, k, t, odd, nodd) < 0)
        return RPL_ERR_NOMEM;
    uint8_t *placed = rpl_alloc(mem, V ? V : 1);
    if (!placed) {
        layers_free(&y);
        return RPL_ERR_NOMEM;
    }
    /* two passes over the same rows: the count (memory: exact arrays), then the fill */
    uint32_t at = 0;
    start_rows(s, &at, mode, h, k, t, rows, odd, nodd, &y, placed);
    /* at <= a row's or a ring's entries per vertex: at most rows's 2 per ring entry, whose
     * count rpl_relax_build_some() keeps below 2^32 */
    const uint32_t n = s->n, cap = at;
    s->vert = rpl_alloc(mem, sizeof(uint32_t) * (n ? n : 1));
    s->start = rpl_alloc(mem, sizeof(uint32_t) * ((size_t)n + 1));
    s->nbr = rpl_alloc(mem, sizeof(uint32_t) * (cap ? cap : 1));
    s->w = rpl_alloc(mem, sizeof(double) * (cap ? cap : 1));
    if (!s->vert || !s->start || !s->nbr || !s->w) {
        rpl_free(mem, placed);
        layers_free(&y);
        rpl_start_plan_free(s);
        return RPL_ERR_NOMEM;
    }
    start_rows(s, &at, mode, h, k, t, rows, odd, nodd, &y, placed);
    s->start[s->n] = at;
    layers_free(&y);
    int st = cluster_list(s, V, placed);
    rpl_free(mem, placed);
    if (st < 0)
        rpl_start_plan_free(s);
    return st;
}

void rpl_start_run(const rpl_start_plan *s, double *x)
{
    const size_t stride = s->stride;
    for (uint32_t i = 0; i < s->n; i++) {
        double s0 = 0, s1 = 0, s2 = 0;
        for (uint32_t j = s->start[i]; j < s->start[i + 1]; j++) {
            const double *p = x + stride * s->nbr[j];
            s0 += s->w[j] * p[0];
            s1 += s->w[j] * p[1];
            s2 += s->w[j] * p[2];
        }
        double *y = x + stride * s->vert[i];
        y[0] = s0;
        y[1] = s1;
        y[2] = s2;
    }
}
