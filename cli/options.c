/* Shared options, status reporting and number parsing; see cli.h and options.h. */
#include "options.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

void cli_common_init(cli_common *c)
{
    memset(c, 0, sizeof *c);
    rpl_limits_default(&c->limits);
}

int cli_parse_u64(const char *s, uint64_t *out)
{
    if (!s || !*s || *s == '-' || *s == '+')
        return -1;
    errno = 0;
    char *end;
    unsigned long long v = strtoull(s, &end, 10);
    if (errno || *end)
        return -1;
    *out = v;
    return 0;
}

int cli_parse_bytes(const char *s, uint64_t *out)
{
    if (!s || !*s || *s == '-' || *s == '+')
        return -1;
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s)
        return -1;
    static const char units[] = "KMGT";
    const char *u = *end ? strchr(units, *end >= 'a' ? *end - 'a' + 'A' : *end) : NULL;
    if (*end && !u)
        return -1;
    if (u) {
        v = ldexp(v, 10 * (int)(u - units + 1));
        end++;
        if (!strcmp(end, "iB") || !strcmp(end, "B"))
            end += strlen(end);
    }
    if (*end || !(v >= 1) || !(v < 0x1p64) || v != floor(v))
        return -1; /* a whole number of bytes */
    *out = (uint64_t)v;
    return 0;
}

void cli_format_bytes(char *buf, size_t size, uint64_t n)
{
    static const char *const units[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    if (n < 1024) {
        snprintf(buf, size, "%llu bytes", (unsigned long long)n);
        return;
    }
    double v = (double)n;
    int k = -1;
    while (v >= 1024 && k < 5) {
        v /= 1024;
        k++;
    }
    snprintf(buf, size, "%.4g %s", v, units[k]);
}

void cli_print_memory_default(FILE *f)
{
    rpl_decoder_params p;
    rpl_decoder_default_params(&p);
    char b[32], least[32];
    cli_format_bytes(b, sizeof b, p.max_memory);
    cli_format_bytes(least, sizeof least, rpl_decoder_memory_floor(&p));
    fprintf(f, "(the library's memory cap, the default of --max-memory: %s; the least it may "
            "be: %s)\n", p.max_memory ? b : "none", least);
}

void cli_decoder_params(const cli_common *c, rpl_decoder_params *dp)
{
    rpl_decoder_default_params(dp);
    dp->max_vertices = c->limits.max_vertices ? c->limits.max_vertices : dp->max_vertices;
    dp->max_triangles = c->limits.max_triangles ? c->limits.max_triangles : dp->max_triangles;
    dp->max_frames = c->limits.max_frames ? c->limits.max_frames : dp->max_frames;
    if (c->max_memory)
        dp->max_memory = c->max_memory;
}

int cli_parse_u32(const char *s, uint32_t *out)
{
    uint64_t v;
    if (cli_parse_u64(s, &v) || v > UINT32_MAX)
        return -1;
    *out = (uint32_t)v;
    return 0;
}

int cli_parse_ratio(const char *cmd, const char *arg, double *out)
{
    char *end;
    const double v = strtod(arg, &end);
    if (*end || !(v > 0 && v < 1))
        return cli_usage_error(cmd, "--ratio needs a number in (0, 1), not '%s'", arg);
    *out = v;
    return 0;
}

int cli_parse_min_vertices(const char *cmd, const char *arg, uint32_t *out)
{
    uint32_t v;
    if (cli_parse_u32(arg, &v) || v < 1)
        return cli_usage_error(cmd, "--min-vertices needs a positive integer, not '%s'", arg);
    *out = v;
    return 0;
}

int cli_usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "ripple %s: ", cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n(see ripple %s --help)\n", cmd);
    return EXIT_USAGE;
}

