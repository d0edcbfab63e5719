/* Internal: what the rest of the io module needs from a reader. */
#ifndef RPL_IO_READER_H
#define RPL_IO_READER_H

#include <ripple/io.h>

/** Moves the reader's mesh into *m (the reader keeps an empty one); for rpl_anim_load. */
void rpl_reader_take_mesh(rpl_reader *r, rpl_mesh *m);

/** Calls fn(user, path) for every file r reads: a PC2 / MDD cache, the connectivity OBJ, each
 * OBJ file of a sequence (in frame order). Stops at, and returns, fn's first negative
 * return; RPL_OK otherwise. */
int rpl_reader_files(const rpl_reader *r, int (*fn)(void *user, const char *path), void *user);

/** The path r was opened with; valid until rpl_reader_close(). */
const char *rpl_reader_path(const rpl_reader *r);

/** rpl_anim_load() on an open reader: reads its remaining frames into a (zeroed first) and
 * moves its mesh there; the caller still closes r. */
int rpl_anim_read(rpl_anim *a, rpl_reader *r, rpl_diag *diag);

/** Zero fields of in (or all of them when in is NULL) replaced by the defaults. */
void rpl_limits_resolve(const rpl_limits *in, rpl_limits *out);

#endif
