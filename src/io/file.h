/* Internal: paths, whole-file reads, directory listings and overflow-safe size arithmetic
 * shared by the readers and writers. */
#ifndef RPL_IO_FILE_H
#define RPL_IO_FILE_H

#include <stdint.h>
#include <stdio.h>

#include <ripple/common.h>

/** *out = a * b; returns nonzero (and leaves *out alone) when that overflows size_t. */
static inline int rpl_mul_overflow(size_t a, size_t b, size_t *out)
{
    if (a && b > SIZE_MAX / a)
        return 1;
    *out = a * b;
    return 0;
}

/** What a path names. */
enum { RPL_PATH_NONE = 0, RPL_PATH_FILE = 1, RPL_PATH_DIR = 2, RPL_PATH_OTHER = 3 };

/** The kind of path (following symlinks); RPL_PATH_NONE keeps errno from stat(). */
int rpl_path_kind(const char *path);

/** dir + "/" + name (just name when dir is "" or "."), malloc'd; NULL when out of memory. */
char *rpl_path_join(const char *dir, const char *name);

/** The directory part of path ("." when it has none), malloc'd; NULL when out of memory. */
char *rpl_path_dirname(const char *path);

/** The file-name part of path (a pointer into it). */
const char *rpl_path_basename(const char *path);

/** Nonzero when the file name of path ends in ext (".obj"), ignoring ASCII case. */
int rpl_path_has_ext(const char *path, const char *ext);

/** A malloc'd copy of s; NULL when out of memory. */
char *rpl_strdup(const char *s);

/** Reads the whole regular file path into *buf (grown as needed, *cap bytes; a NUL follows
 * the *len bytes read, so text parsers may rely on it). Errors: RPL_ERR_IO (naming path and
 * strerror), RPL_ERR_NOMEM. An empty file is not an error here (*len = 0). */
int rpl_file_read_all(const char *path, char **buf, size_t *cap, size_t *len, rpl_diag *diag);

/** Opens path for binary reading and gets its size; a non-regular file is RPL_ERR_IO. */
int rpl_file_open_read(const char *path, FILE **f, uint64_t *size, rpl_diag *diag);

/** The entries of directory dir except "." and "..": *names is a malloc'd array of malloc'd
 * strings (free with rpl_free_names). RPL_ERR_IO or RPL_ERR_NOMEM on failure. */
int rpl_list_dir(const char *dir, char ***names, size_t *n, rpl_diag *diag);

/** Frees n strings and their array; NULL is ignored. */
void rpl_free_names(char **names, size_t n);

/** Copies at most 40 characters of s[0..n) into out (>= 48 bytes) for an error message,
 * showing non-printable bytes as '?', so a binary or huge token cannot garble the message. */
void rpl_quote_token(char *out, const char *s, size_t n);

#endif
