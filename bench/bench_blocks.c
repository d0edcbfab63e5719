/* Static against time-varying hierarchies at equal error: the rate each block strategy needs
 * for a given mean normal error and KG error, as a ratio to the static hierarchy's.
 *
 * usage: bench_blocks ANIM [--steps S1,S2,...] [CONFIG...]
 *
 * CONFIG is one of
 *   static            one hierarchy, one block (the reference)
 *   auto              the encoder's default (RPL_HIERARCHY_AUTO)
 *   adaptive          --hierarchy adaptive with the encoder's defaults
 *   adaptive-noteleport, adaptive-iframe (adaptive blocks start with an I-frame),
 *   adaptive-last (seamless blocks take their weights from the last decoded frame)
 *   adaptive-tT       adaptive with block threshold T (e.g. adaptive-t0.02); -mN: min block N;
 *                     -nt: no trial encodes (every proposed block start is taken); -wN: at
 *                     most N frames coded both ways per trial
 *                     adapter options (the plan is then built with rpl_block_plan_adaptive_ap
 *                     and coded with rpl_encode_planned, the same bytes as the encoder's):
 *                     -gX min_gain X, -LK adapt only the steps k >= K (first_level; the
 *                     encoder's default adapt_first_level is 1, -L0 adapts every level), -np
 *                     neighbour_pinch off
 *   refresh-N         seamless blocks every N frames on the same hierarchy (weights from the
 *                     last random-access block's I-frame: only the prediction restarts)
 *   refresh-last-N    the same with weights from the last decoded frame
 *   redecimate-N      seamless blocks every N frames on a hierarchy decimated anew on the
 *                     block's first frame (when its level sizes match; else the old one)
 *   redecimate-last-N the same with weights from the last decoded frame
 *   redecimate-own-N  the same, every block a random-access block with an I-frame
 *   (refresh and redecimate configs with -tr: every seamless block decided by a trial encode)
 * (default: static adaptive). Each config is encoded at 7 steps (2.5e-4 .. 4e-3; --steps:
 * those, relative, in increasing order); the
 * decoded result (the closed-loop reconstruction, bit-identical to the decoder's) is
 * measured with ripple's metrics, and the rate at mean normal error 1 and 3 degrees and at
 * KG 0.25 and 0.5 is interpolated log-log. Prints one line per (config, step) (with the
 * P-frame bands coded intra / delta / linear / long-term) and one
 * summary line per config with the four rates and their ratios to the first config's, and
 * a "coef-only" line: the same with the transition bytes left out (what the blocks would
 * cost if transitions were free: whether the hierarchies lower the coefficient rate). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/encoder.h>
#include <ripple/io.h>
#include <ripple/metrics.h>

#include "bench_rd.h"
#include "bench_time.h"
#include "common/codec.h"
#include "encode/adapt.h"
#include "encode/blockplan.h"
#include "encode/decimate.h"
#include "encode/encoder_internal.h"

#define MAX_STEPS 16
static double steps[MAX_STEPS] = {2.5e-4, 5e-4, 1e-3, 1.5e-3, 2e-3, 3e-3, 4e-3};
static int nsteps = 7;

typedef struct point {
    double bpvf, kg, nrm, secs;
    double coef_bpvf; /* bpvf without the transition bytes */
} point;

/* The plan of a refresh / redecimate config. */
static int make_plan(rpl_block_plan *plan, const rpl_anim *a, const rpl_hierarchy *h0,
                     uint32_t every, int redecimate, int own, int last)
{
    const uint32_t nf = a->nframes, nv = a->mesh.nverts;
    int st = rpl_block_plan_static(plan, nf, every);
    if (st < 0)
        return st;
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    for (uint32_t b = 1; b < plan->nblocks; b++) {
        rpl_plan_block *pb = &plan->b[b];
        pb->kind = own ? RPL_BLCK_OWN : RPL_BLCK_SEAMLESS;
        pb->weights = last ? RPL_WEIGHTS_LAST_FRAME : RPL_WEIGHTS_REFERENCE;
        rpl_hierarchy h;
        int same = 0;
        if (redecimate &&
            rpl_decimate(&h, a->mesh.tris, a->mesh.ntris, nv,
                         a->frames + 3 * (size_t)nv * pb->first_frame, &dp, NULL, NULL) >= 0) {
            same = h.nlevels == h0->nlevels;
            for (uint32_t k = 0; same && k < h.nlevels; k++)
                same = h.levels[k].nverts == h0->levels[k].nverts;
            if (!same)
                rpl_hierarchy_free(&h);
        }
        if (!same) { /* a copy of the previous block's */
            const rpl_hierarchy *prev = b > 1 ? &plan->b[b - 1].h : h0;
            if ((st = rpl_hierarchy_copy(&h, NULL, prev)) < 0)
                return st;
        }
        pb->h = h;
    }
    return RPL_OK;
}

