/* The params structs' layout stamps (params.h) and the encoder's table of bounds
 * (include/ripple/encoder.h: rpl_encoder_param_bounds(), rpl_encoder_params_check()): the one
 * place the accepted values of rpl_encoder_params' numeric fields are written down. The
 * library checks them here, ripple's options parse by them (cli/encode_opts.c) and
 * docs/params.md states them (tests/check_doc_defaults.sh compares). */
#include "common/params.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <ripple/encoder.h>

#include "common/codec.h"
#include "common/coefmodel.h"
#include "common/diag.h"
#include "common/relax.h"
#include "common/shape.h"
#include "common/sweep.h"
#include "common/wintransform.h" /* RPL_WIN_LEARN_MAX */

int rpl_params_layout_known(uint32_t layout, uint32_t own)
{
    const uint32_t rev = layout & 0xffffu;
    return (layout >> 16) == (own >> 16) && rev >= 1 && rev <= (own & 0xffffu);
}

int rpl_params_check_layout(const char *what, const char *defaults, uint32_t layout,
                            uint32_t own, const uint64_t *reserved, size_t nreserved,
                            rpl_diag *diag)
{
    if ((layout >> 16) != (own >> 16))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "%s: not made by %s() (layout stamp 0x%08x, not 0x%04x....): always "
                        "start from the defaults, then change fields", what, defaults,
                        (unsigned)layout, (unsigned)(own >> 16));
    if (!rpl_params_layout_known(layout, own))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "%s: layout revision %u, this library knows 1 to %u (a program built "
                        "against newer ripple headers than the library it runs with)",
                        what, (unsigned)(layout & 0xffffu), (unsigned)(own & 0xffffu));
    for (size_t i = 0; i < nreserved; i++)
        if (reserved[i])
            return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                            "%s: reserved[%zu] is not zero (room for later fields: leave it "
                            "as %s() sets it)", what, i, defaults);
    return RPL_OK;
}

#define F(name) #name, offsetof(rpl_encoder_params, name)
#define WHOLE_MAX 4294967295.0 /* UINT32_MAX */

