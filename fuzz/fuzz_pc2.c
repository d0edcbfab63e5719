/* Fuzz target: PC2 header validation and frame decoding on raw bytes (no connectivity). */
#include "fuzz_cache.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_cache(data, size, RPL_FORMAT_PC2, "fuzz.pc2");
}
