/* Test support: scratch directories, files, the shared data folder. Include after the
 * cmocka prerequisites (stdarg.h, stddef.h, stdint.h, setjmp.h) and cmocka.h. */
#ifndef RPL_TESTS_SUPPORT_H
#define RPL_TESTS_SUPPORT_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/common.h>

struct rpl_decoder_params;
struct rpl_anim;

/** Writes a to dir/name (its format by the extension) and, with with_mesh, its connectivity
 * and first frame to the .obj of the same base name beside it. 0, or -1 when a write fails. */
int test_save_anim(const char *dir, const struct rpl_anim *a, const char *name, int with_mesh);

/** A fresh, empty scratch directory for this test program and name
 * ($RPL_TEST_TMP/<name>, or /tmp/ripple-test-<pid>/<name>); the path is malloc'd. */
char *test_scratch_dir(const char *name);

/** dir + "/" + name, malloc'd. */
char *test_join(const char *dir, const char *name);

/** Writes len bytes to path (replacing it); returns 0 or -1. */
int test_write_file(const char *path, const void *data, size_t len);

/** Writes a NUL-terminated string to path; returns 0 or -1. */
int test_write_text(const char *path, const char *text);

/** Reads a whole file (malloc'd, NUL-terminated beyond len); NULL on failure. */
void *test_read_file(const char *path, size_t *len);

/** The ../shared/data folder ($RPL_SHARED_DATA) when it exists, else NULL. */
const char *test_shared_data(void);

/** One sequence of the shared data folder: <root>/<name>/anim.pc2 exists. */
typedef struct test_seq {
    char name[256];
    char dir[4096];  /* <root>/<name> */
    char pc2[4200];  /* <dir>/anim.pc2 */
} test_seq;

/** The sequences of test_shared_data(), sorted by name (a stable order, so that logs compare
 * across runs): a malloc'd array of *n, NULL with *n = 0 without the folder or any sequence. */
test_seq *test_list_sequences(int *n);

/** Nonzero when the n triangles of a and of b are the same multiset, each triangle taken from
 * any of its corners (the winding kept): what a stream that let the triangle order go
 * decodes to. */
int test_same_triangles(const uint32_t *a, const uint32_t *b, uint32_t n);

/** Nonzero when the diag's message contains needle. */
int test_diag_has(const rpl_diag *d, const char *needle);

/** Removes a directory tree (best effort). */
void test_remove_tree(const char *path);

/** Nonzero when dir/name exists. */
int test_exists(const char *dir, const char *name);

/** Fails the current cmocka test unless dir/a and dir/b both exist with the same bytes. */
void test_assert_same_files(const char *dir, const char *a, const char *b);

/** The number after the first "key": in json (a --json report); fails the current cmocka test
 * when there is none. */
double test_json_number(const char *json, const char *key);

/** Decodes the whole stream data[0..size) with the streaming decoder (params p, NULL:
 * defaults), pushed in one piece: up to max_frames frames of nverts vertices into out (out
 * NULL: every frame decoded and dropped, nverts and max_frames unused), the frame count in
 * *nframes (may be NULL). Returns RPL_OK when every frame, the END chunk and nothing after it
 * were read and rpl_decoder_finish() agreed, else the decoder's error (its message in msg,
 * msg_size bytes, when msg is not NULL): the verdict ripple's commands must follow. Fails the
 * current cmocka test on more frames than max_frames. */
int test_decode_all(const void *data, size_t size, const struct rpl_decoder_params *p,
                    uint32_t nverts, float *out, uint32_t max_frames, uint32_t *nframes,
                    char *msg, size_t msg_size);

/** What one run of the built ripple binary printed (each NUL-terminated, cut to fit). */
typedef struct test_output {
    char out[1 << 16], err[1 << 16];
} test_output;

/** Runs `$RPL_RIPPLE ARGS` (ARGS: a shell fragment formatted from fmt) in folder dir with
 * stdin from /dev/null, fills *o with its stdout and stderr (through the scratch files
 * dir/stdout.txt, dir/stderr.txt) and returns its exit code. Fails the current cmocka test
 * when $RPL_RIPPLE is unset or the program did not exit normally. With log_failure set, a
 * nonzero exit also prints the arguments, the code and each stderr line as TAP comments. */
int test_run_ripple(const char *dir, test_output *o, int log_failure, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

#endif
