/* rpl_mesh ownership. */
#include <stdlib.h>
#include <string.h>

#include <ripple/mesh.h>

void rpl_mesh_free(rpl_mesh *m)
{
    if (!m)
        return;
    free(m->tris);
    free(m->uvs);
    free(m->tri_uvs);
    free(m->poly_start);
    memset(m, 0, sizeof *m);
}
