/* Internal: which format a path names. */
#ifndef RPL_IO_FORMAT_H
#define RPL_IO_FORMAT_H

#include <ripple/io.h>

/** RPL_FORMAT_OBJ / PC2 / MDD from the extension of path (any case), else RPL_FORMAT_AUTO. */
rpl_format rpl_format_from_ext(const char *path);

/** Resolves the format of an input (reading) or output (writing) path: a directory or a
 * pattern with one integer conversion is an OBJ sequence, else the extension decides (an
 * existing file is never taken for a pattern). Errors: RPL_ERR_IO (an input that does not
 * exist, with strerror), RPL_ERR_INVALID_ARG (unknown extension, malformed pattern). */
int rpl_format_resolve(const char *path, int for_write, rpl_format *out, rpl_diag *diag);

#endif
