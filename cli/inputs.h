/* The files a command reads, so that none of its outputs replaces one of them: an output is
 * refused (RPL_ERR_INVALID_ARG: exit 2) when it is the same file as an input (same device and
 * inode: the same path, a hard link or a symbolic link), whether it is the -o path, a frame of
 * an OBJ sequence, the connectivity OBJ written beside a cache or a plot. Commands check
 * their outputs once the inputs are open, before the work: an output is moved into place by
 * rename(), which would replace an input without a word even with the input still open.
 * On the public API (ripple/io.h: rpl_reader_files(), rpl_writer_targets()): ripple-edit
 * uses it too. */
#ifndef RPL_CLI_INPUTS_H
#define RPL_CLI_INPUTS_H

#include <stddef.h>
#include <sys/types.h>

#include <ripple/io.h>

typedef struct cli_input {
    dev_t dev;
    ino_t ino;
    char *name; /* as the command named it, for messages */
} cli_input;

typedef struct cli_inputs {
    cli_input *v; /* sorted by (dev, ino) once cli_inputs_check() has run */
    size_t n, cap;
    int sorted;
} cli_inputs;

/** Adds path when it names an existing file (anything else is skipped: it cannot be
 * replaced by an output file). RPL_OK or RPL_ERR_NOMEM. */
int cli_inputs_add(cli_inputs *in, const char *path);

/** Adds every file reader r reads: its cache, its connectivity OBJ, the files of an OBJ
 * sequence. */
int cli_inputs_add_reader(cli_inputs *in, const rpl_reader *r);

/** RPL_OK when no file an animation output at path would write (rpl_writer_targets(): opts
 * says the format, the frame count and the connectivity beside a cache) is an input; else
 * RPL_ERR_INVALID_ARG with d naming both (or the writer's error for a bad path). */
int cli_inputs_check_anim(cli_inputs *in, const char *path, const rpl_write_opts *opts,
                          rpl_diag *d);

/** The same for one output file (a stream, a CSV, a plot). */
int cli_inputs_check(cli_inputs *in, const char *path, rpl_diag *d);

/** Opens the reader of the animation at path (options ro) and checks that none of the
 * files it reads is one of outputs (n single-file outputs; NULL entries are skipped) before
 * anything else is done: *r (NULL on failure) is then the caller's to read and close.
 * Errors as rpl_reader_open(), or RPL_ERR_INVALID_ARG from the check, with d filled. */
int cli_open_checked(rpl_reader **r, const char *path, const rpl_read_opts *ro,
                     const char *const *outputs, size_t n, rpl_diag *d);

/** cli_open_checked(), then the whole animation into a (rpl_anim_load()). */
int cli_load_checked(rpl_anim *a, const char *path, const rpl_read_opts *ro,
                     const char *const *outputs, size_t n, rpl_diag *d);

void cli_inputs_free(cli_inputs *in);

#endif
