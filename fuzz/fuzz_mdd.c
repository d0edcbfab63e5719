/* Fuzz target: MDD header, time table and frame decoding on raw bytes (no connectivity). */
#include "fuzz_cache.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_cache(data, size, RPL_FORMAT_MDD, "fuzz.mdd");
}
