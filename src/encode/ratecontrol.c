/* Rate control (ratecontrol.h): a search over x = log(rel_step) with whole encodes.
 *
 * Both searched quantities are close to power laws of the step: the coefficient bytes fall
 * roughly as step^-0.4..-0.8 (the connectivity and hierarchy are a fixed part that does not
 * depend on the step), and the maximum error grows about linearly with it. So the search works on logarithms:
 * secant steps on g(x) = log(measured) - log(target), kept inside the bracket once one is
 * known (bisection when the secant leaves it). Neither quantity is strictly monotone in the
 * step (a coarser step can cost a few bytes more), so every encode is a candidate and the
 * best admissible one is returned, not the last. */
#include "encode/ratecontrol.h"

#include <ripple/io.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/diag.h"

int rpl_ratectl_has_target(const rpl_encoder_params *p)
{
    /* NaN counts as set, so that it is refused instead of silently ignored */
    return p->target_bpvf != 0 || p->max_error != 0 || p->quality != 0;
}

/* The search: the caller's parameters with the targets cleared, the best stream so far. */
typedef struct rate_search {
    const rpl_anim *a;
    rpl_encoder_params p; /* what every encode gets; only rel_step changes */
    rpl_diag *diag;
    uint32_t passes;
    uint8_t *best;
    size_t best_size;
    double best_step, best_err, best_score;
    rpl_encode_stats best_stats;
    int rec_holds_best; /* p.reconstruction and p.state_hashes describe the best stream */
} rate_search;

/* Max |p - p'| over every vertex and frame, relative to diagonal dgn (metrics.h max_error). */
static double max_rel_error(const rpl_anim *a, const float *rec, double dgn)
{
    const size_t n = (size_t)a->mesh.nverts * a->nframes;
    double m2 = 0;
    for (size_t i = 0; i < n; i++) {
        const float *o = a->frames + 3 * i, *r = rec + 3 * i;
        double dx = (double)o[0] - (double)r[0], dy = (double)o[1] - (double)r[1],
               dz = (double)o[2] - (double)r[2];
        double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 > m2)
            m2 = d2;
    }
    return sqrt(m2) / dgn;
}

/* One encode at step. On success *size, *err (-1 without a reconstruction buffer) and
 * *stats are set and the stream is in *buf (the caller hands it to rate_offer()). */
static int rate_encode(rate_search *s, double step, uint8_t **buf, size_t *size, double *err,
                       rpl_encode_stats *stats)
{
    s->p.rel_step = step;
    s->passes++;
    s->rec_holds_best = 0;
    int st = rpl_encode_anim(s->a, &s->p, buf, size, stats, s->diag);
    if (st < 0)
        return st;
    *err = s->p.reconstruction ? max_rel_error(s->a, s->p.reconstruction, stats->diagonal)
                                : -1.0;
    return RPL_OK;
}

/* Keeps buf if it is admissible and its score (lower is better) beats the best; frees it
 * otherwise. */
static void rate_offer(rate_search *s, uint8_t *buf, size_t size, double step, double err,
                       const rpl_encode_stats *stats, int admissible, double score)
{
    if (!admissible || (s->best && !(score < s->best_score))) {
        free(buf);
        return;
    }
    free(s->best);
    s->best = buf;
    s->best_size = size;
    s->best_step = step;
    s->best_err = err;
    s->best_score = score;
    s->best_stats = *stats;
    s->rec_holds_best = 1;
}

/* The next x from the last two points (x0, g0), (x1, g1): a secant step, its slope kept in
 * [lo_slope, hi_slope] of the expected sign (prior when there is one point only), limited to
 * a factor 50 in the step, inside (xlo, xhi) when both ends are known, else bisection. */
static double rate_next(int npts, double x0, double g0, double x1, double g1, double prior,
                        double min_abs, double max_abs, double xlo, double xhi)
{
    double slope = prior;
    if (npts >= 2 && x1 != x0) {
        double sl = (g1 - g0) / (x1 - x0);
        if (sl * prior > 0)
            slope = sl;
    }
    double a = fabs(slope);
    a = a < min_abs ? min_abs : a > max_abs ? max_abs : a;
    slope = prior > 0 ? a : -a;
    double dx = -g1 / slope, lim = log(50.0);
    dx = dx > lim ? lim : dx < -lim ? -lim : dx;
    double x = x1 + dx;
    if (isfinite(xlo) && isfinite(xhi) && !(x > xlo && x < xhi))
        x = 0.5 * (xlo + xhi);
    const double xmin = log(RPL_RATECTL_MIN_STEP);
    return x < xmin ? xmin : x > 0 ? 0 : x;
}

/* target_bpvf: admissible within 5% of the target size; stops early within 2% (at coarse
 * steps the size jitters by a few percent between nearby steps, so finer aims cost passes
 * for nothing). The search works on the coefficient bytes alone,
 * g = log(coef bytes / (target - fixed bytes)),
 * decreasing in x: the header, connectivity and hierarchy do not depend on the step, and
 * without them the size is much closer to a power law of the step (with them, the curve
 * flattens at coarse steps and the secant crawls). */
