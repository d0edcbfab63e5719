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
    free(s->gstart);
    free(s->vert);
    free(s->nbr);
    free(s->w);
    free(s->bvert);
    free(s->bstart);
    free(s->bnbr);
    free(s->bw);
    memset(s, 0, sizeof *s);
}

/* A scheduled vertex: its wave, row length and position in the sweep order. */
typedef struct sched {
    uint32_t wave, len, i;
} sched;

static int cmp_sched(const void *a, const void *b)
{
    const sched *x = a, *y = b;
    if (x->wave != y->wave)
        return (x->wave > y->wave) - (x->wave < y->wave);
    if (x->len != y->len)
        return (x->len > y->len) - (x->len < y->len);
    return (x->i > y->i) - (x->i < y->i);
}

/* Entry j of row v enters the sweep groups (not the even part). */
#define SWEPT(j) (!fixed || !fixed[rows->nbr[j]])

int rpl_sweep_plan_build(rpl_sweep_plan *s, const rpl_relax_rows *rows, uint32_t nverts,
                         const uint32_t *odd, uint32_t nodd, const uint8_t *fixed)
{
    memset(s, 0, sizeof *s);
    uint32_t *pos = malloc(sizeof(uint32_t) * (nverts ? nverts : 1));
    uint32_t *wave = malloc(sizeof(uint32_t) * (nodd ? nodd : 1));
    uint32_t *minw = calloc(nodd ? nodd : 1, sizeof(uint32_t));
    sched *q = malloc(sizeof *q * (nodd ? nodd : 1));
    int st = RPL_ERR_NOMEM;
    if (!pos || !wave || !minw || !q)
        goto done;
    for (uint32_t v = 0; v < nverts; v++)
        pos[v] = NONE;
    for (uint32_t i = 0; i < nodd; i++)
        pos[odd[i]] = i;
    /* Waves: above every earlier conflicting vertex (a row containing the other, either way). */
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
        q[nq].i = i;
        nq++;
        if (lev + 1 > s->nwaves)
            s->nwaves = lev + 1;
    }
    qsort(q, nq, sizeof *q, cmp_sched);
    /* Groups: up to LANES consecutive vertices of one wave; a group is as long as its
     * longest row (the first pass counts, the second fills). */
    uint32_t ngroups = 0;
    size_t nrows = 0;
    for (uint32_t g0 = 0; g0 < nq;) {
        uint32_t g1 = g0 + 1, len = q[g0].len;
        while (g1 < nq && g1 - g0 < LANES && q[g1].wave == q[g0].wave) {
            if (q[g1].len > len)
                len = q[g1].len;
            g1++;
        }
        ngroups++;
        nrows += len;
        g0 = g1;
    }
    s->ngroups = ngroups;
    if (fixed) {
        /* the fixed part of every scheduled row, in sweep order */
        size_t nb = 0;
        for (uint32_t i = 0; i < nodd; i++)
            for (uint32_t j = rows->start[odd[i]]; wave[i] != NONE && j < rows->start[odd[i] + 1]; j++)
                nb += !SWEPT(j);
        s->nbase = nq;
        s->bvert = malloc(sizeof(uint32_t) * (nq ? nq : 1));
        s->bstart = malloc(sizeof(uint32_t) * ((size_t)nq + 1));
        s->bnbr = malloc(sizeof(uint32_t) * (nb ? nb : 1));
        s->bw = malloc(sizeof(double) * (nb ? nb : 1));
        if (!s->bvert || !s->bstart || !s->bnbr || !s->bw || nb > UINT32_MAX)
            goto done;
        uint32_t at = 0, n = 0;
        for (uint32_t i = 0; i < nodd; i++) {
            uint32_t v = odd[i];
            if (wave[i] == NONE)
                continue;
            s->bvert[n] = v;
            s->bstart[n++] = at;
            for (uint32_t j = rows->start[v]; j < rows->start[v + 1]; j++)
                if (!SWEPT(j)) {
                    s->bnbr[at] = 3 * rows->nbr[j];
                    s->bw[at++] = rows->w[j];
                }
        }
        s->bstart[n] = at;
    }
    s->gstart = malloc(sizeof(uint32_t) * ((size_t)ngroups + 1));
    s->vert = malloc(sizeof(uint32_t) * LANES * (ngroups ? ngroups : 1));
    s->nbr = malloc(sizeof(uint32_t) * LANES * (nrows ? nrows : 1));
    s->w = malloc(sizeof(double) * LANES * (nrows ? nrows : 1));
    if (!s->gstart || !s->vert || !s->nbr || !s->w || nrows > UINT32_MAX ||
        nverts > UINT32_MAX / 3)
        goto done;
    uint32_t g = 0, r0 = 0;
    for (uint32_t g0 = 0; g0 < nq; g++) {
        uint32_t g1 = g0 + 1, len = q[g0].len;
        while (g1 < nq && g1 - g0 < LANES && q[g1].wave == q[g0].wave) {
            if (q[g1].len > len)
                len = q[g1].len;
            g1++;
        }
        s->gstart[g] = r0;
        for (uint32_t l = 0; l < LANES; l++) {
            /* an unused lane repeats lane 0's neighbours with weight 0; padding repeats a
             * neighbour of the lane's row with weight 0 */
            uint32_t v = odd[q[g0 + (l < g1 - g0 ? l : 0)].i];
            uint32_t a = rows->start[v], b = rows->start[v + 1], j = a, pad = rows->nbr[a];
            s->vert[(size_t)g * LANES + l] = l < g1 - g0 ? v : RPL_SWEEP_NONE;
            for (uint32_t r = 0; r < len; r++) {
                size_t at = ((size_t)r0 + r) * LANES + l;
                while (j < b && !SWEPT(j))
                    j++;
                if (j < b) {
                    pad = rows->nbr[j];
                    s->nbr[at] = 3 * rows->nbr[j];
                    s->w[at] = l < g1 - g0 ? rows->w[j] : 0.0;
                    j++;
                } else {
                    s->nbr[at] = 3 * pad;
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
    free(pos);
    free(wave);
    free(minw);
    free(q);
    if (st < 0)
        rpl_sweep_plan_free(s);
    return st;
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

static inline void put(double *x, uint32_t v, double step, double s0, double s1, double s2)
{
    if (v == RPL_SWEEP_NONE)
        return;
    double *y = x + 3 * (size_t)v;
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
        double *y = base + 3 * (size_t)s->bvert[i];
        y[0] = s0;
        y[1] = s1;
        y[2] = s2;
    }
}

/* The initial value of a lane's sums: its fixed part, or 0. */
#define INIT(l, s0, s1, s2)                                                                   \
    do {                                                                                      \
        if (base && vert[l] != RPL_SWEEP_NONE) {                                              \
            const double *b_ = base + 3 * (size_t)vert[l];                                    \
            s0 = b_[0];                                                                       \
            s1 = b_[1];                                                                       \
            s2 = b_[2];                                                                       \
        }                                                                                     \
    } while (0)

void rpl_sweep_run(const rpl_sweep_plan *s, double step, double *x, const double *base)
{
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
        put(x, vert[0], step, a0, a1, a2);
        put(x, vert[1], step, b0, b1, b2);
        put(x, vert[2], step, c0, c1, c2);
        put(x, vert[3], step, d0, d1, d2);
    }
}

#undef LANE
#undef INIT
#undef SWEPT

void rpl_start_plan_free(rpl_start_plan *s)
{
    if (!s)
        return;
    free(s->vert);
    free(s->start);
    free(s->nbr);
    free(s->w);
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
        uint32_t m, cnt = 0;
        const uint32_t *ring = rpl_topology_ring(t, v, &m);
        for (uint32_t j = 0; j < m; j++)
            cnt += placed[ring[j]] != 0;
        for (uint32_t j = 0; j < m; j++)
            if (placed[ring[j]]) {
                if (fill) {
                    s->nbr[*at] = ring[j];
                    s->w[*at] = 1.0 / cnt;
                }
                (*at)++;
            }
    }
    if (*at == b0)
        return;
    if (fill) {
        s->vert[s->n] = v;
        s->start[s->n] = b0;
    }
    s->n++;
}

/* Every start row of the level into s (or, with s->nbr NULL, their count); placed starts as
 * the even flags and ends with every vertex placed; layer is scratch (V flags). */
static void start_rows(rpl_start_plan *s, uint32_t *at, rpl_sweep_start mode,
                       const rpl_hierarchy *h, uint32_t k, const rpl_topology *t,
                       const rpl_relax_rows *rows, const uint32_t *odd, uint32_t nodd,
                       uint8_t *placed, uint8_t *layer)
{
    for (uint32_t v = 0; v < t->nverts; v++)
        placed[v] = (uint8_t)rpl_hierarchy_is_even(h, k, v);
    s->n = 0;
    *at = 0;
    if (mode == RPL_START_EVEN_ROW || mode == RPL_START_EVEN_MEAN) {
        for (uint32_t i = 0; i < nodd; i++)
            start_row(s, at, odd[i], mode == RPL_START_EVEN_ROW, placed, t, rows);
    } else if (mode == RPL_START_PROPAGATE) {
        /* Layer by layer: the unplaced odd vertices with a placed 1-ring neighbour, in
         * increasing index, each from the vertices placed before its layer. */
        for (;;) {
            uint32_t nl = 0;
            for (uint32_t i = 0; i < nodd; i++) {
                uint32_t v = odd[i], m;
                layer[v] = 0;
                if (placed[v])
                    continue;
                const uint32_t *ring = rpl_topology_ring(t, v, &m);
                for (uint32_t j = 0; j < m && !layer[v]; j++)
                    layer[v] = placed[ring[j]];
                nl += layer[v];
            }
            if (nl == 0)
                break;
            for (uint32_t i = 0; i < nodd; i++)
                if (layer[odd[i]])
                    start_row(s, at, odd[i], 1, placed, t, rows);
            for (uint32_t i = 0; i < nodd; i++)
                if (layer[odd[i]])
                    placed[odd[i]] = 1;
        }
    }
}

int rpl_start_plan_build(rpl_start_plan *s, rpl_sweep_start mode, const rpl_hierarchy *h,
                         uint32_t k, const rpl_topology *t, const rpl_relax_rows *rows,
                         const uint32_t *odd, uint32_t nodd)
{
    memset(s, 0, sizeof *s);
    if ((unsigned)mode >= RPL_START_COUNT)
        return RPL_ERR_INVALID_ARG;
    const uint32_t V = t->nverts;
    uint8_t *placed = malloc(V ? V : 1), *layer = malloc(V ? V : 1);
    if (!placed || !layer) {
        free(placed);
        free(layer);
        return RPL_ERR_NOMEM;
    }
    /* two passes over the same rows: the count (memory: exact arrays), then the fill */
    uint32_t at = 0;
    start_rows(s, &at, mode, h, k, t, rows, odd, nodd, placed, layer);
    const uint32_t n = s->n, cap = at; /* at <= nodd * max ring or row length < 2^32 */
    s->vert = malloc(sizeof(uint32_t) * (n ? n : 1));
    s->start = malloc(sizeof(uint32_t) * ((size_t)n + 1));
    s->nbr = malloc(sizeof(uint32_t) * (cap ? cap : 1));
    s->w = malloc(sizeof(double) * (cap ? cap : 1));
    if (!s->vert || !s->start || !s->nbr || !s->w) {
        free(placed);
        free(layer);
        rpl_start_plan_free(s);
        return RPL_ERR_NOMEM;
    }
    start_rows(s, &at, mode, h, k, t, rows, odd, nodd, placed, layer);
    s->start[s->n] = at;
    free(placed);
    free(layer);
    return RPL_OK;
}

void rpl_start_run(const rpl_start_plan *s, double *x)
{
    for (uint32_t i = 0; i < s->n; i++) {
        double s0 = 0, s1 = 0, s2 = 0;
        for (uint32_t j = s->start[i]; j < s->start[i + 1]; j++) {
            const double *p = x + 3 * (size_t)s->nbr[j];
            s0 += s->w[j] * p[0];
            s1 += s->w[j] * p[1];
            s2 += s->w[j] * p[2];
        }
        double *y = x + 3 * (size_t)s->vert[i];
        y[0] = s0;
        y[1] = s1;
        y[2] = s2;
    }
}
