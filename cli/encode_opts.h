/* The encoder's tuning options, shared by `ripple encode` and `ripple rd`: one table of names
 * and the rpl_encoder_params field each sets, so both commands parse and document them the
 * same way; the ranges are the library's (rpl_encoder_param_bounds()). */
#ifndef RPL_CLI_ENCODE_OPTS_H
#define RPL_CLI_ENCODE_OPTS_H

#include <getopt.h>

#include <ripple/encoder.h>

/* Long-option ids of the tuning options (above every subcommand's own, OPT_FIRST_LOCAL..). */
enum {
    OPT_TUNE_KEYINT = 400,
    OPT_TUNE_LAMBDA,
    OPT_TUNE_MAXDEV,
    OPT_TUNE_TRATIO,
    OPT_TUNE_IRATIO,
    OPT_TUNE_LRATIO,
    OPT_TUNE_RELAX,
    OPT_TUNE_SWEEPS,
    OPT_TUNE_SWSTEP,
    OPT_TUNE_SWSTART,
    OPT_TUNE_LAG,
    OPT_TUNE_HIER,
    OPT_TUNE_TELEPORT,
    OPT_TUNE_BTHRESH,
    OPT_TUNE_BSTART,
    OPT_TUNE_MINBLOCK,
    OPT_TUNE_THREADS,
    OPT_TUNE_ADAPT_FIRST,
    OPT_TUNE_TRIAL,
    OPT_TUNE_TRIAL_FRAMES,
    OPT_TUNE_MESH_ORDER,
    OPT_TUNE_LATENCY,
    OPT_TUNE_WSEARCH,
    OPT_TUNE_WBASIS,
    OPT_TUNE_WBASIS_DETAIL,
    OPT_TUNE_WCTX,
    OPT_TUNE_SHAPE,
};

#define CLI_ENCODE_TUNING_LONGOPTS                                                             \
    {"keyframe-interval", required_argument, NULL, OPT_TUNE_KEYINT},                           \
        {"lambda", required_argument, NULL, OPT_TUNE_LAMBDA},                                  \
        {"max-deviation", required_argument, NULL, OPT_TUNE_MAXDEV},                           \
        {"tangent-ratio", required_argument, NULL, OPT_TUNE_TRATIO},                           \
        {"iframe-ratio", required_argument, NULL, OPT_TUNE_IRATIO},                            \
        {"level-ratio", required_argument, NULL, OPT_TUNE_LRATIO},                             \
        {"relax", required_argument, NULL, OPT_TUNE_RELAX},                                    \
        {"sweeps", required_argument, NULL, OPT_TUNE_SWEEPS},                                  \
        {"sweep-step", required_argument, NULL, OPT_TUNE_SWSTEP},                              \
        {"sweep-start", required_argument, NULL, OPT_TUNE_SWSTART},                            \
        {"long-term-lag", required_argument, NULL, OPT_TUNE_LAG},                              \
        {"hierarchy", required_argument, NULL, OPT_TUNE_HIER},                                 \
        {"teleport", required_argument, NULL, OPT_TUNE_TELEPORT},                              \
        {"block-threshold", required_argument, NULL, OPT_TUNE_BTHRESH},                        \
        {"block-start", required_argument, NULL, OPT_TUNE_BSTART},                             \
        {"min-block", required_argument, NULL, OPT_TUNE_MINBLOCK},                             \
        {"threads", required_argument, NULL, OPT_TUNE_THREADS},                                \
        {"adapt-first-level", required_argument, NULL, OPT_TUNE_ADAPT_FIRST},                  \
        {"block-trial", required_argument, NULL, OPT_TUNE_TRIAL},                              \
        {"trial-frames", required_argument, NULL, OPT_TUNE_TRIAL_FRAMES},                      \
        {"mesh-order", required_argument, NULL, OPT_TUNE_MESH_ORDER},                          \
        {"latency", required_argument, NULL, OPT_TUNE_LATENCY},                                \
        {"window-search", required_argument, NULL, OPT_TUNE_WSEARCH},                          \
        {"window-basis", required_argument, NULL, OPT_TUNE_WBASIS},                            \
        {"window-basis-detail", required_argument, NULL, OPT_TUNE_WBASIS_DETAIL},              \
        {"shape-alpha4", required_argument, NULL, OPT_TUNE_SHAPE},                           \
        {"window-ctx", required_argument, NULL, OPT_TUNE_WCTX}