static int run(const rpl_anim *a, const char *config, double rel, point *pt)
{
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = rel;
    const uint32_t nv = a->mesh.nverts, nf = a->nframes;
    float *rec = malloc(sizeof(float) * 3 * (size_t)nv * nf);
    if (!rec)
        return RPL_ERR_NOMEM;
    p.reconstruction = rec;
    uint8_t *out = NULL;
    size_t size = 0;
    rpl_encode_stats st;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    int r;
    unsigned every = 0;
    double t0 = now_s();
    if (!strcmp(config, "static") || !strcmp(config, "auto") || !strncmp(config, "adaptive", 8)) {
        p.hierarchy = !strcmp(config, "auto") ? RPL_HIERARCHY_AUTO : RPL_HIERARCHY_STATIC;
        if (!strncmp(config, "adaptive", 8)) {
            p.hierarchy = RPL_HIERARCHY_ADAPTIVE;
            if (strstr(config, "noteleport"))
                p.teleport = 0;
            if (strstr(config, "iframe"))
                p.block_start = RPL_BLOCK_START_IFRAME;
            if (strstr(config, "last"))
                p.block_start = RPL_BLOCK_START_SEAMLESS_LAST;
            const char *t = strstr(config, "-t");
            if (t)
                p.block_threshold = atof(t + 2);
            const char *mb = strstr(config, "-m");
            if (mb)
                p.min_block = (uint32_t)atoi(mb + 2);
            if (strstr(config, "-nt"))
                p.block_trial = 0;
            const char *wn = strstr(config, "-w");
            if (wn)
                p.trial_frames = (uint32_t)atoi(wn + 2);
        }
        rpl_adapt_params ap;
        rpl_adapt_default_params(&ap);
        ap.teleport = p.teleport;
        ap.first_level = p.adapt_first_level; /* the encoder's */
        const char *g = strstr(config, "-g"), *lk = strstr(config, "-L");
        const int np = strstr(config, "-np") != NULL;
        if (g)
            ap.min_gain = atof(g + 2);
        if (lk)
            ap.first_level = (uint32_t)atoi(lk + 2);
        if (np)
            ap.neighbour_pinch = 0;
        if (p.hierarchy == RPL_HIERARCHY_ADAPTIVE && (g || lk || np)) {
            rpl_hierarchy h0;
            rpl_decimate_params dp;
            rpl_decimate_default_params(&dp);
            rpl_block_plan plan;
            memset(&plan, 0, sizeof plan);
            r = rpl_decimate(&h0, a->mesh.tris, a->mesh.ntris, nv, a->frames, &dp, NULL, &dg);
            if (r >= 0) {
                r = rpl_block_plan_adaptive_ap(&plan, a, &h0, nf, &p, &ap, NULL, NULL, &dg);
                if (r >= 0)
                    r = rpl_encode_planned(a, &p, &h0, &plan, &out, &size, &st, &dg);
                if (r >= 0) {
                    st.swaps = st.teleports = st.rep_changes = 0;
                    for (uint32_t b = 0; b < plan.nblocks; b++) {
                        st.swaps += plan.b[b].swaps;
                        st.rep_changes += plan.b[b].rep_changes;
                        st.teleports += plan.b[b].teleports;
                    }
                }
                rpl_block_plan_free(&plan);
                rpl_hierarchy_free(&h0);
            }
        } else {
            r = rpl_encode_anim(a, &p, &out, &size, &st, &dg);
        }
    } else if (sscanf(config, "refresh-%u", &every) == 1 ||
               sscanf(config, "refresh-last-%u", &every) == 1 ||
               sscanf(config, "redecimate-own-%u", &every) == 1 ||
               sscanf(config, "redecimate-last-%u", &every) == 1 ||
               sscanf(config, "redecimate-%u", &every) == 1) {
        rpl_hierarchy h0;
        rpl_decimate_params dp;
        rpl_decimate_default_params(&dp);
        rpl_block_plan plan;
        /* -tr: the plan's seamless blocks decided by trial encodes */
        p.hierarchy = strstr(config, "-tr") ? RPL_HIERARCHY_ADAPTIVE : RPL_HIERARCHY_STATIC;
        r = rpl_decimate(&h0, a->mesh.tris, a->mesh.ntris, nv, a->frames, &dp, NULL, &dg);
        if (r >= 0) {
            r = make_plan(&plan, a, &h0, every ? every : 1, config[0] == 'r' && config[2] == 'd',
                          strstr(config, "own") != NULL, strstr(config, "last") != NULL);
            if (r >= 0)
                r = rpl_encode_planned(a, &p, &h0, &plan, &out, &size, &st, &dg);
            rpl_block_plan_free(&plan);
            rpl_hierarchy_free(&h0);
        }
    } else {
        fprintf(stderr, "bench_blocks: unknown config %s\n", config);
        free(rec);
        return RPL_ERR_INVALID_ARG;
    }
    pt->secs = now_s() - t0;
    if (r < 0) {
        fprintf(stderr, "bench_blocks: %s: %s\n", config, dg.message);
        free(rec);
        return r;
    }
    rpl_metrics_result res;
    r = bench_measure(a, rec, &res);
    free(rec);
    free(out);
    if (r < 0) {
        fprintf(stderr, "bench_blocks: metrics: %s\n", rpl_strerror(r));
        return r;
    }
    pt->bpvf = rpl_bpvf(size, nv, nf);
    pt->coef_bpvf = rpl_bpvf(size - (size_t)st.transition_bytes, nv, nf);
    pt->kg = res.kg;
    pt->nrm = res.normal_mean_deg;
    printf("%-22s step %.2e  bpvf %7.4f  KG %.4f  normal %.3f deg  blocks %u (%u RA)  "
           "transitions %llu B  swaps %llu  teleports %llu  bands i/d/l/L %llu/%llu/%llu/%llu  "
           "%.2f s\n",
           config, rel, pt->bpvf, pt->kg, pt->nrm, st.blocks, st.random_access_blocks,
           (unsigned long long)st.transition_bytes, (unsigned long long)st.swaps,
           (unsigned long long)st.teleports, (unsigned long long)st.intra_bands,
           (unsigned long long)st.delta_bands, (unsigned long long)st.linear_bands,
           (unsigned long long)st.long_bands, pt->secs);
    fflush(stdout);
    return RPL_OK;
}