static int rate_bpvf(rate_search *s, double target, double x)
{
    const double nvf = (double)s->a->mesh.nverts * s->a->nframes;
    const double tbytes = target * nvf / 8;
    const double xmin = log(RPL_RATECTL_MIN_STEP);
    double xs[2] = {0, 0}, gs[2] = {0, 0};
    double xlo = -INFINITY, xhi = INFINITY; /* g > 0 at xlo (too big), g < 0 at xhi */
    double closest = INFINITY, closest_step = 0;
    int npts = 0, tried_coarsest = 0, tried_finest = 0, over = 0, under = 0;
    while (s->passes < RPL_RATECTL_MAX_PASSES) {
        uint8_t *buf = NULL;
        size_t size = 0;
        double err;
        rpl_encode_stats st;
        int r = rate_encode(s, exp(x), &buf, &size, &err, &st);
        if (r < 0)
            return r;
        double rel = (double)size / tbytes - 1, score = fabs(rel);
        rate_offer(s, buf, size, exp(x), err, &st, score <= 0.05, score);
        if (score < closest) {
            closest = score;
            closest_step = exp(x);
        }
        if (score <= 0.02)
            break;
        const double fixed = (double)(size - st.coef_bytes);
        if (fixed >= 1.05 * tbytes)
            return rpl_fail(s->diag, RPL_ERR_RANGE, RPL_NOWHERE,
                            "encode: target rate %g bpvf is unreachable: the connectivity and "
                            "hierarchy alone take %.3g bpvf",
                            target, 8 * fixed / nvf);
        const double ctarget = fmax(tbytes - fixed, 0.01 * tbytes);
        double g = log(fmax((double)st.coef_bytes, 1.0) / ctarget);
        tried_coarsest |= x >= 0;
        tried_finest |= x <= xmin;
        if (g > 0) {
            over = 1;
            xlo = x > xlo ? x : xlo;
            if (x >= 0)
                break; /* the coarsest step is still too big */
        } else {
            under = 1;
            xhi = x < xhi ? x : xhi;
            if (x <= xmin)
                break; /* the finest step is still too small */
        }
        if (isfinite(xlo) && isfinite(xhi) && xhi - xlo < 1e-6)
            break; /* the size jumps over the window here */
        xs[0] = xs[1];
        gs[0] = gs[1];
        xs[1] = x;
        gs[1] = g;
        npts++;
        double xn = rate_next(npts, xs[0], gs[0], xs[1], gs[1], -0.5, 0.1, 3.0, xlo, xhi);
        if (xn == x)
            break;
        x = xn;
    }
    if (s->best)
        return RPL_OK;
    if (over && !under && tried_coarsest)
        return rpl_fail(s->diag, RPL_ERR_RANGE, RPL_NOWHERE,
                        "encode: target rate %g bpvf is unreachable: even the coarsest step 1 "
                        "gives more (the connectivity and hierarchy alone take their share)",
                        target);
    if (under && !over && tried_finest)
        return rpl_fail(s->diag, RPL_ERR_RANGE, RPL_NOWHERE,
                        "encode: target rate %g bpvf is unreachable: even the finest step %g "
                        "gives less",
                        target, RPL_RATECTL_MIN_STEP);
    return rpl_fail(s->diag, RPL_ERR_RANGE, RPL_NOWHERE,
                    "encode: no step within %u encodes gave %g bpvf within 5%% (closest: "
                    "%+.1f%% at step %g)",
                    s->passes, target, 100 * closest, closest_step);
}

/* max_error: g = log(err / target), increasing in x. Admissible when err <= target; among
 * those the smallest stream wins. Stops at an admissible error of at least 0.97 * target, or
 * when the boundary is bracketed within 2% of the step. */
