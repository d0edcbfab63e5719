/* Command-line options shared by every subcommand (getopt_long tables). */
#ifndef RPL_CLI_OPTIONS_H
#define RPL_CLI_OPTIONS_H

#include <getopt.h>

#include "cli.h"

/* Long-only options get codes above the char range. */
enum {
    OPT_MESH = 256,
    OPT_JSON,
    OPT_MAX_VERTICES,
    OPT_MAX_TRIANGLES,
    OPT_MAX_FRAMES,
    OPT_HELP,
    OPT_MAX_MEMORY,
    OPT_FIRST_LOCAL = 300, /* subcommands number their own long options from here */
};

/* The common options in groups, so that a subcommand's table and help list only those that
 * apply to it: --mesh (it reads PC2 / MDD animations), -o (it writes an output named so),
 * -f (it writes outputs), and the options of every subcommand. */
#define CLI_OPT_MESH {"mesh", required_argument, NULL, OPT_MESH}
#define CLI_OPT_OUTPUT {"output", required_argument, NULL, 'o'}
#define CLI_OPT_FORCE {"force", no_argument, NULL, 'f'}
#define CLI_OPTS_BASE                                                                          \
    {"quiet", no_argument, NULL, 'q'},                                                         \
    {"verbose", no_argument, NULL, 'v'},                                                       \
    {"json", no_argument, NULL, OPT_JSON},                                                     \
    {"max-vertices", required_argument, NULL, OPT_MAX_VERTICES},                               \
    {"max-triangles", required_argument, NULL, OPT_MAX_TRIANGLES},                             \
    {"max-frames", required_argument, NULL, OPT_MAX_FRAMES},                                   \
    {"help", no_argument, NULL, 'h'}

/* All of them: subcommands that read animations and write outputs named by -o. */
#define CLI_COMMON_LONGOPTS CLI_OPT_MESH, CLI_OPT_OUTPUT, CLI_OPT_FORCE, CLI_OPTS_BASE

#define CLI_COMMON_SHORTOPTS "o:fqvh"
#define CLI_SHORTOPTS_NO_OUTPUT "fqvh"         /* -f without -o (eval) */
#define CLI_SHORTOPTS_READ_ONLY "qvh"          /* neither (info) */

/* The help text of each group, in the order of CLI_COMMON_HELP. */
#define CLI_HELP_MESH                                                                          \
    "  --mesh FILE.obj     connectivity of PC2 / MDD inputs (default: the .obj of the same\n"  \
    "                      base name beside the cache, else the only .obj in its folder)\n"
#define CLI_HELP_OUTPUT                                                                        \
    "  -o, --output PATH   output file (or printf pattern / folder for OBJ sequences)\n"
#define CLI_HELP_FORCE                                                                         \
    "  -f, --force         replace existing outputs (they are kept otherwise)\n"
#define CLI_HELP_BASE                                                                          \
    "  -q, --quiet         print only errors\n"                                                \
    "  -v, --verbose       print more detail\n"                                                \
    "  --json              print one JSON object on stdout instead of text\n"                   \
    "  --max-vertices N, --max-triangles N, --max-frames N\n"                                   \
    "                      limits on counts read from files (defaults 16777216, 33554432,\n"  \
    "                      1048576)\n"                                                         \
    "  -h, --help          this help\n"

#define CLI_COMMON_HELP CLI_HELP_MESH CLI_HELP_OUTPUT CLI_HELP_FORCE CLI_HELP_BASE

/* The options of the subcommands that decode streams (decode, info, edit, rd, eval). */
#define CLI_DECODE_LONGOPTS {"max-memory", required_argument, NULL, OPT_MAX_MEMORY}

#define CLI_DECODE_HELP                                                                        \
    "  --max-memory SIZE   refuse a stream whose decoder would need more memory than SIZE\n"   \
    "                      bytes (a K, M, G or T suffix: powers of 1024), checked before\n"    \
    "                      anything is allocated for it; default: the library's cap\n"

/** Prints the library's default memory cap (rpl_decoder_default_params()) as a help line. */
void cli_print_memory_default(FILE *f);

/** The decoder parameters of c: the library's defaults with c's count limits and memory cap. */
void cli_decoder_params(const cli_common *c, rpl_decoder_params *dp);

/** Handles one common option. Returns 1 when opt was a common option, 0 when it is not one
 * (the subcommand handles it), or -1 after printing a usage error (bad value, '?'). */
int cli_common_option(cli_common *c, const char *cmd, int opt, const char *arg);

/** Initialises c with defaults. */
void cli_common_init(cli_common *c);

#endif
