/* Internal: the allocation context (rpl_mem) that every allocation of the decoder goes
 * through, and that the code the decoder shares with the encoder takes as an argument: the
 * caller's allocator (include/ripple/common.h: rpl_allocator), a count of the bytes held and
 * their peak, and a cap.
 *
 * A NULL context is the C library's heap, uncounted: malloc, calloc, realloc and free, the
 * same calls the shared code made before it took a context (the encoder, the editor and the
 * tools pass NULL). A block must be freed with the context it was allocated with: every
 * structure that allocates keeps the context it was built with (its `mem` field) for that.
 *
 * With a context, each block has a header of RPL_MEM_HEADER bytes in front of the pointer
 * handed out, holding the size asked of the allocator and the header's distance from the
 * block's start (aligned blocks): rpl_free() gives the allocator that size back and the count
 * drops by it. What the count holds is exactly what the allocator handed out (headers
 * included), so a cap on it (max_memory) is exact: an allocation that would take the count
 * past the cap is refused (NULL, as a failed allocation) and recorded in `refused`, so that
 * the caller can say RPL_ERR_LIMIT rather than RPL_ERR_NOMEM.
 *
 * zstd's contexts are made with a ZSTD_customMem over the same context (rpl_mem_zstd()), so
 * that zstd's allocations are counted and capped too.
 *
 * Threads: a context is used by one thread at a time (the object owning it). */
#ifndef RPL_COMMON_MEM_H
#define RPL_COMMON_MEM_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/common.h>

/** Bytes in front of every block of a context (a multiple of 16: blocks stay 16-aligned). */
#define RPL_MEM_HEADER 16u
/** The alignment of blocks that vector kernels read (a cache line). */
#define RPL_MEM_VECTOR_ALIGN 64u

typedef struct rpl_mem {
    rpl_allocator a;   /**< never with NULL functions: rpl_mem_init() fills in the C heap */
    uint64_t live;     /**< bytes the allocator has handed out and not got back */
    uint64_t peak;     /**< the largest live since rpl_mem_init() (or the caller's reset) */
    uint64_t cap;      /**< 0: none; else live never exceeds it */
    uint64_t count;    /**< allocations made (refused ones included) */
    uint64_t refused;  /**< the size of the first allocation the cap refused, 0: none */
} rpl_mem;

/** m counts from zero with allocator a (NULL or both functions NULL: the C heap) and cap.
 * RPL_OK, RPL_ERR_INVALID_ARG (one of a's functions NULL and not the other). */
int rpl_mem_init(rpl_mem *m, const rpl_allocator *a, uint64_t cap);

/** n bytes (n = 0 is an allocation too), 16-aligned; NULL when out of memory or over the cap. */
void *rpl_alloc(rpl_mem *m, size_t n);

/** count * size zeroed bytes; NULL also when the product overflows. */
void *rpl_calloc(rpl_mem *m, size_t count, size_t size);

/** n zeroed bytes aligned to align (a power of two, 16 .. RPL_MEM_VECTOR_ALIGN). With m NULL:
 * aligned_alloc, freed by free() (rpl_free(NULL, p)). */
void *rpl_calloc_aligned(rpl_mem *m, size_t n, size_t align);

/** p (NULL: a new block) resized to n bytes, its first min(old, n) bytes kept; NULL on
 * failure, p then unchanged. With a context the block moves (the allocator has no resize):
 * for a moment both are held. */
void *rpl_realloc(rpl_mem *m, void *p, size_t n);

/** Frees p (NULL is ignored), a block of m. */
void rpl_free(rpl_mem *m, void *p);

/** zstd's allocation functions over a context (opaque: the rpl_mem *, NULL for the C heap),
 * for a ZSTD_customMem {rpl_mem_zstd_alloc, rpl_mem_zstd_free, m}. */
void *rpl_mem_zstd_alloc(void *m, size_t n);
void rpl_mem_zstd_free(void *m, void *p);

/** What the count adds for an n-byte block of a context (its header included): the memory
 * model's unit (decode/memory.h). Aligned blocks (rpl_calloc_aligned) add align instead of
 * the header. */
static inline uint64_t rpl_mem_block(uint64_t n)
{
    return n + RPL_MEM_HEADER;
}

#endif
