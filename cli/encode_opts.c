/* The encoder's tuning options; see encode_opts.h. */
#include "encode_opts.h"

#include <stdlib.h>
#include <string.h>

#include "options.h"

/* How an option's argument is read and where it goes. */
typedef enum { T_DOUBLE, T_UINT32, T_NAME } tune_kind;

typedef struct {
    int id;
    const char *name;
    tune_kind kind;
    double lo, hi;                      /* T_DOUBLE, T_UINT32 */
    const char *const *names;           /* T_NAME: NULL-terminated, value = index + base */
} tune_opt;

static const char *const relax_names[] = {"isotropic", "", "anisotropic", NULL};
static const char *const start_names[] = {"cluster", "even-row", "even-mean", "propagate", NULL};
static const char *const hier_names[] = {"static", "adaptive", "auto", NULL};
static const char *const onoff_names[] = {"off", "on", NULL};
static const char *const bstart_names[] = {"seamless", "seamless-last", "iframe", NULL};
static const char *const order_names[] = {"keep", "vertices", "renumber", "renumber-nomap", NULL};

static const tune_opt table[] = {
    {OPT_TUNE_KEYINT, "keyframe-interval", T_UINT32, 0, 1e9, NULL},
    {OPT_TUNE_LAMBDA, "lambda", T_DOUBLE, 0, 1e5, NULL},
    {OPT_TUNE_MAXDEV, "max-deviation", T_DOUBLE, 0.5, 4, NULL},
    {OPT_TUNE_TRATIO, "tangent-ratio", T_DOUBLE, 0.01, 100, NULL},
    {OPT_TUNE_IRATIO, "iframe-ratio", T_DOUBLE, 0.01, 1, NULL},
    {OPT_TUNE_LRATIO, "level-ratio", T_DOUBLE, 0.01, 4, NULL},
    {OPT_TUNE_RELAX, "relax", T_NAME, 0, 0, relax_names},
    {OPT_TUNE_SWEEPS, "sweeps", T_UINT32, 0, 64, NULL},
    {OPT_TUNE_SWSTEP, "sweep-step", T_DOUBLE, 0.01, 1.99, NULL},
    {OPT_TUNE_SWSTART, "sweep-start", T_NAME, 0, 0, start_names},
    {OPT_TUNE_LAG, "long-term-lag", T_UINT32, 2, 64, NULL}, /* and "auto", "off" below */
    {OPT_TUNE_HIER, "hierarchy", T_NAME, 0, 0, hier_names},
    {OPT_TUNE_TELEPORT, "teleport", T_NAME, 0, 0, onoff_names},
    {OPT_TUNE_BTHRESH, "block-threshold", T_DOUBLE, 0, 0.999999, NULL},
    {OPT_TUNE_BSTART, "block-start", T_NAME, 0, 0, bstart_names},
    {OPT_TUNE_MINBLOCK, "min-block", T_UINT32, 1, 1e9, NULL},
    {OPT_TUNE_THREADS, "threads", T_UINT32, 0, 256, NULL},
    {OPT_TUNE_ADAPT_FIRST, "adapt-first-level", T_UINT32, 0, 64, NULL},
    {OPT_TUNE_TRIAL, "block-trial", T_NAME, 0, 0, onoff_names},
    {OPT_TUNE_TRIAL_FRAMES, "trial-frames", T_UINT32, 0, 1e9, NULL},
    {OPT_TUNE_MESH_ORDER, "mesh-order", T_NAME, 0, 0, order_names},
    {OPT_TUNE_LATENCY, "latency", T_UINT32, 0, RPL_ENCODER_MAX_LATENCY, NULL}, /* not 1 */
};

