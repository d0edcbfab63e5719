/* The allocation context (mem.h). */
#include "common/mem.h"

#include <stdalign.h>
#include <stdlib.h>
#include <string.h>

/* The header in front of a context's block: what rpl_free() needs to give it back. */
typedef struct header {
    uint64_t size;   /* bytes asked of the allocator */
    uint64_t offset; /* from the block's start to the pointer handed out */
} header;

_Static_assert(sizeof(header) == RPL_MEM_HEADER, "RPL_MEM_HEADER");

/* The C heap behind a context without an allocator of its own. */
static void *heap_alloc(void *user, size_t size, size_t align)
{
    (void)user;
    if (align <= alignof(max_align_t))
        return malloc(size);
    return aligned_alloc(align, (size + align - 1) / align * align);
}

static void heap_free(void *user, void *p, size_t size)
{
    (void)user;
    (void)size;
    free(p);
}

int rpl_mem_init(rpl_mem *m, const rpl_allocator *a, uint64_t cap)
{
    memset(m, 0, sizeof *m);
    if (a && !a->alloc != !a->free)
        return RPL_ERR_INVALID_ARG;
    if (a && a->alloc)
        m->a = *a;
    else
        m->a = (rpl_allocator){heap_alloc, heap_free, NULL};
    m->cap = cap;
    return RPL_OK;
}

/* A block of n bytes aligned to align (>= RPL_MEM_HEADER, a power of two) from m. */
static void *block(rpl_mem *m, size_t n, size_t align)
{
    m->count++;
    if (n > SIZE_MAX - align)
        return NULL;
    const uint64_t total = (uint64_t)n + align;
    if (m->cap && (total > m->cap || m->live > m->cap - total)) {
        if (!m->refused)
            m->refused = total;
        return NULL;
    }
    char *b = m->a.alloc(m->a.user, (size_t)total, align);
    if (!b)
        return NULL;
    char *p = b + align;
    header h = {total, align};
    memcpy(p - sizeof h, &h, sizeof h);
    m->live += total;
    if (m->live > m->peak)
        m->peak = m->live;
    return p;
}

void *rpl_alloc(rpl_mem *m, size_t n)
{
    return m ? block(m, n, RPL_MEM_HEADER) : malloc(n);
}

void *rpl_calloc(rpl_mem *m, size_t count, size_t size)
{
    if (!m)
        return calloc(count, size);
    if (size && count > SIZE_MAX / size)
        return NULL;
    void *p = block(m, count * size, RPL_MEM_HEADER);
    if (p)
        memset(p, 0, count * size);
    return p;
}

void *rpl_calloc_aligned(rpl_mem *m, size_t n, size_t align)
{
    void *p;
    if (m)
        p = block(m, n, align);
    else
        p = n <= SIZE_MAX - align ? aligned_alloc(align, (n + align - 1) / align * align) : NULL;
    if (p)
        memset(p, 0, n);
    return p;
}

void *rpl_realloc(rpl_mem *m, void *p, size_t n)
{
    if (!m)
        return realloc(p, n);
    if (!p)
        return rpl_alloc(m, n);
    header h;
    memcpy(&h, (char *)p - sizeof h, sizeof h);
    const uint64_t old = h.size - h.offset;
    void *q = block(m, n, RPL_MEM_HEADER);
    if (!q)
        return NULL;
    memcpy(q, p, (size_t)(old < n ? old : n));
    rpl_free(m, p);
    return q;
}

void rpl_free(rpl_mem *m, void *p)
{
    if (!p)
        return;
    if (!m) {
        free(p);
        return;
    }
    header h;
    memcpy(&h, (char *)p - sizeof h, sizeof h);
    m->live -= h.size;
    m->a.free(m->a.user, (char *)p - h.offset, (size_t)h.size);
}

void *rpl_mem_zstd_alloc(void *m, size_t n)
{
    return rpl_alloc(m, n);
}

void rpl_mem_zstd_free(void *m, void *p)
{
    rpl_free(m, p);
}
