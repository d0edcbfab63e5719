/* Internal: OBJ sequences on disk. A sequence is a directory of numbered .obj files, or a
 * printf-style pattern with one integer conversion ("out/frame_%04d.obj"); either way the
 * frames are ordered by their number, compared as integers (frame_2 before frame_10). */
#ifndef RPL_IO_SEQ_H
#define RPL_IO_SEQ_H

#include <stdint.h>

#include <ripple/common.h>

/** A parsed pattern: dir / prefix <number> suffix. */
typedef struct rpl_pattern {
    char *dir;    /**< the directory part ("." when the pattern has none) */
    char *prefix; /**< file-name text before the conversion, "%%" turned into "%" */
    char *suffix; /**< file-name text after it */
    int zero_pad; /**< the '0' flag: pad the number with zeros to width */
    int width;    /**< minimum digits (space-padded without the '0' flag), 0 for none */
} rpl_pattern;

/** Parses path as a pattern. Returns 1 (p filled) when it holds one conversion %d, %i or %u
 * with an optional '0' flag and width ("%04d", "%5d"), 0 when it holds no conversion (only
 * "%%" or no '%' at all; p untouched), or RPL_ERR_INVALID_ARG for a malformed pattern: two
 * conversions, another conversion (%s, %x, %.3d, ...), or a conversion in the directory part. */
int rpl_pattern_parse(rpl_pattern *p, const char *path, rpl_diag *diag);

/** Frees p's strings and zeroes it; NULL is ignored. */
void rpl_pattern_free(rpl_pattern *p);

/** The path of frame n, as printf would format it; malloc'd, NULL when out of memory. */
char *rpl_pattern_format(const rpl_pattern *p, uint32_t n);

/** The files of a pattern (path is its text, for messages): every name in p->dir made of
 * prefix, digits (after spaces when the pattern pads with spaces) and suffix, ordered by the
 * number. *paths is a malloc'd array of malloc'd paths (rpl_free_names()).
 * Errors: RPL_ERR_IO (no such directory), RPL_ERR_EMPTY (no match), RPL_ERR_FORMAT (two files
 * with the same number), RPL_ERR_LIMIT (more than max_frames), RPL_ERR_NOMEM. */
int rpl_seq_scan_pattern(const rpl_pattern *p, const char *path, const rpl_limits *lim,
                         char ***paths, uint32_t *n, rpl_diag *diag);

/** The .obj files of directory dir (any case of the extension; names starting with '.' are
 * skipped), ordered by the last integer in each name. With more than one file, every name
 * must hold a number. Errors as rpl_seq_scan_pattern(). */
int rpl_seq_scan_dir(const char *dir, const rpl_limits *lim, char ***paths, uint32_t *n,
                     rpl_diag *diag);

#endif
