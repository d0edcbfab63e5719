/* Internal (editing): temporal scaling functions (paper §4): every edit carries a weight per
 * frame, piecewise linear between keys (frame, weight) and constant outside them; no keys
 * means the constant 1. */
#ifndef RPL_EDIT_KEYS_H
#define RPL_EDIT_KEYS_H

#include <stdint.h>

#include <ripple/common.h>

/** Keys sorted by strictly increasing frame. Owns its arrays (rpl_edit_keys_free()). */
typedef struct rpl_edit_keys {
    uint32_t nkeys;  /**< 0: the weight is 1 on every frame */
    double *frame;   /**< nkeys frame numbers, strictly increasing */
    double *weight;  /**< nkeys weights (finite, any sign: negative reverses an edit) */
} rpl_edit_keys;

/** The weight at frame f: the first key's weight before it, the last one's after it, linear
 * interpolation between neighbours. Pure; thread-safe. */
double rpl_edit_keys_eval(const rpl_edit_keys *k, uint32_t f);

/** Frees k's arrays and zeroes it; NULL is ignored. */
void rpl_edit_keys_free(rpl_edit_keys *k);

/** Deep copy (dst zeroed first): RPL_OK or RPL_ERR_NOMEM (dst then empty). */
int rpl_edit_keys_copy(rpl_edit_keys *dst, const rpl_edit_keys *src);

/** Keys from n (frame, weight) pairs (k zeroed first): RPL_OK, RPL_ERR_INVALID_ARG (a value
 * not finite, frames negative or not strictly increasing: diag says "keys[i]: ..."),
 * RPL_ERR_NOMEM (k then empty). */
int rpl_edit_keys_from_pairs(rpl_edit_keys *k, const double *pairs, uint32_t n, rpl_diag *diag);

#endif
