/* The ripple program: what its subcommands share (exit codes, common options, output). */
#ifndef RPL_CLI_H
#define RPL_CLI_H

#include <stdio.h>

#include <ripple/ripple.h>

/** Exit codes, documented in `ripple --help`. */
enum {
    EXIT_OK = 0,
    EXIT_BAD_INPUT = 1, /* malformed, inconsistent or over-limit input */
    EXIT_USAGE = 2,     /* bad command line */
    EXIT_IO = 3,        /* a file could not be read or written, out of memory */
};

/** Options every subcommand that reads or writes animations understands. */
typedef struct cli_common {
    const char *mesh;   /* --mesh: connectivity OBJ of PC2 / MDD inputs */
    const char *output; /* -o */
    int force;          /* -f, --force */
    int quiet;          /* -q: only errors on stderr */
    int verbose;        /* -v: more detail */
    int json;           /* --json: one object on stdout */
    rpl_limits limits;  /* --max-vertices, --max-triangles, --max-frames */
    uint64_t max_memory; /* --max-memory: the decoder's cap; 0: the library's default */
} cli_common;

/** The exit code for a library status. */
int cli_exit_code(int status);

/** Prints "ripple CMD: <message>" (the diag's message without a leading "CMD: ", or the
 * status name) to stderr and returns the exit code of status. */
int cli_report(const char *cmd, int status, const rpl_diag *d);

/** Prints "ripple CMD: <formatted message>" to stderr, returns EXIT_USAGE. */
int cli_usage_error(const char *cmd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/** The read options for an input given the common options. */
rpl_read_opts cli_read_opts(const cli_common *c);

/** Parses a non-negative integer option value that must fit in uint32_t; returns 0 or -1. */
int cli_parse_u32(const char *s, uint32_t *out);

/** Parses a non-negative integer that must fit in uint64_t; returns 0 or -1. */
int cli_parse_u64(const char *s, uint64_t *out);

/** Parses a positive size in bytes: a number with an optional K, M, G or T suffix (powers of
 * 1024, either case, optionally followed by "B" or "iB"; "1.5G" is fine, "1.5" is not: a
 * whole number of bytes), at least 1 and below 2^64; returns 0 or -1. */
int cli_parse_bytes(const char *s, uint64_t *out);

/** Writes n bytes as "1.5 GiB" (or "123 bytes") into buf. */
void cli_format_bytes(char *buf, size_t size, uint64_t n);

/** The decimation options of `ripple pyramid` and `ripple edit`: --ratio (a fraction of the
 * vertices removed per level, in (0, 1)) and --min-vertices (a positive count). Return 0, or
 * EXIT_USAGE after the message naming CMD, the option and arg; *out is set only on 0. */
int cli_parse_ratio(const char *cmd, const char *arg, double *out);
int cli_parse_min_vertices(const char *cmd, const char *arg, uint32_t *out);

/** "dir/name.pc2" -> "dir/name.obj" (malloc'd; NULL when out of memory): where the
 * connectivity of a PC2 / MDD output goes, so ripple finds it again. */
char *cli_sibling_obj(const char *path);

/** Nonzero when an animation output at path is a PC2 / MDD cache (as the writer resolves
 * it: an existing directory or a pattern is an OBJ sequence whatever its extension), whose
 * connectivity goes beside it. */
int cli_cache_output(const char *path);

/** Nonzero when path ends with ext (lowercase, with its dot), ignoring ASCII case. */
int cli_has_ext(const char *path, const char *ext);

/** Nonzero when a and b (b may be NULL or empty) name the same existing file. */
int cli_same_file(const char *a, const char *b);

/* Subcommands: argc/argv start at the subcommand name. Each returns an exit code. */
int cmd_info(int argc, char **argv);
int cmd_convert(int argc, char **argv);
int cmd_eval(int argc, char **argv);
int cmd_pyramid(int argc, char **argv);
int cmd_encode(int argc, char **argv);
int cmd_decode(int argc, char **argv);
int cmd_rd(int argc, char **argv);
int cmd_edit(int argc, char **argv); /* the ripple-edit program (RPL_HAVE_EDIT_SCRIPT) */

/** Replaces the process with program (found beside this executable, else on PATH) run
 * with argv (NULL-terminated; argv[0] is passed on as it is). Returns only when that
 * fails: prints why, naming cmd, and returns EXIT_IO. */
int cli_run_program(const char *cmd, const char *program, char **argv);

#endif
