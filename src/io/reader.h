/* Internal: what the rest of the io module needs from a reader. */
#ifndef RPL_IO_READER_H
#define RPL_IO_READER_H

#include <ripple/io.h>

/** Moves the reader's mesh into *m (the reader keeps an empty one); for rpl_anim_load. */
void rpl_reader_take_mesh(rpl_reader *r, rpl_mesh *m);

/** The path r was opened with; valid until rpl_reader_close(). */
const char *rpl_reader_path(const rpl_reader *r);

/** Zero fields of in (or all of them when in is NULL) replaced by the defaults. */
void rpl_limits_resolve(const rpl_limits *in, rpl_limits *out);

#endif
