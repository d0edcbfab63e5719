/* Shared by the rate-distortion benchmarks (bench_blocks, bench_hier): the metrics of a
 * closed-loop reconstruction, and the rate at a given error between measured steps. */
#ifndef RPL_BENCH_BENCH_RD_H
#define RPL_BENCH_BENCH_RD_H

#include <math.h>

#include <ripple/io.h>
#include <ripple/metrics.h>

/* *res = ripple's metrics of rec (nframes * 3 * nverts floats, e.g. the encoder's
 * reconstruction) against a's frames. RPL_OK or the metrics' error. */
static inline int bench_measure(const rpl_anim *a, const float *rec, rpl_metrics_result *res)
{
    const size_t n3 = 3 * (size_t)a->mesh.nverts;
    rpl_metrics *m = NULL;
    int r = rpl_metrics_create(&m, &a->mesh, 0);
    for (uint32_t f = 0; r >= 0 && f < a->nframes; f++)
        r = rpl_metrics_add_reference(m, a->frames + n3 * f);
    for (uint32_t f = 0; r >= 0 && f < a->nframes; f++)
        r = rpl_metrics_add_frame(m, a->frames + n3 * f, rec + n3 * f);
    if (r >= 0)
        r = rpl_metrics_finish(m, res);
    rpl_metrics_destroy(&m);
    return r;
}

/* The rate at error e from n measured (rate[i], err[i]) points in step order: log-log
 * between the two bracketing points; NAN outside the measured range. */
static inline double bench_rate_at(const double *rate, const double *err, int n, double e)
{
    for (int i = 0; i + 1 < n; i++) {
        const double e0 = err[i], e1 = err[i + 1];
        if ((e0 <= e && e <= e1) || (e1 <= e && e <= e0)) {
            if (e0 == e1)
                return rate[i];
            const double t = (log(e) - log(e0)) / (log(e1) - log(e0));
            return exp(log(rate[i]) + t * (log(rate[i + 1]) - log(rate[i])));
        }
    }
    return NAN;
}

#endif
