/* Peak heap of a stretch of code, for the decoder-memory figure of bench_peers.
 *
 * How: the bench executable is linked with `-Wl,--wrap=malloc,--wrap=calloc,
 * --wrap=realloc,--wrap=free` (GNU ld / lld), so every call to those functions from objects
 * linked into it — ripple's static library included — goes through heap.c, which adds and
 * subtracts malloc_usable_size() of each block while counting is on. Shared libraries
 * (libc itself, zstd, Draco) are not wrapped: the figure is ripple's own heap, which is
 * what the decoder's Memory contract (decoder.h) is about. Allocator overhead beyond the
 * usable size and the caller's own output buffer are not included.
 *
 * Single-threaded use only (the counters are plain globals). */
#ifndef BENCH_HEAP_H
#define BENCH_HEAP_H

#include <stddef.h>

/** 1 when the executable was linked with the wraps (heap.c compiled with BP_HAVE_HEAP). */
int bp_heap_available(void);
/** Starts counting from zero. */
void bp_heap_start(void);
/** Stops counting; returns the peak of live bytes allocated since bp_heap_start(). */
size_t bp_heap_stop(void);

#endif
