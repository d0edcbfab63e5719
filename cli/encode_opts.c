/* The encoder's tuning options; see encode_opts.h. */
#include "encode_opts.h"

#include <stdlib.h>
#include <string.h>

#include "options.h"

/* How an option's argument is read: a number, whose range and field are the library's table
 * (rpl_encoder_param_bound(): the bounds the encoder checks, docs/params.md), or a name. */
typedef enum { T_NUMBER, T_NAME } tune_kind;

typedef struct {
    int id;
    const char *name;
    tune_kind kind;
    const char *field;                  /* T_NUMBER: the rpl_encoder_params field */
    const char *const *names;           /* T_NAME: NULL-terminated, value = index */
} tune_opt;

static const char *const relax_names[] = {"isotropic", "", "anisotropic", NULL};
static const char *const start_names[] = {"cluster", "even-row", "even-mean", "propagate", NULL};
static const char *const hier_names[] = {"static", "adaptive", "auto", NULL};
static const char *const onoff_names[] = {"off", "on", NULL};
static const char *const bstart_names[] = {"seamless", "seamless-last", "iframe", NULL};
static const char *const order_names[] = {"keep", "vertices", "renumber", "renumber-nomap", "auto", NULL};

static const tune_opt table[] = {
    {OPT_TUNE_KEYINT, "keyframe-interval", T_NUMBER, "keyframe_interval", NULL},
    {OPT_TUNE_LAMBDA, "lambda", T_NUMBER, "rdo_lambda", NULL},
    {OPT_TUNE_MAXDEV, "max-deviation", T_NUMBER, "max_deviation", NULL},
    {OPT_TUNE_TRATIO, "tangent-ratio", T_NUMBER, "tangent_ratio", NULL},
    {OPT_TUNE_IRATIO, "iframe-ratio", T_NUMBER, "iframe_ratio", NULL},
    {OPT_TUNE_LRATIO, "level-ratio", T_NUMBER, "level_ratio", NULL},
    {OPT_TUNE_RELAX, "relax", T_NAME, NULL, relax_names},
    {OPT_TUNE_SWEEPS, "sweeps", T_NUMBER, "gs_sweeps", NULL},
    {OPT_TUNE_SWSTEP, "sweep-step", T_NUMBER, "gs_step", NULL},
    {OPT_TUNE_SWSTART, "sweep-start", T_NAME, NULL, start_names},
    {OPT_TUNE_LAG, "long-term-lag", T_NUMBER, "long_term_lag", NULL}, /* and "auto", "off" */
    {OPT_TUNE_HIER, "hierarchy", T_NAME, NULL, hier_names},
    {OPT_TUNE_TELEPORT, "teleport", T_NAME, NULL, onoff_names},
    {OPT_TUNE_BTHRESH, "block-threshold", T_NUMBER, "block_threshold", NULL},
    {OPT_TUNE_BSTART, "block-start", T_NAME, NULL, bstart_names},
    {OPT_TUNE_MINBLOCK, "min-block", T_NUMBER, "min_block", NULL},
    {OPT_TUNE_THREADS, "threads", T_NUMBER, "threads", NULL},
    {OPT_TUNE_ADAPT_FIRST, "adapt-first-level", T_NUMBER, "adapt_first_level", NULL},
    {OPT_TUNE_TRIAL, "block-trial", T_NAME, NULL, onoff_names},
    {OPT_TUNE_TRIAL_FRAMES, "trial-frames", T_NUMBER, "trial_frames", NULL},
    {OPT_TUNE_MESH_ORDER, "mesh-order", T_NAME, NULL, order_names},
    {OPT_TUNE_LATENCY, "latency", T_NUMBER, "latency", NULL}, /* [2, 32] or 0 */
    {OPT_TUNE_WSEARCH, "window-search", T_NAME, NULL, onoff_names},
    {OPT_TUNE_WBASIS, "window-basis", T_NUMBER, "window_basis", NULL},
    {OPT_TUNE_WBASIS_DETAIL, "window-basis-detail", T_NUMBER, "window_basis_detail", NULL},
    {OPT_TUNE_SHAPE, "shape-alpha4", T_NUMBER, "shape_alpha4", NULL},
    {OPT_TUNE_WCTX, "window-ctx", T_NUMBER, "window_ctx", NULL},
};

/* Stores a value the bound accepts into its field (every accepted value fits the type). */
static void store_number(rpl_encoder_params *ep, const rpl_param_bound *b, double v)
{
    char *at = (char *)ep + b->offset;
    if (b->type == RPL_PARAM_UINT32) {
        const uint32_t u = (uint32_t)v;
        memcpy(at, &u, sizeof u);
    } else if (b->type == RPL_PARAM_INT32) {
        const int32_t i = (int32_t)v;
        memcpy(at, &i, sizeof i);
    } else {
        memcpy(at, &v, sizeof v);
    }
}

/* Stores name index v of a T_NAME option. */
static void store_name(rpl_encoder_params *ep, int id, int v)
{
    switch (id) {
    case OPT_TUNE_RELAX: ep->relax_rule = (uint8_t)v; break;
    case OPT_TUNE_SWSTART: ep->sweep_start = (uint8_t)v; break;
    case OPT_TUNE_HIER: ep->hierarchy = (uint8_t)v; break;
    case OPT_TUNE_TELEPORT: ep->teleport = (uint8_t)v; break;
    case OPT_TUNE_BSTART: ep->block_start = (uint8_t)v; break;
    case OPT_TUNE_TRIAL: ep->block_trial = (uint8_t)v; break;
    case OPT_TUNE_WSEARCH: ep->window_search = (uint32_t)v; break;
    case OPT_TUNE_MESH_ORDER: ep->mesh_order = (uint8_t)v; break;
    default: break;
    }
}

int cli_encoder_number(const char *cmd, const char *option, const char *field, const char *arg,
                       const char *also, double *out)
{
    const rpl_param_bound *b = rpl_encoder_param_bound(field);
    char *end;
    double v = strtod(arg, &end);
    if (!b || end == arg || *end || !rpl_param_bound_accepts(b, v)) {
        char range[96];
        rpl_param_bound_format(b, range, sizeof range);
        cli_usage_error(cmd, "--%s needs %s in %s%s, not '%s'", option,
                        b && b->type != RPL_PARAM_DOUBLE ? "a whole number" : "a number", range,
                        also ? also : "", arg);
        return EXIT_USAGE;
    }
    *out = v;
    return 0;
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
                store_name(ep, t->id, i);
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
    const rpl_param_bound *b = rpl_encoder_param_bound(t->field);
    if (t->id == OPT_TUNE_LAG && (!strcmp(arg, "auto") || !strcmp(arg, "off"))) {
        store_number(ep, b, !strcmp(arg, "auto") ? -1 : 0);
        return 1;
    }
    double v;
    if (cli_encoder_number(cmd, t->name, t->field, arg,
                           t->id == OPT_TUNE_LAG ? " (or auto, off)" : NULL, &v))
        return EXIT_USAGE;
    store_number(ep, b, v);
    return 1;
}