static int rate_max_error(rate_search *s, double target, double x)
{
    const double xmin = log(RPL_RATECTL_MIN_STEP);
    double xs[2] = {0, 0}, gs[2] = {0, 0};
    double xlo = -INFINITY, xhi = INFINITY; /* admissible at xlo, not at xhi */
    double finest_err = -1;
    int npts = 0;
    while (s->passes < RPL_RATECTL_MAX_PASSES) {
        uint8_t *buf = NULL;
        size_t size = 0;
        double err;
        rpl_encode_stats st;
        int r = rate_encode(s, exp(x), &buf, &size, &err, &st);
        if (r < 0)
            return r;
        int ok = err <= target;
        rate_offer(s, buf, size, exp(x), err, &st, ok, (double)size);
        if (x <= xmin)
            finest_err = err;
        if (ok) {
            xlo = x > xlo ? x : xlo;
            if (x >= 0)
                break; /* the coarsest step already meets it */
            if (err >= 0.97 * target)
                break; /* close: the rest would buy about 1.5% of the size */
        } else {
            xhi = x < xhi ? x : xhi;
            if (x <= xmin)
                break;
        }
        if (isfinite(xlo) && isfinite(xhi) && xhi - xlo < log(1.02))
            break;
        /* aim 1.5% below the bound, inside the window [0.97, 1] * target, so that the
         * secant tends to land there (the maximum error is close to proportional to the
         * step but jumps by a few percent between nearby steps); err == 0 (a lossless
         * reconstruction): ten times coarser */
        double g = err > 0 ? log(err / (0.985 * target)) : -log(10.0);
        xs[0] = xs[1];
        gs[0] = gs[1];
        xs[1] = x;
        gs[1] = g;
        npts++;
        double xn = rate_next(npts, xs[0], gs[0], xs[1], gs[1], 1.0, 0.3, 3.0, xlo, xhi);
        if (xn == x)
            break;
        x = xn;
    }
    if (s->best)
        return RPL_OK;
    if (finest_err >= 0)
        return rpl_fail(s->diag, RPL_ERR_RANGE, RPL_NOWHERE,
                        "encode: maximum error %g is unreachable: even the finest step %g "
                        "gives %g",
                        target, RPL_RATECTL_MIN_STEP, finest_err);
    return rpl_fail(s->diag, RPL_ERR_RANGE, RPL_NOWHERE,
                    "encode: no step within %u encodes met the maximum error %g", s->passes,
                    target);
}

int rpl_encode_rate_controlled(const rpl_anim *a, const rpl_encoder_params *params,
                               uint8_t **out, size_t *size, rpl_encode_stats *stats,
                               rpl_diag *diag)
{
    const double tb = params->target_bpvf, te = params->max_error, tq = params->quality;
    int nset = (tb != 0) + (te != 0) + (tq != 0);
    if (nset > 1)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: set at most one of target_bpvf, max_error and quality");
    if (!(tb >= 0) || !isfinite(tb) || !(te >= 0) || !isfinite(te))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: the rate-control target must be a positive number, not %g",
                        tb != 0 ? tb : te);
    if (tq != 0 && !(tq >= 1 && tq <= 100))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: quality must be in [1, 100], not %g", tq);
    if (!a || !out || !size)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "encode: NULL argument");

    rate_search s;
    memset(&s, 0, sizeof s);
    s.a = a;
    s.p = *params;
    s.p.target_bpvf = s.p.max_error = s.p.quality = 0;
    /* a maximum error: every frame coded on its own (latency 0), whose error bound holds a
     * priori (max_deviation per value); windows spread a value's deviation over the
     * window's frames, which costs more at equal worst-vertex error (walking-cat at 0.002:
     * 5.01 against 4.29 bpvf) */
    if (te != 0)
        s.p.latency = 0;
    s.diag = diag;
    float *own = NULL;
    if (te != 0 && !s.p.reconstruction) {
        const size_t nvf = (size_t)a->mesh.nverts * a->nframes;
        if (a->nframes && nvf / a->nframes != a->mesh.nverts)
            return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "encode: animation too large");
        own = malloc(sizeof(float) * 3 * (nvf ? nvf : 1));
        if (!own)
            return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE,
                            "encode: no memory for the reconstruction (%zu vertex-frames)",
                            nvf);
        s.p.reconstruction = own;
    }
    /* start from the caller's step when it is a valid one (a hint), else the default */
    double x = params->rel_step > 0 && params->rel_step <= 1 ? log(params->rel_step)
                                                              : log(1e-3);
    if (x < log(RPL_RATECTL_MIN_STEP))
        x = log(RPL_RATECTL_MIN_STEP);
    int st;
    if (tq != 0) {
        uint8_t *buf = NULL;
        size_t n = 0;
        double err;
        rpl_encode_stats es;
        double step = 1e-3 * pow(10.0, (50.0 - tq) / 25.0);
        st = rate_encode(&s, step, &buf, &n, &err, &es);
        if (st >= 0)
            rate_offer(&s, buf, n, step, err, &es, 1, 0);
    } else if (tb != 0) {
        st = rate_bpvf(&s, tb, x);
    } else {
        st = rate_max_error(&s, te, x);
    }
    /* the caller's reconstruction and hash buffers must describe the returned stream */
    if (st >= 0 && (params->reconstruction || params->state_hashes) && !s.rec_holds_best) {
        uint8_t *buf = NULL;
        size_t n = 0;
        double err;
        rpl_encode_stats es;
        st = rate_encode(&s, s.best_step, &buf, &n, &err, &es);
        if (st >= 0 && (n != s.best_size || memcmp(buf, s.best, n)))
            st = rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                          "encode: internal error: the encoder is not deterministic at step %g",
                          s.best_step);
        free(buf);
    }
    free(own);
    if (st < 0) {
        free(s.best);
        return st;
    }
    *out = s.best;
    *size = s.best_size;
    if (stats) {
        *stats = s.best_stats;
        stats->passes = s.passes;
        stats->chosen_rel_step = s.best_step;
        stats->measured_max_error = s.best_err;
    }
    return RPL_OK;
}