/* field, type, lo_open, hi_open, lo, hi, nextra, extra, default */
static const rpl_param_bound bounds[] = {
    {F(rel_step), RPL_PARAM_DOUBLE, 1, 0, 0, 1, 0, {0, 0}, 1e-3},
    {F(keyframe_interval), RPL_PARAM_UINT32, 0, 0, 0, WHOLE_MAX, 0, {0, 0}, 0},
    {F(rdo_lambda), RPL_PARAM_DOUBLE, 0, 1, 0, 1e6, 0, {0, 0}, RPL_ENCODER_DEFAULT_LAMBDA},
    {F(max_deviation), RPL_PARAM_DOUBLE, 0, 0, 0.5, 4, 0, {0, 0},
     RPL_ENCODER_DEFAULT_MAX_DEVIATION},
    {F(tangent_ratio), RPL_PARAM_DOUBLE, 1, 0, 0, 100, 0, {0, 0},
     RPL_ENCODER_DEFAULT_TANGENT_RATIO},
    /* 0: by the block structure (the encoder resolves it, steps.h) */
    {F(iframe_ratio), RPL_PARAM_DOUBLE, 0, 0, 0, 1, 0, {0, 0}, RPL_ENCODER_DEFAULT_IFRAME_RATIO},
    {F(block_iframe_ratio), RPL_PARAM_DOUBLE, 1, 0, 0, 16, 0, {0, 0},
     RPL_ENCODER_DEFAULT_BLOCK_IFRAME_RATIO},
    {F(level_ratio), RPL_PARAM_DOUBLE, 1, 0, 0, 4, 0, {0, 0}, RPL_ENCODER_DEFAULT_LEVEL_RATIO},
    {F(feature_sigma), RPL_PARAM_DOUBLE, 1, 1, 0, 1e6, 0, {0, 0},
     RPL_RELAX_DEFAULT_FEATURE_SIGMA},
    {F(gs_sweeps), RPL_PARAM_UINT32, 0, 0, 0, RPL_CODEC_MAX_SWEEPS, 0, {0, 0}, RPL_ENCODER_DEFAULT_SWEEPS},
    {F(gs_step), RPL_PARAM_DOUBLE, 1, 1, 0, 2, 0, {0, 0}, 1.3},
    /* -1: the encoder looks for a lag; 0: off */
    {F(long_term_lag), RPL_PARAM_INT32, 0, 0, 2, RPL_COEF_MAX_LAG, 2, {-1, 0}, -1},
    /* 0: no look-ahead (every P-frame on its own); 1 is no window */
    {F(latency), RPL_PARAM_UINT32, 0, 0, 2, RPL_ENCODER_MAX_LATENCY, 1, {0, 0},
     RPL_ENCODER_DEFAULT_LATENCY},
    /* a flag: 1 decides each window's length by rate (the default since the search's trials
     * are skipped where they cannot pay: docs/results.md) */
    {F(window_search), RPL_PARAM_UINT32, 0, 0, 0, 1, 0, {0, 0}, 1},
    /* band 0's learned window basis: its most vectors, 0 off */
    {F(window_basis), RPL_PARAM_UINT32, 0, 0, 0, RPL_WIN_LEARN_MAX, 0, {0, 0},
     RPL_ENCODER_DEFAULT_WINDOW_BASIS},
    /* the detail bands' learned window basis (codec v7): its most vectors, 0 off (v6) */
    {F(window_basis_detail), RPL_PARAM_UINT32, 0, 0, 0, RPL_WIN_LEARN_MAX, 0, {0, 0},
     RPL_ENCODER_DEFAULT_WINDOW_BASIS_DETAIL},
    /* the per-vertex steps' exponent in quarters (codec v8), 0 off */
    {F(shape_alpha4), RPL_PARAM_UINT32, 0, 0, 0, RPL_SHAPE_MAX_ALPHA4, 1, {RPL_ENCODER_SHAPE_AUTO, 0},
     RPL_ENCODER_DEFAULT_SHAPE_ALPHA4},
    /* a flag: codec v9's window contexts, 0 the older ones */
    {F(window_ctx), RPL_PARAM_UINT32, 0, 0, 0, 1, 0, {0, 0}, RPL_ENCODER_DEFAULT_WINDOW_CTX},
    {F(block_threshold), RPL_PARAM_DOUBLE, 0, 1, 0, 1, 0, {0, 0},
     RPL_ENCODER_DEFAULT_BLOCK_THRESHOLD},
    {F(min_block), RPL_PARAM_UINT32, 0, 0, 1, WHOLE_MAX, 0, {0, 0}, 20},
    {F(adapt_first_level), RPL_PARAM_UINT32, 0, 0, 0, 64, 0, {0, 0}, 1},
    {F(trial_frames), RPL_PARAM_UINT32, 0, 0, 0, WHOLE_MAX, 0, {0, 0}, 20},
    {F(threads), RPL_PARAM_UINT32, 0, 0, 0, 256, 0, {0, 0}, 1},
    /* 0: no quality target (rate control off) */
    {F(quality), RPL_PARAM_DOUBLE, 0, 0, 1, 100, 1, {0, 0}, 0},
};

const rpl_param_bound *rpl_encoder_param_bounds(size_t *count)
{
    if (count)
        *count = sizeof bounds / sizeof bounds[0];
    return bounds;
}

const rpl_param_bound *rpl_encoder_param_bound(const char *field)
{
    for (size_t i = 0; field && i < sizeof bounds / sizeof bounds[0]; i++)
        if (!strcmp(bounds[i].field, field))
            return &bounds[i];
    return NULL;
}