/* Stores a parsed value v (double, whole number or name index) into its field. */
static void store(rpl_encoder_params *ep, int id, double v)
{
    switch (id) {
    case OPT_TUNE_KEYINT: ep->keyframe_interval = (uint32_t)v; break;
    case OPT_TUNE_LAMBDA: ep->rdo_lambda = v; break;
    case OPT_TUNE_MAXDEV: ep->max_deviation = v; break;
    case OPT_TUNE_TRATIO: ep->tangent_ratio = v; break;
    case OPT_TUNE_IRATIO: ep->iframe_ratio = v; break;
    case OPT_TUNE_LRATIO: ep->level_ratio = v; break;
    case OPT_TUNE_RELAX: ep->relax_rule = (uint8_t)v; break;
    case OPT_TUNE_SWEEPS: ep->gs_sweeps = (uint32_t)v; break;
    case OPT_TUNE_SWSTEP: ep->gs_step = v; break;
    case OPT_TUNE_SWSTART: ep->sweep_start = (uint8_t)v; break;
    case OPT_TUNE_LAG: ep->long_term_lag = (int32_t)v; break;
    case OPT_TUNE_HIER: ep->hierarchy = (uint8_t)v; break;
    case OPT_TUNE_TELEPORT: ep->teleport = (uint8_t)v; break;
    case OPT_TUNE_BTHRESH: ep->block_threshold = v; break;
    case OPT_TUNE_BSTART: ep->block_start = (uint8_t)v; break;
    case OPT_TUNE_MINBLOCK: ep->min_block = (uint32_t)v; break;
    case OPT_TUNE_THREADS: ep->threads = (uint32_t)v; break;
    case OPT_TUNE_ADAPT_FIRST: ep->adapt_first_level = (uint32_t)v; break;
    case OPT_TUNE_TRIAL: ep->block_trial = (uint8_t)v; break;
    case OPT_TUNE_TRIAL_FRAMES: ep->trial_frames = (uint32_t)v; break;
    case OPT_TUNE_MESH_ORDER: ep->mesh_order = (uint8_t)v; break;
    case OPT_TUNE_LATENCY: ep->latency = (uint32_t)v; break;
    default: break;
    }
}

int cli_encode_tuning_option(const char *cmd, int opt, const char *arg, rpl_encoder_params *ep)
{
    const tune_opt *t = NULL;
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++)
        if (table[i].id == opt)
            t = &table[i];
    if (!t)
        return 0;
    if (t->kind == T_NAME) {
        for (int i = 0; t->names[i]; i++)
            if (*t->names[i] && !strcmp(arg, t->names[i])) {
                store(ep, t->id, i);
                return 1;
            }
        char list[128] = "";
        for (int i = 0; t->names[i]; i++)
            if (*t->names[i]) {
                strncat(list, *list ? ", " : "", sizeof list - strlen(list) - 1);
                strncat(list, t->names[i], sizeof list - strlen(list) - 1);
            }
        cli_usage_error(cmd, "--%s is one of %s, not '%s'", t->name, list, arg);
        return EXIT_USAGE;
    }
    if (t->id == OPT_TUNE_LAG && (!strcmp(arg, "auto") || !strcmp(arg, "off"))) {
        store(ep, t->id, !strcmp(arg, "auto") ? -1 : 0);
        return 1;
    }
    char *end;
    double v = strtod(arg, &end);
    if (end == arg || *end || !(v >= t->lo) || !(v <= t->hi) ||
        (t->kind == T_UINT32 && v != (double)(uint32_t)v) || (t->id == OPT_TUNE_LATENCY && v == 1)) {
        cli_usage_error(cmd, "--%s needs %s in [%g, %g]%s, not '%s'", t->name,
                        t->kind == T_UINT32 ? "a whole number" : "a number", t->lo, t->hi,
                        t->id == OPT_TUNE_LAG       ? " (or auto, off)"
                        : t->id == OPT_TUNE_LATENCY ? " other than 1"
                                                    : "",
                        arg);
        return EXIT_USAGE;
    }
    store(ep, t->id, v);
    return 1;
}
