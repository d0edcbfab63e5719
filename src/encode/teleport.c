/* Vertex teleportation (teleport.h). */
#include "encode/teleport.h"

int rpl_adapt_teleport(rpl_pass *p, uint32_t max)
{
    (void)p;
    (void)max;
    return RPL_OK;
}
