/* Internal (encoder only): vertex teleportation (Kircher & Garland 2006 §3.5), the
 * adapter's escape from local minima: two adjacent clusters of a level merge and one
 * cluster elsewhere splits in two, so the level keeps its size. See teleport.c. */
#ifndef RPL_ENCODE_TELEPORT_H
#define RPL_ENCODE_TELEPORT_H

#include "encode/adapt_internal.h"

/** Up to max teleports on the pass's level, each applied only when the total error drops
 * and validity holds; counts them in p->st. RPL_OK or RPL_ERR_NOMEM. */
int rpl_adapt_teleport(rpl_pass *p, uint32_t max);

#endif
