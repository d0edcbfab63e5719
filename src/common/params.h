/* Internal: the layout stamps of the public params structs (include/ripple/encoder.h and
 * decoder.h, "the rule": start from the defaults; new fields take reserved space, each a new
 * revision) and the checks both sides make of them. The encoder's table of bounds is public
 * (rpl_encoder_param_bounds(), params.c). */
#ifndef RPL_COMMON_PARAMS_H
#define RPL_COMMON_PARAMS_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/common.h>

/** Nonzero when layout is a stamp of the same struct as own (its high 16 bits) of a revision
 * this library can fill: 1 .. own's revision (older programs' structs have the same size:
 * their fields are a prefix of ours, the rest was reserved for them). */
int rpl_params_layout_known(uint32_t layout, uint32_t own);

/** Checks a params struct's stamp and reserved space: RPL_OK, or RPL_ERR_INVALID_ARG with diag
 * (may be NULL) naming the struct `what` ("rpl_encoder_params"), its defaults function
 * `defaults` and why (not a stamp of it, a newer revision, reserved[i] not zero). */
int rpl_params_check_layout(const char *what, const char *defaults, uint32_t layout,
                            uint32_t own, const uint64_t *reserved, size_t nreserved,
                            rpl_diag *diag);

/** rpl_params_check_layout() of params struct *p (its layout and reserved members). */
#define RPL_PARAMS_CHECK_LAYOUT(what, defaults, p, own, diag)                                    \
    rpl_params_check_layout((what), (defaults), (p)->layout, (own), (p)->reserved,             \
                            sizeof (p)->reserved / sizeof (p)->reserved[0], (diag))

#endif
