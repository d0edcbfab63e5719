/* The counting allocator of alloc_count.h. */
#include "alloc_count.h"

#include <malloc.h>
#include <stddef.h>

static uint64_t n_calls, n_over, fail_at;
static int64_t live, peak, cap;
static int counting;

#if ALLOC_COUNT
extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void __libc_free(void *);

/* Whether this allocation, of n more bytes than the block it replaces, is refused. */
static int refuse(size_t n)
{
    if (!counting)
        return 0;
    n_calls++;
    if (fail_at && n_calls == fail_at)
        return 1;
    if (cap && (n > (size_t)INT64_MAX || live + (int64_t)n > cap)) {
        n_over++;
        return 1;
    }
    return 0;
}

static void *counted(void *p, int64_t old)
{
    if (p && counting) {
        live += (int64_t)malloc_usable_size(p) - old;
        if (live > peak)
            peak = live;
    }
    return p;
}

void *malloc(size_t n)
{
    return refuse(n) ? NULL : counted(__libc_malloc(n), 0);
}

void *calloc(size_t a, size_t b)
{
    return refuse(b && a > SIZE_MAX / b ? SIZE_MAX : a * b) ? NULL
                                                            : counted(__libc_calloc(a, b), 0);
}

void *realloc(void *q, size_t n)
{
    int64_t old = q && counting ? (int64_t)malloc_usable_size(q) : 0;
    if (refuse(n > (size_t)old ? n - (size_t)old : 0))
        return NULL;
    return counted(__libc_realloc(q, n), old);
}

void free(void *p)
{
    if (p && counting)
        live -= (int64_t)malloc_usable_size(p);
    __libc_free(p);
}
#endif

void alloc_count_start(uint64_t fail, int64_t limit)
{
    n_calls = n_over = 0;
    live = peak = 0;
    fail_at = fail;
    cap = limit;
    counting = ALLOC_COUNT;
}

void alloc_count_stop(void)
{
    counting = 0;
    fail_at = 0;
    cap = 0;
}

uint64_t alloc_count_calls(void) { return n_calls; }
int64_t alloc_count_live(void) { return live; }
int64_t alloc_count_peak(void) { return peak; }
uint64_t alloc_count_over(void) { return n_over; }
