/* Internal: what the CLI needs from the writers beyond include/ripple/io.h. */
#ifndef RPL_IO_WRITER_H
#define RPL_IO_WRITER_H

#include <ripple/io.h>

/** Calls fn(user, name) for every file rpl_writer_open(path, opts) would create and commit:
 * the PC2 / MDD cache and opts->mesh_path, or each frame file of an OBJ output (opts->nframes
 * of them, named as the writer names them). Stops at, and returns, fn's first negative
 * return; RPL_ERR_INVALID_ARG / RPL_ERR_NOMEM as rpl_writer_open() for a bad path. Does not
 * touch the files. */
int rpl_writer_targets(const char *path, const rpl_write_opts *opts,
                       int (*fn)(void *user, const char *path), void *user, rpl_diag *diag);

#endif
