/* Internal: which format a path names. */
#ifndef RPL_IO_FORMAT_H
#define RPL_IO_FORMAT_H

#include <ripple/io.h>

/** RPL_FORMAT_OBJ / PC2 / MDD from the extension of path (any case), else RPL_FORMAT_AUTO. */
rpl_format rpl_format_from_ext(const char *path);

/* rpl_format_resolve() is public (ripple/io.h). */

#endif
