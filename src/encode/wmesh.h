/* Internal (encoder only): the editable mesh of one decimation level. Half-edge collapses
 * v -> u are applied to it in place: triangles holding both u and v die, v's other triangles
 * get u in v's corner, and the remaining structure is the level's mesh with v's cluster
 * merged into u's. Since the corners keep their triangle slots, the live triangles in slot
 * order are exactly "the level's triangles whose three vertices fall in three distinct
 * clusters, in order" (common/hierarchy.h): clusters only merge, and when two corners of a
 * triangle come to share a cluster that triangle holds both ends of the collapse that merged
 * them, so it dies then.
 *
 * Invariants (between calls): corner c = 3t + i belongs to vertex tri[c]; each live vertex's
 * corners form a doubly linked list from head[v] (NONE when it has none) through cnext /
 * cprev, holding exactly the corners of its live triangles; dead triangles are on no list.
 * deg[v] is v's number of distinct neighbours over live triangles, ntri[v] its number of
 * live triangles; on a manifold vertex deg == ntri means interior, deg == ntri + 1 boundary.
 * The order of a list depends only on the sequence of operations, never on addresses.
 */
#ifndef RPL_ENCODE_WMESH_H
#define RPL_ENCODE_WMESH_H

#include <stdint.h>

#define RPL_WMESH_NONE UINT32_MAX

typedef struct rpl_wmesh {
    uint32_t n, T;
    uint32_t *tri;      /**< 3T: current corner vertices, winding kept */
    uint8_t *dead;      /**< T: triangle removed */
    uint32_t *head;     /**< n: first corner of each vertex, or RPL_WMESH_NONE */
    uint32_t *cnext, *cprev; /**< 3T: corner lists */
    uint32_t *deg, *ntri;    /**< n: valence and triangle count over live triangles */
    uint32_t *mark;     /**< n: scratch for rpl_wmesh_collapse */
    uint32_t token;
} rpl_wmesh;

/** Builds w (zeroed first) from a level's triangles (3*ntris indices < nverts, none
 * degenerate by index). 0, or -1 when out of memory (w then holds nothing). */
int rpl_wmesh_init(rpl_wmesh *w, const uint32_t *tris, uint32_t ntris, uint32_t nverts);

/** Frees w's arrays and zeroes it. */
void rpl_wmesh_free(rpl_wmesh *w);

/** The other two corners of corner c in winding order: its triangle is (tri[c], *a, *b). */
static inline void rpl_wmesh_others(const rpl_wmesh *w, uint32_t c, uint32_t *a, uint32_t *b)
{
    uint32_t base = c - c % 3;
    *a = w->tri[base + (c + 1) % 3];
    *b = w->tri[base + (c + 2) % 3];
}

/** Applies the half-edge collapse v -> u (u, v adjacent). The caller has checked that it
 * keeps the mesh manifold (link condition). Updates deg and ntri of u and of the vertices
 * opposite the edge; v is left with no corners. */
void rpl_wmesh_collapse(rpl_wmesh *w, uint32_t v, uint32_t u);

#endif
