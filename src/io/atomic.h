/* Internal: outputs that appear whole or not at all. Data goes to a temporary file in the
 * target's own directory (".name.tmpXXXXXX", so the final rename stays within one file
 * system), which is flushed and fsync'd, and only then moved into place. Without force the
 * move is a hard link, which fails if someone created the target meanwhile, instead of a
 * rename that would silently replace it. */
#ifndef RPL_IO_ATOMIC_H
#define RPL_IO_ATOMIC_H

#include <signal.h>
#include <stdio.h>

#include <ripple/common.h>

typedef struct rpl_tmpfile {
    char *final; /**< the target path */
    char *tmp;   /**< the temporary file, NULL when there is none */
    FILE *f;     /**< open for writing between rpl_tmp_open() and rpl_tmp_close() */
    void *reg;   /**< tmp's entry among the files removed on a fatal signal, or NULL */
} rpl_tmpfile;

/** RPL_ERR_EXISTS (naming the file) when final exists and !force; RPL_ERR_IO when its
 * directory does not exist or final is a directory. */
int rpl_tmp_check_target(const char *final, int force, rpl_diag *diag);

/** Creates the temporary file for final (t zeroed first) and opens t->f. */
int rpl_tmp_open(rpl_tmpfile *t, const char *final, rpl_diag *diag);

/** Flushes, fsyncs and closes t->f; the temporary file stays for rpl_tmp_commit(). A write
 * error anywhere before (sticky in the FILE) is reported here. */
int rpl_tmp_close(rpl_tmpfile *t, rpl_diag *diag);

/** Moves the closed temporary file to t->final (replacing it only when force). */
int rpl_tmp_commit(rpl_tmpfile *t, int force, rpl_diag *diag);

/** Closes and removes the temporary file if any and frees t's strings; zeroes t. */
void rpl_tmp_discard(rpl_tmpfile *t);

/* Fatal signals. A temporary file that a signal leaves behind is never renamed into place,
 * but it litters the target's directory; so every temporary file, from rpl_tmp_open() until
 * it is committed or discarded, is listed, and rpl_output_cleanup_on_signals() (public,
 * ripple/io.h; defined in atomic.c beside the list) installs a handler that removes the
 * listed files and then dies of the signal as it would have. The list is kept whether or
 * not the handler is installed.
 *
 * The steps that create or move a file and list or unlist it run with the fatal signals
 * held (blocked in the calling thread; one that arrives waits), so the handler never sees
 * a file that exists but is not listed, or one moved into place but still listed. A writer
 * holds them across its whole commit too (every frame of an OBJ sequence, or a cache with
 * its connectivity), so that a signal finds either all of the output in place or none. */

/** Blocks SIGHUP, SIGINT, SIGQUIT and SIGTERM in the calling thread; *saved receives the
 * mask to give back to rpl_tmp_signals_release(). Nests. */
void rpl_tmp_signals_hold(sigset_t *saved);

/** Restores the mask of the matching rpl_tmp_signals_hold(): a signal held meanwhile is
 * delivered now. */
void rpl_tmp_signals_release(const sigset_t *saved);

/** Flushes the directory holding path to disk so that renames into it survive a crash
 * (best effort, errors ignored). */
void rpl_sync_dir_of(const char *path);

#endif