#define CLI_ENCODE_TUNING_HELP                                                                 \
    "  --keyframe-interval N  start a block (a random-access point, an I-frame) every N\n"     \
    "                      frames (default 0: one block)\n"                                    \
    "  --lambda L          rate-distortion trade-off of the quantiser, in squared steps\n"     \
    "                      per bit (default 0.15; 0: plain rounding)\n"                        \
    "  --max-deviation D   the most, in steps, the optimisation may move a coefficient\n"      \
    "                      (0.5 to 4, default 1.25; bounds every vertex's error)\n"            \
    "  --tangent-ratio T   tangential steps are T times the normal step (default 1.5)\n"       \
    "  --iframe-ratio R    the first I-frame's steps are R times the others (0 <= R <= 1;\n"   \
    "                      default 0: by the keyframe interval, 0.6 in one block, 0.5\n"       \
    "                      in two, 0.25 in more)\n"                                            \
    "  --level-ratio R     each coarser level's step is R times the finer one's (0 < R <= 4,\n" \
    "                      default 0.8)\n"                                                     \
    "  --relax R           relaxation rule: anisotropic (default; feature-preserving) or\n"    \
    "                      isotropic\n"                                                        \
    "  --sweeps N          Gauss-Seidel sweeps of the subdivision (0..64, default 7)\n"        \
    "  --sweep-step W      their relaxation factor (0 < W < 2, default 1.3)\n"                 \
    "  --sweep-start S     their start: cluster, even-row, even-mean (default), propagate\n"   \
    "  --long-term-lag L   predict bands from the previous cycle of a looping motion, L\n"     \
    "                      frames back: auto (default: the encoder looks for a loop), off,\n"  \
    "                      or 2..64\n"                                                        \
    "  --hierarchy H       auto (default: adaptive where a block start can be proposed and\n" \
    "                      pay, i.e. no loop and 2 x min-block frames; else static), static\n" \
    "                      (one hierarchy, built on the first frame) or adaptive (adapted\n"  \
    "                      to every frame by swaps and teleports; a new block where it beats\n" \
    "                      the block's and codes in fewer bytes: docs/adapt.md)\n"          \
    "  --teleport on|off   adaptive: vertex teleportation (default on)\n"                     \
    "  --block-threshold T adaptive: propose a new block when the adapted hierarchy's\n"      \
    "                      quadric error is below (1 - T) x the block's (0 <= T < 1,\n"      \
    "                      default 0.05; 0.2 suits --block-trial off)\n"                    \
    "  --block-start S     adaptive blocks start seamless (default: weights of the last\n"     \
    "                      I-frame), seamless-last (weights of the last frame) or iframe\n"    \
    "  --min-block N       adaptive: the shortest block an adaptation starts (default 20)\n"  \
    "  --adapt-first-level K  adaptive: adapt the clusterings of levels K and coarser\n"     \
    "                      (default 1: the finest stays as built; 0: every level)\n"         \
    "  --block-trial on|off  adaptive: decide each proposed block start by coding the\n"     \
    "                      frames to the next one both ways, keeping the smaller (default\n" \
    "                      on; off: every proposal starts a block)\n"                         \
    "  --trial-frames N    adaptive: frames coded both ways per proposal (default 20; 0: up\n" \
    "                      to the next; up to 3 N while the new block's frames are cheaper)\n" \
    "  --threads N         worker threads, 0 = every core (default 1; same bytes for any N)\n" \
    "  --mesh-order O      what the stream may reorder: auto (default: keep for a mesh\n"    \
    "                      with polygons, else vertices), keep (vertices, triangles and\n"  \
    "                      corners as given), vertices (the vertex order kept; triangle\n"  \
    "                      order and corners free, winding kept), renumber (the vertices\n" \
    "                      too; the input ids travel, ripple decode writes the input's\n"   \
    "                      order) or renumber-nomap (smallest: no input ids); the smallest\n" \
    "                      connectivity among the allowed forms is kept\n"

/* The window options' help, its own literal (one would pass C's 4095-character minimum). */
#define CLI_ENCODE_WINDOW_HELP                                                                 \
    "  --latency N         frames of look-ahead: 0 codes every frame on its own (a decoder\n"  \
    "                      shows each frame as soon as it arrives), 2..32 (default 32)\n"    \
    "                      codes the P-frames in windows of N through a temporal transform\n"\
    "                      (far fewer bits for smooth motion; the decoder keeps a window,\n"  \
    "                      12 bytes per vertex and frame of it); --max-error uses 0\n"       \
    "  --window-search on|off  windows: choose each window's length by rate, N or two of\n" \
    "                      N / 2, by coding both where the first shows a cue (default on;\n"\
    "                      off: fixed windows, a faster encode; the same format, N stays\n" \
    "                      the most a window holds)\n"                                      \
    "  --window-basis R    windows: code band 0 (the coarsest positions) in a basis of up\n" \
    "                      to R vectors (1..8) learned from each window where it pays\n"   \
    "                      (default 8; 0: the fixed bases only, a little faster)\n"   \
    "  --window-basis-detail R  windows: the same for each detail band (the finer levels)\n"\
    "                      of at least 4 N coefficients, up to R vectors (1..8; default\n"\
    "                      8, codec v7; 0: the fixed bases, a codec v6 stream)\n"\
    "  --shape-alpha4 A    detail steps per vertex ~ (its mean edge length / the level's)\n"\
    "                      ^ (A / 4), clamped to [1/4, 4], for the normal error (1..8;\n"\
    "                      0: the level's steps; 255: by the mesh, A = 1 with each level's\n"\
    "                      step divided by its mean scale where the first frame's edge\n"\
    "                      lengths vary, none on near-uniform meshes: the default;\n"\
    "                      shaped steps write codec v8)\n"\
    "  --window-ctx 0|1    windows: 1 (default) codec v9's contexts (two adaptation rates,\n"\
    "                      the signs and magnitudes by the mesh neighbours'); 0: the older\n"\
    "                      contexts, v7 (v6, v8), which decoders before v9 read\n"

/** Parses arg as the value of the numeric rpl_encoder_params field `field` for option
 * --option: 0 with *out set when the library's table accepts it (rpl_encoder_param_bound()),
 * else EXIT_USAGE after printing "--lambda needs a number in [0, 1000000), not 'x'" for
 * command cmd (also: more accepted text for the message, or NULL). */
int cli_encoder_number(const char *cmd, const char *option, const char *field, const char *arg,
                       const char *also, double *out);

/** Applies tuning option opt (its argument arg) to ep. Returns 1 when opt is a tuning option
 * and arg is valid, 0 when opt is not a tuning option, EXIT_USAGE after printing a usage
 * error for command cmd ("--lambda needs a number in [0, 1000000), not 'x'"). */
int cli_encode_tuning_option(const char *cmd, int opt, const char *arg, rpl_encoder_params *ep);

#endif
