/* The coarse mesh of a level-of-detail decode; see level_mesh.h. */
#include "level_mesh.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

static int by_u64(const void *a, const void *b)
{
    const uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

void level_mesh_free(level_mesh *m)
{
    free(m->order);
    free(m->ids);
    free(m->sids);
    free(m->tris);
    free(m->xyz);
    memset(m, 0, sizeof *m);
}

int level_mesh_set(level_mesh *m, const rpl_level_info *li, const uint32_t *vertex_ids,
                   int input_order)
{
    memset(m, 0, sizeof *m);
    const uint32_t n = li->vertices;
    m->level = li->level;
    m->generation = li->generation;
    m->nverts = n;
    m->ntris = li->triangles;
    m->order = malloc(sizeof(uint32_t) * (n ? n : 1));
    m->ids = malloc(sizeof(uint32_t) * (n ? n : 1));
    m->sids = malloc(sizeof(uint32_t) * (n ? n : 1));
    m->tris = malloc(sizeof(uint32_t) * 3 * ((size_t)li->triangles ? li->triangles : 1));
    m->xyz = malloc(sizeof(float) * 3 * (n ? n : 1));
    uint32_t *inv = malloc(sizeof(uint32_t) * (n ? n : 1));
    uint64_t *key = vertex_ids && input_order ? malloc(sizeof(uint64_t) * (n ? n : 1)) : NULL;
    if (!m->order || !m->ids || !m->sids || !m->tris || !m->xyz || !inv || (vertex_ids && input_order && !key)) {
        free(inv);
        free(key);
        level_mesh_free(m);
        return RPL_ERR_NOMEM;
    }
    /* stream id of the level's vertex i: vids[i] (level 0: i) */
    for (uint32_t i = 0; i < n; i++)
        m->order[i] = i;
    if (key) { /* the input's order: sort by input id (unique: ids are a permutation) */
        for (uint32_t i = 0; i < n; i++)
            key[i] = (uint64_t)vertex_ids[li->vids ? li->vids[i] : i] << 32 | i;
        qsort(key, n, sizeof *key, by_u64);
        for (uint32_t j = 0; j < n; j++)
            m->order[j] = (uint32_t)key[j];
    }
    for (uint32_t j = 0; j < n; j++) {
        const uint32_t i = m->order[j], s = li->vids ? li->vids[i] : i;
        m->ids[j] = vertex_ids ? vertex_ids[s] : s;
        m->sids[j] = s;
        inv[i] = j;
    }
    for (size_t k = 0; k < 3 * (size_t)li->triangles; k++)
        m->tris[k] = inv[li->tris[k]]; /* the decoder's indices are < n (checked there) */
    free(inv);
    free(key);
    return RPL_OK;
}

int level_mesh_same(const level_mesh *a, const level_mesh *b)
{
    return a->nverts == b->nverts && a->ntris == b->ntris &&
           !memcmp(a->ids, b->ids, sizeof(uint32_t) * a->nverts) &&
           !memcmp(a->tris, b->tris, sizeof(uint32_t) * 3 * (size_t)a->ntris);
}

const float *level_mesh_frame(level_mesh *m, const float *xyz)
{
    for (uint32_t j = 0; j < m->nverts; j++)
        memcpy(m->xyz + 3 * (size_t)j, xyz + 3 * (size_t)m->order[j], 3 * sizeof(float));
    return m->xyz;
}

const float *level_mesh_pick(level_mesh *m, const float *xyz, int by_input)
{
    const uint32_t *at = by_input ? m->ids : m->sids;
    for (uint32_t j = 0; j < m->nverts; j++)
        memcpy(m->xyz + 3 * (size_t)j, xyz + 3 * (size_t)at[j], 3 * sizeof(float));
    return m->xyz;
}

char *level_mesh_ids_text(const uint32_t *ids, uint32_t n, const char *header, size_t *len)
{
    const size_t hl = strlen(header);
    const size_t cap = hl + 3 + 11 * (size_t)n + 1; /* "# " header "\n", 10 digits + '\n' each */
    char *t = malloc(cap);
    if (!t)
        return NULL;
    size_t k = (size_t)snprintf(t, cap, "# %s\n", header);
    for (uint32_t j = 0; j < n; j++)
        k += (size_t)snprintf(t + k, cap - k, "%u\n", ids[j]);
    *len = k;
    return t;
}