int rpl_param_bound_accepts(const rpl_param_bound *b, double v)
{
    if (!b || isnan(v))
        return 0;
    for (unsigned i = 0; i < b->nextra && i < 2; i++)
        if (v == b->extra[i])
            return 1;
    if (b->type != RPL_PARAM_DOUBLE && v != floor(v))
        return 0;
    return (b->lo_open ? v > b->lo : v >= b->lo) && (b->hi_open ? v < b->hi : v <= b->hi);
}

int rpl_param_bound_format(const rpl_param_bound *b, char *buf, size_t size)
{
    if (!b)
        return snprintf(buf, size, "?");
    int n = snprintf(buf, size, "%c%.10g, %.10g%c", b->lo_open ? '(' : '[', b->lo, b->hi,
                     b->hi_open ? ')' : ']');
    for (unsigned i = 0; i < b->nextra && i < 2 && n >= 0; i++) {
        const size_t at = (size_t)n < size ? (size_t)n : size ? size - 1 : 0;
        int k = snprintf(size ? buf + at : buf, size ? size - at : 0, "%s%.10g",
                         i ? ", " : " or ", b->extra[i]);
        n = k < 0 ? k : n + k;
    }
    return n;
}

/* The value of b's field in p, as a double (every uint32 and int32 is exact). */
static double field_value(const rpl_encoder_params *p, const rpl_param_bound *b)
{
    const char *at = (const char *)p + b->offset;
    if (b->type == RPL_PARAM_UINT32) {
        uint32_t v;
        memcpy(&v, at, sizeof v);
        return v;
    }
    if (b->type == RPL_PARAM_INT32) {
        int32_t v;
        memcpy(&v, at, sizeof v);
        return v;
    }
    double v;
    memcpy(&v, at, sizeof v);
    return v;
}

int rpl_encoder_params_check(const rpl_encoder_params *p, rpl_diag *diag)
{
    if (!p)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "encode: params NULL");
    RPL_TRY(RPL_PARAMS_CHECK_LAYOUT("encode: rpl_encoder_params", "rpl_encoder_default_params",
                                    p, RPL_ENCODER_PARAMS_LAYOUT, diag));
    if (p->reserved32)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: rpl_encoder_params: reserved32 is not zero (room for a later "
                        "field: leave it as rpl_encoder_default_params() sets it)");
    /* a rate-control target overrides rel_step: it is not read then */
    const int target = p->target_bpvf != 0 || p->max_error != 0 || p->quality != 0;
    for (size_t i = 0; i < sizeof bounds / sizeof bounds[0]; i++) {
        const rpl_param_bound *b = &bounds[i];
        const double v = field_value(p, b);
        if ((b->offset != offsetof(rpl_encoder_params, rel_step) || !target) &&
            !rpl_param_bound_accepts(b, v)) {
            char range[96];
            rpl_param_bound_format(b, range, sizeof range);
            return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                            "encode: %s must be %s in %s, not %.10g", b->field,
                            b->type == RPL_PARAM_DOUBLE ? "a number" : "a whole number", range,
                            v);
        }
    }
    if ((p->relax_rule != RPL_RELAX_GSS99 && p->relax_rule != RPL_RELAX_BILATERAL) ||
        p->sweep_start >= RPL_START_COUNT || p->even_first > 1)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: bad subdivision parameters (rule %u, start %u, even_first %u)",
                        p->relax_rule, p->sweep_start, p->even_first);
    if (p->hierarchy > RPL_HIERARCHY_AUTO || p->teleport > 1 ||
        p->block_start > RPL_BLOCK_START_IFRAME || p->block_trial > 1 ||
        p->mesh_order > RPL_MESH_ORDER_AUTO)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: bad hierarchy options (hierarchy %u, teleport %u, block start "
                        "%u, block trial %u, mesh order %u)",
                        p->hierarchy, p->teleport, p->block_start, p->block_trial,
                        p->mesh_order);
    if (p->metadata && strlen(p->metadata) > RPL_ENCODER_MAX_METADATA)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: metadata of %zu bytes (at most %d)", strlen(p->metadata),
                        RPL_ENCODER_MAX_METADATA);
    return RPL_OK;
}
