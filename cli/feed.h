/* The read side of the CLI's decode loops (ripple decode, ripple edit): a .rpl file fed to a
 * rpl_decoder chunk by chunk. */
#ifndef RPL_CLI_FEED_H
#define RPL_CLI_FEED_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <ripple/decoder.h>

/** One step of feeding dec from f: refills *ib from f into buf (cap bytes) when it is used
 * up, then pushes it. Call it when rpl_decoder_decode_frame() wants input.
 * @return RPL_OK: the decoder took input (decode again); RPL_END: f ended and
 *         rpl_decoder_finish() found the stream complete; a negative code: RPL_ERR_IO (a read
 *         error), else the decoder's (sticky) error, with *stream_error set to 1 so that
 *         rpl_decoder_error_message() describes it. *stream_error is left alone otherwise.
 * Does not allocate; single-threaded like the decoder it feeds. */
int cli_feed(rpl_decoder *dec, FILE *f, uint8_t *buf, size_t cap, rpl_in_buffer *ib,
             int *stream_error);

#endif
