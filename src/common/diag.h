/* Internal: filling rpl_diag and returning errors in one step. */
#ifndef RPL_COMMON_DIAG_H
#define RPL_COMMON_DIAG_H

#include <ripple/common.h>

#if defined(__GNUC__)
#define RPL_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define RPL_PRINTF(a, b)
#endif

/** Where an error happened; -1 for "not applicable". */
typedef struct rpl_place {
    int64_t line, column, byte, frame, vertex;
} rpl_place;

#define RPL_NOWHERE ((rpl_place){-1, -1, -1, -1, -1})

/** Fills d (if not NULL) with code, place and the formatted message, and returns code, so
 * that `return rpl_fail(d, RPL_ERR_FORMAT, at, "%s:%lld: ...", ...);` reads naturally.
 * The message should start with the file name and name the place itself; the place fields
 * are there for programs. */
int rpl_fail(rpl_diag *d, int code, rpl_place at, const char *fmt, ...) RPL_PRINTF(4, 5);

/** Propagate a negative status. */
#define RPL_TRY(expr)                                                                          \
    do {                                                                                       \
        int rpl_try_status_ = (expr);                                                          \
        if (rpl_try_status_ < 0)                                                               \
            return rpl_try_status_;                                                            \
    } while (0)

#endif
