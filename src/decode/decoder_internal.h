/* Internal (not installed): a measurement hook of the decoder for bench/bench_symbols.c,
 * which compares the range coder with zstd on the codec's real symbols. */
#ifndef RPL_DECODE_DECODER_INTERNAL_H
#define RPL_DECODE_DECODER_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/decoder.h>

/** Called after each decoded frame with its n coded residuals (common/coefmodel.h) and the
 * size of its range-coder payload. */
typedef void (*rpl_symbol_sink)(void *user, uint32_t frame, int iframe, const int32_t *resid,
                                size_t n, uint32_t payload_bytes);

/** Installs fn once the HIER chunk has been read (stage INDX or later); allocates the
 * residual buffer. RPL_OK, RPL_ERR_INVALID_ARG (too early, twice), RPL_ERR_NOMEM. */
int rpl_decoder_set_symbol_sink(rpl_decoder *d, rpl_symbol_sink fn, void *user);

#endif
