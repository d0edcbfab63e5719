/* Internal (not installed): read-only hooks into the decoder: the symbols of every frame
 * (bench/bench_symbols.c compares the range coder with zstd on them) and the hierarchy each
 * frame was coded on (`ripple edit` of a .rpl edits with every block's hierarchy), and how
 * it decoded its windows. None changes what the decoder decodes. */
#ifndef RPL_DECODE_DECODER_INTERNAL_H
#define RPL_DECODE_DECODER_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/decoder.h>

#include "common/hierarchy.h"

/** Called after each decoded frame with its n coded residuals (common/coefmodel.h) and the
 * size of its range-coder payload. */
typedef void (*rpl_symbol_sink)(void *user, uint32_t frame, int iframe, const int32_t *resid,
                                size_t n, uint32_t payload_bytes);

/** Installs fn once the HIER chunk has been read (stage INDX or later); allocates the
 * residual buffer. RPL_OK, RPL_ERR_INVALID_ARG (too early, twice), RPL_ERR_NOMEM. */
int rpl_decoder_set_symbol_sink(rpl_decoder *d, rpl_symbol_sink fn, void *user);

/** The hierarchy the last frame the decoder decoded (the one waiting to be read after a push
 * returned, else the last one read or skipped after a seek) was coded on:
 * the HIER chunk's, or its block's own (RPL_BLCK_OWN, RPL_BLCK_SEAMLESS), in *h, and the
 * first frame of that frame's block in *first_frame (may be NULL). *h is the decoder's (not
 * a copy): valid until the next rpl_decoder_push(), rpl_decoder_seek() or destroy, since a
 * BLCK chunk read by a push may replace it; copy it (rpl_hierarchy_serialize()) to keep it.
 * Consecutive blocks on the HIER hierarchy give the same pointer; two own blocks may give
 * the same pointer to different hierarchies (compare first_frame, or the contents).
 * After a seek, ask only once a frame has been decoded again (before, the answer is the
 * block that was current before the seek). Thread safety: as the decoder's.
 * RPL_OK; RPL_ERR_INVALID_ARG (NULL d or h, or no frame decoded yet); the sticky error. */
int rpl_decoder_frame_hierarchy(const rpl_decoder *d, const rpl_hierarchy **h,
                                uint32_t *first_frame);

/** How many window chunks (codec v4) the decoder has decoded ahead, a slice per frame
 * handed out while the window before them played, and at once, as their chunk was read
 * with no frame waiting (the first window of each block, or when the caller pushes only
 * once the decoder asks for input). Counted since create or reset; tests read them. */
void rpl_decoder_window_counts(const rpl_decoder *d, uint32_t *ahead, uint32_t *at_once);

/** Of the windows decoded ahead, those read across a block start (the next random-access
 * block's first window, decoded while the block before it played); *iframes (may be NULL):
 * the I-frames decoded before their block started (the block's start only re-analysed
 * them). Counted since create or reset. */
uint32_t rpl_decoder_windows_crossed(const rpl_decoder *d, uint32_t *iframes);

/** Of the windows decoded ahead, those rpl_decoder_prepare() decoded whole (the others a
 * slice per frame, or at once as a frame was handed out). Counted since create or reset;
 * tests read it. */
uint32_t rpl_decoder_windows_prepared(const rpl_decoder *d);

#endif