/* bpvf (coef: without the transitions) at error e (which = 0 KG, 1 normal). */
static double rate_at(const point *pt, int which, double e, int coef)
{
    double rate[MAX_STEPS], err[MAX_STEPS];
    for (int i = 0; i < nsteps; i++) {
        rate[i] = coef ? pt[i].coef_bpvf : pt[i].bpvf;
        err[i] = which ? pt[i].nrm : pt[i].kg;
    }
    return bench_rate_at(rate, err, nsteps, e);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_blocks ANIM [--steps S1,S2,...] [CONFIG...]\n");
        return 2;
    }
    int first = 2; /* the first config */
    if (argc > 3 && !strcmp(argv[2], "--steps")) {
        nsteps = 0;
        char buf[512];
        snprintf(buf, sizeof buf, "%s", argv[3]);
        for (char *t = strtok(buf, ","); t && nsteps < MAX_STEPS; t = strtok(NULL, ","))
            steps[nsteps++] = atof(t);
        first = 4;
        if (nsteps < 2) {
            fprintf(stderr, "bench_blocks: --steps needs two steps at least\n");
            return 2;
        }
    }
    rpl_anim a;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    if (rpl_anim_load(&a, argv[1], NULL, &dg) < 0) {
        fprintf(stderr, "bench_blocks: %s\n", dg.message);
        return 1;
    }
    static const char *defaults[] = {"static", "adaptive"};
    const char **configs = argc > first ? (const char **)argv + first : defaults;
    const int nconf = argc > first ? argc - first : 2;
    static const double targets[4][2] = {{1, 1.0}, {1, 3.0}, {0, 0.25}, {0, 0.5}};
    double ref[4] = {NAN, NAN, NAN, NAN};
    printf("%s: %u vertices, %u frames\n", argv[1], a.mesh.nverts, a.nframes);
    for (int c = 0; c < nconf; c++) {
        point pt[MAX_STEPS];
        double secs = 0;
        for (int i = 0; i < nsteps; i++) {
            if (run(&a, configs[c], steps[i], &pt[i]) < 0) {
                rpl_anim_free(&a);
                return 3;
            }
            secs += pt[i].secs;
        }
        printf("summary %-22s", configs[c]);
        for (int t = 0; t < 4; t++) {
            double r = rate_at(pt, (int)targets[t][0], targets[t][1], 0);
            if (c == 0)
                ref[t] = r;
            printf("  %s %.2f%s: %.4f (x%.3f)", targets[t][0] ? "N" : "KG", targets[t][1],
                   targets[t][0] ? "deg" : "", r, r / ref[t]);
        }
        printf("  encode %.0f vf/s\n", nsteps * (double)a.mesh.nverts * a.nframes / secs);
        printf("coef-only %-20s", configs[c]);
        for (int t = 0; t < 4; t++) {
            double r = rate_at(pt, (int)targets[t][0], targets[t][1], 1);
            printf("  %s %.2f%s: %.4f (x%.3f)", targets[t][0] ? "N" : "KG", targets[t][1],
                   targets[t][0] ? "deg" : "", r, r / ref[t]);
        }
        printf("\n");
        fflush(stdout);
    }
    rpl_anim_free(&a);
    return 0;
}
