/* Per-vertex step scales for the normal metric; see shape.h. */
#include "common/shape.h"

#include <math.h>

/* r^(a4 / 4), r > 0 finite, with sqrt and products only (shape.h's order). */
static double quarter_power(double r, unsigned a4)
{
    double x = 1.0;
    for (unsigned i = 0; i < a4 / 4; i++)
        x = x * r;
    switch (a4 % 4) {
    case 1:
        x = x * sqrt(sqrt(r));
        break;
    case 2:
        x = x * sqrt(r);
        break;
    case 3:
        x = x * (sqrt(r) * sqrt(sqrt(r)));
        break;
    default:
        break;
    }
    return x;
}

static int positive(double x)
{
    return x > 0 && x < INFINITY; /* NaN fails */
}

void rpl_shape_lengths(const rpl_topology *T, const double *pos, const uint32_t *odd,
                       uint32_t n, double *len)
{
    for (uint32_t i = 0; i < n; i++) {
        const uint32_t v = odd[i], r0 = T->ring_start[v], r1 = T->ring_start[v + 1];
        const double *pv = pos + 3 * (size_t)v;
        double l = 0;
        for (uint32_t r = r0; r < r1; r++) {
            const double *pu = pos + 3 * (size_t)T->ring[r];
            const double dx = pu[0] - pv[0], dy = pu[1] - pv[1], dz = pu[2] - pv[2];
            l += sqrt(dx * dx + dy * dy + dz * dz);
        }
        len[i] = r1 > r0 ? l / (double)(r1 - r0) : 0.0;
    }
}

void rpl_shape_scales(const rpl_shape *sh, const rpl_topology *T, const double *pos,
                      const uint32_t *odd, uint32_t n, double *scale)
{
    rpl_shape_lengths(T, pos, odd, n, scale);
    double sum = 0;
    for (uint32_t i = 0; i < n; i++)
        sum += scale[i];
    const double mean = n ? sum / (double)n : 0.0;
    const double hi = (double)sh->clamp, lo = 1.0 / hi;
    for (uint32_t i = 0; i < n; i++) {
        if (!positive(mean) || !positive(scale[i])) {
            scale[i] = 1.0;
            continue;
        }
        double s = quarter_power(scale[i] / mean, sh->alpha4);
        scale[i] = s < lo ? lo : s > hi ? hi : s;
    }
}
