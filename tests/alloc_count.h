/* A counting allocator for the tests: a program that links alloc_count.c has its malloc,
 * calloc, realloc and free replaced (the executable's definitions win over the C library's
 * for every caller, zstd included) by wrappers that, while counting, count the calls and the
 * live bytes (malloc_usable_size) and can refuse allocations: the N-th one, or any that would
 * take the live bytes over a cap. Not thread-safe: count from one thread. Under a sanitizer
 * that owns malloc (ASan, MSan) the replacement is impossible: ALLOC_COUNT is 0 there and
 * the functions below do nothing (the counters stay 0). */
#ifndef RPL_TESTS_ALLOC_COUNT_H
#define RPL_TESTS_ALLOC_COUNT_H

#include <stdint.h>

#if defined(__SANITIZE_ADDRESS__)
#define ALLOC_COUNT 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define ALLOC_COUNT 0
#endif
#endif
#ifndef ALLOC_COUNT
#define ALLOC_COUNT 1
#endif

/** Starts counting from zero: fail_at 0 never refuses by number, else the fail_at-th
 * allocation (from 1) returns NULL; cap 0 is no cap, else an allocation that would take the
 * live bytes above cap returns NULL (and is counted in alloc_count_over()). Every block
 * allocated while counting must be freed while counting. */
void alloc_count_start(uint64_t fail_at, int64_t cap);

/** Stops counting and refusing; the counters keep their values. */
void alloc_count_stop(void);

/** Allocation calls, live bytes, the most live bytes, and the refusals by the cap, since
 * alloc_count_start(). */
uint64_t alloc_count_calls(void);
int64_t alloc_count_live(void);
int64_t alloc_count_peak(void);
uint64_t alloc_count_over(void);

#endif
