/* Shared by the fuzz targets: an always-on check (abort, not assert: NDEBUG builds must still
 * catch a broken invariant) and the tight limits every target parses with. */
#ifndef RPL_FUZZ_FUZZ_H
#define RPL_FUZZ_FUZZ_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

#define FUZZ_CHECK(cond)                                                                       \
    do {                                                                                       \
        if (!(cond)) {                                                                         \
            fprintf(stderr, "%s:%d: FUZZ_CHECK(%s) failed\n", __FILE__, __LINE__, #cond);      \
            abort();                                                                           \
        }                                                                                      \
    } while (0)

static inline rpl_limits fuzz_limits(void)
{
    rpl_limits l;
    l.max_vertices = 1u << 16;
    l.max_triangles = 1u << 16;
    l.max_frames = 1u << 16;
    return l;
}

/* A failed parse must say what failed, starting with the file name. */
static inline void fuzz_check_diag(const rpl_diag *d, int st, const char *name)
{
    FUZZ_CHECK(st < 0);
    FUZZ_CHECK(d->code == st);
    FUZZ_CHECK(memchr(d->message, '\0', sizeof d->message) != NULL);
    FUZZ_CHECK(!strncmp(d->message, name, strlen(name)));
}

/* An exact-size copy, so that any read past the end of the input is caught by ASan. */
static inline uint8_t *fuzz_copy(const uint8_t *data, size_t size)
{
    uint8_t *b = malloc(size ? size : 1);
    FUZZ_CHECK(b != NULL);
    if (size)
        memcpy(b, data, size);
    return b;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#endif
