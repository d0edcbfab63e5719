#include "heap.h"

#ifdef BP_HAVE_HEAP
#include <malloc.h>
#include <stdlib.h>

void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t m);
void *__real_realloc(void *p, size_t n);
void __real_free(void *p);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t n, size_t m);
void *__wrap_realloc(void *p, size_t n);
void __wrap_free(void *p);

static int counting;
static long long live, peak;

static void add(long long d)
{
    live += d;
    if (live > peak)
        peak = live;
}

void *__wrap_malloc(size_t n)
{
    void *p = __real_malloc(n);
    if (counting && p)
        add((long long)malloc_usable_size(p));
    return p;
}

void *__wrap_calloc(size_t n, size_t m)
{
    void *p = __real_calloc(n, m);
    if (counting && p)
        add((long long)malloc_usable_size(p));
    return p;
}

void *__wrap_realloc(void *p, size_t n)
{
    long long before = counting && p ? (long long)malloc_usable_size(p) : 0;
    void *q = __real_realloc(p, n);
    if (counting && (q || n == 0))
        add((q ? (long long)malloc_usable_size(q) : 0) - before);
    return q;
}

void __wrap_free(void *p)
{
    if (counting && p)
        add(-(long long)malloc_usable_size(p));
    __real_free(p);
}

int bp_heap_available(void)
{
    return 1;
}

void bp_heap_start(void)
{
    live = peak = 0;
    counting = 1;
}

size_t bp_heap_stop(void)
{
    counting = 0;
    return peak > 0 ? (size_t)peak : 0;
}
#else
int bp_heap_available(void)
{
    return 0;
}

void bp_heap_start(void)
{
}

size_t bp_heap_stop(void)
{
    return 0;
}
#endif
