#include "front.h"

#include <math.h>
#include <stdlib.h>

typedef struct pt {
    double b, e;
} pt;

static int by_rate(const void *x, const void *y)
{
    const pt *a = x, *b = y;
    return a->b < b->b ? -1 : a->b > b->b ? 1 : (a->e < b->e ? -1 : a->e > b->e);
}

bp_at_kind bp_rate_at(const double *bpvf, const double *err, size_t n, double target,
                      double *out)
{
    pt *p = malloc(sizeof *p * (n ? n : 1));
    if (!p)
        return BP_AT_NONE;
    for (size_t i = 0; i < n; i++)
        p[i] = (pt){bpvf[i], err[i]};
    qsort(p, n, sizeof *p, by_rate);
    /* the front: each point strictly better than every cheaper one */
    size_t m = 0;
    for (size_t i = 0; i < n; i++)
        if (m == 0 || p[i].e < p[m - 1].e)
            p[m++] = p[i];
    bp_at_kind k = BP_AT_NONE;
    for (size_t i = 0; i < m; i++) {
        if (p[i].e > target)
            continue;
        if (i == 0) {
            *out = p[0].b;
            k = BP_AT_CHEAPEST;
        } else {
            double e0 = log(fmax(p[i - 1].e, 1e-12)), e1 = log(fmax(p[i].e, 1e-12));
            double t = (log(target) - e0) / (e1 - e0);
            *out = exp(log(p[i - 1].b) + t * (log(p[i].b) - log(p[i - 1].b)));
            k = BP_AT_INTERP;
        }
        break;
    }
    free(p);
    return k;
}
