/* ripple: what every part of the public API shares: the export macro, status codes,
 * diagnostics and limits.
 *
 * Conventions that hold for every public function unless its own comment says otherwise:
 * - It returns int: RPL_OK (0) on success, a negative RPL_ERR_* code on failure, and in
 *   places a positive value that reports progress (documented where it can happen).
 * - The negative codes below are pinned forever: a code is never renumbered or reused.
 * - No function keeps global mutable state; objects are independent, and one object must not
 *   be used from two threads at once. Functions that take only const arguments are
 *   thread-safe.
 * - A function that fails with a rpl_diag * argument fills it (when it is not NULL) with a
 *   message that names the file and the place (line, byte, frame, vertex) that failed.
 */
#ifndef RIPPLE_COMMON_H
#define RIPPLE_COMMON_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(RPL_BUILDING_LIBRARY) && defined(__GNUC__)
#define RPL_API __attribute__((visibility("default")))
#else
#define RPL_API
#endif

/** Status codes. 0 is success, negative values are errors (pinned), positive values are
 * progress reports of streaming calls. */
enum rpl_status {
    RPL_OK = 0,
    /** Positive: a streaming reader has no more frames. */
    RPL_END = 1,
    /** Positive: a streaming decoder needs more input before it can deliver anything. */
    RPL_NEED_INPUT = 2,

    RPL_ERR_INVALID_ARG = -1,  /**< API misuse: NULL where an object is needed, bad option */
    RPL_ERR_NOMEM = -2,        /**< an allocation failed */
    RPL_ERR_IO = -3,           /**< a file could not be opened, read, written or renamed */
    RPL_ERR_FORMAT = -4,       /**< malformed input: bad syntax, bad magic, bad header field */
    RPL_ERR_TRUNCATED = -5,    /**< input ends before the data its header announces */
    RPL_ERR_LIMIT = -6,        /**< a count exceeds a configured limit (rpl_limits) */
    RPL_ERR_MISMATCH = -7,     /**< inputs disagree: vertex counts, frame counts, connectivity */
    RPL_ERR_NONFINITE = -8,    /**< a coordinate is NaN or infinite */
    RPL_ERR_RANGE = -9,        /**< an index (vertex, texture coordinate) is out of range,
                                    or a rate-control target the input cannot reach */
    RPL_ERR_EXISTS = -10,      /**< the output exists and overwriting was not allowed */
    RPL_ERR_UNSUPPORTED = -11, /**< a valid input that uses something ripple does not support */
    RPL_ERR_EMPTY = -12,       /**< an empty file, or a directory / pattern with no frames */
};

/** The smallest (most negative) error code this version defines. */
#define RPL_ERR_LAST RPL_ERR_EMPTY

/** A static, human-readable name of a status code. Never returns NULL (an unknown code gives
 * "unknown error"). Thread-safe. */
RPL_API const char *rpl_strerror(int code);

/** The library version as "MAJOR.MINOR.PATCH"; a static string. Thread-safe. */
RPL_API const char *rpl_version_string(void);

/** Where an error happened and what it was. Filled by functions that take one; every field
 * the error has no value for is -1. The message is complete on its own ("file:line: ..."),
 * so a caller can print just it. */
typedef struct rpl_diag {
    int code;          /**< the status code the function returned */
    int64_t line;      /**< 1-based line of a text file, or -1 */
    int64_t column;    /**< 1-based column in that line, or -1 */
    int64_t byte;      /**< 0-based byte offset in a binary file, or -1 */
    int64_t frame;     /**< 0-based frame, or -1 */
    int64_t vertex;    /**< 0-based vertex, or -1 */
    char message[512]; /**< NUL-terminated message naming the file and the place */
} rpl_diag;

/** Resets every field of d to "no error" (code 0, places -1, empty message). NULL is ignored. */
RPL_API void rpl_diag_clear(rpl_diag *d);

/** Caps on counts taken from untrusted input. A reader checks every count against these and
 * against the size of the data actually present before it allocates anything from it. */
typedef struct rpl_limits {
    uint32_t max_vertices;  /**< default RPL_DEFAULT_MAX_VERTICES */
    uint32_t max_triangles; /**< default RPL_DEFAULT_MAX_TRIANGLES */
    uint32_t max_frames;    /**< default RPL_DEFAULT_MAX_FRAMES */
} rpl_limits;

#define RPL_DEFAULT_MAX_VERTICES (1u << 24)
#define RPL_DEFAULT_MAX_TRIANGLES (1u << 25)
#define RPL_DEFAULT_MAX_FRAMES (1u << 20)

/** Fills l with the defaults above. */
RPL_API void rpl_limits_default(rpl_limits *l);

/** A caller's heap (as zstd's ZSTD_customMem or libjxl's JxlMemoryManager): an object made
 * with one (rpl_decoder_params.allocator) takes every byte it allocates from it, its own
 * struct included, and gives every byte back to it by the time it is destroyed.
 * - alloc(user, size, align): a block of size bytes (size > 0) aligned to align, a power of
 *   two from 16 to 64 (ripple asks for 16, and 64 for the arrays its vector kernels read);
 *   NULL when it cannot: the call that needed it then fails with RPL_ERR_NOMEM, cleanly (what
 *   it had allocated is freed, the object stays usable as that call documents).
 * - free(user, p, size): gives back a block alloc returned (never NULL), with the size it was
 *   asked for (for allocators that want it: a pool, an arena with size classes).
 * - Calls come from whichever thread is using the object at that moment, one at a time per
 *   object; an allocator shared by objects that several threads use must be thread-safe.
 * - Both functions NULL (a zeroed struct): the C library's heap (malloc, aligned_alloc,
 *   free). One NULL and not the other is RPL_ERR_INVALID_ARG.
 * The functions and user must stay valid until the object is destroyed. */
typedef struct rpl_allocator {
    void *(*alloc)(void *user, size_t size, size_t align);
    void (*free)(void *user, void *p, size_t size);
    void *user;
} rpl_allocator;

#ifdef __cplusplus
}
#endif

#endif /* RIPPLE_COMMON_H */