int cli_common_option(cli_common *c, const char *cmd, int opt, const char *arg)
{
    uint32_t *limit = NULL;
    const char *name = NULL;
    switch (opt) {
    case OPT_MESH: c->mesh = arg; return 1;
    case 'o': c->output = arg; return 1;
    case 'f': c->force = 1; return 1;
    case 'q': c->quiet = 1; return 1;
    case 'v': c->verbose = 1; return 1;
    case OPT_JSON: c->json = 1; return 1;
    case OPT_MAX_MEMORY: {
        if (cli_parse_bytes(arg, &c->max_memory)) {
            cli_usage_error(cmd, "--max-memory needs a size in bytes such as 512M or 2G, not "
                            "'%s'", arg);
            return -1;
        }
        /* below what a decoder needs before any stream, no decoder can be made */
        rpl_decoder_params p;
        rpl_decoder_default_params(&p);
        const uint64_t need = rpl_decoder_memory_floor(&p);
        if (c->max_memory < need) {
            char least[32];
            cli_format_bytes(least, sizeof least, need);
            cli_usage_error(cmd, "--max-memory '%s' is below the %s a decoder needs before any "
                            "stream (its own state)", arg, least);
            return -1;
        }
        return 1;
    }
    case OPT_MAX_VERTICES: limit = &c->limits.max_vertices; name = "--max-vertices"; break;
    case OPT_MAX_TRIANGLES: limit = &c->limits.max_triangles; name = "--max-triangles"; break;
    case OPT_MAX_FRAMES: limit = &c->limits.max_frames; name = "--max-frames"; break;
    case '?':
        /* getopt_long has printed what was wrong */
        fprintf(stderr, "(see ripple %s --help)\n", cmd);
        return -1;
    case ':':
        fprintf(stderr, "(see ripple %s --help)\n", cmd);
        return -1;
    default: return 0;
    }
    if (cli_parse_u32(arg, limit) || *limit == 0) {
        cli_usage_error(cmd, "%s needs a positive integer below 2^32, not '%s'", name, arg);
        return -1;
    }
    return 1;
}

rpl_read_opts cli_read_opts(const cli_common *c)
{
    rpl_read_opts o;
    memset(&o, 0, sizeof o);
    o.format = RPL_FORMAT_AUTO;
    o.mesh_path = c->mesh;
    o.limits = c->limits;
    return o;
}

int cli_exit_code(int status)
{
    switch (status) {
    case RPL_OK:
    case RPL_END: return EXIT_OK;
    case RPL_ERR_INVALID_ARG: return EXIT_USAGE;
    case RPL_ERR_IO:
    case RPL_ERR_NOMEM:
    case RPL_ERR_EXISTS: return EXIT_IO;
    default: return EXIT_BAD_INPUT;
    }
}

int cli_report(const char *cmd, int status, const rpl_diag *d)
{
    if (d && d->message[0]) {
        /* the library's messages may start with the function's name ("encode: ..."): when
         * that is the command's, it is said once */
        const char *m = d->message;
        const size_t n = strlen(cmd);
        if (!strncmp(m, cmd, n) && m[n] == ':' && m[n + 1] == ' ')
            m += n + 2;
        fprintf(stderr, "ripple %s: %s\n", cmd, m);
    } else {
        fprintf(stderr, "ripple %s: %s\n", cmd, rpl_strerror(status));
    }
    if (status == RPL_ERR_EXISTS)
        fprintf(stderr, "(pass -f / --force to replace it)\n");
    return cli_exit_code(status);
}

char *cli_sibling_obj(const char *path)
{
    size_t n = strlen(path);
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    if (!dot || (slash && dot < slash))
        dot = path + n;
    size_t stem = (size_t)(dot - path);
    char *p = malloc(stem + 5);
    if (p) {
        memcpy(p, path, stem);
        memcpy(p + stem, ".obj", 5);
    }
    return p;
}

int cli_cache_output(const char *path)
{
    rpl_format f;
    return rpl_format_resolve(path, 1, &f, NULL) == RPL_OK &&
           (f == RPL_FORMAT_PC2 || f == RPL_FORMAT_MDD);
}

int cli_has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), e = strlen(ext);
    if (n < e)
        return 0;
    for (size_t i = 0; i < e; i++) {
        char a = path[n - e + i], b = ext[i];
        if (a >= 'A' && a <= 'Z')
            a = (char)(a - 'A' + 'a');
        if (a != b)
            return 0;
    }
    return 1;
}

int cli_same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    return b && *b && stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
           sa.st_ino == sb.st_ino;
}
