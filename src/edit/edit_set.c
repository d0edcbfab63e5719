/* Edit sets: construction and ownership; see edit.h. */
#include "edit/edit.h"

#include <stdlib.h>
#include <string.h>

void rpl_edit_set_init(rpl_edit_set *s)
{
    memset(s, 0, sizeof *s);
    s->semantics = RPL_EDIT_AVERAGING;
}

void rpl_edit_band_free(rpl_edit_band *b)
{
    free(b->gain_n);
    free(b->gain_t);
    rpl_edit_keys_free(&b->keys);
    memset(b, 0, sizeof *b);
}

void rpl_edit_group_free(rpl_edit_group *g)
{
    free(g->vert);
    free(g->e);
    rpl_edit_keys_free(&g->keys);
    memset(g, 0, sizeof *g);
}

void rpl_edit_constraint_free(rpl_edit_constraint *c)
{
    free(c->traj);
    rpl_edit_keys_free(&c->keys);
    memset(c, 0, sizeof *c);
}

void rpl_edit_set_free(rpl_edit_set *s)
{
    if (!s)
        return;
    for (uint32_t i = 0; i < s->nbands; i++)
        rpl_edit_band_free(&s->bands[i]);
    for (uint32_t i = 0; i < s->ngroups; i++)
        rpl_edit_group_free(&s->groups[i]);
    for (uint32_t i = 0; i < s->ncons; i++)
        rpl_edit_constraint_free(&s->cons[i]);
    free(s->bands);
    free(s->groups);
    free(s->cons);
    rpl_edit_set_init(s);
}

/* A malloc'd copy of n elements of size sz (NULL for n == 0 is fine: *out = NULL). */
static int dup(void **out, const void *src, size_t n, size_t sz)
{
    *out = NULL;
    if (n == 0)
        return RPL_OK;
    *out = malloc(n * sz);
    if (!*out)
        return RPL_ERR_NOMEM;
    memcpy(*out, src, n * sz);
    return RPL_OK;
}

/* Grows *arr (of *n elements of size sz) by one slot; RPL_OK or RPL_ERR_NOMEM. */
static int grow(void **arr, uint32_t n, size_t sz)
{
    void *p = realloc(*arr, (n + 1) * sz);
    if (!p)
        return RPL_ERR_NOMEM;
    *arr = p;
    return RPL_OK;
}

int rpl_edit_set_add_band(rpl_edit_set *s, const rpl_edit_band *b)
{
    rpl_edit_band c;
    memset(&c, 0, sizeof c);
    c.nlevels = b->nlevels;
    void *gn = NULL, *gt = NULL;
    if (dup(&gn, b->gain_n, b->nlevels, sizeof(double)) ||
        dup(&gt, b->gain_t, b->nlevels, sizeof(double)) ||
        rpl_edit_keys_copy(&c.keys, &b->keys) ||
        grow((void **)&s->bands, s->nbands, sizeof c)) {
        free(gn);
        free(gt);
        rpl_edit_keys_free(&c.keys);
        return RPL_ERR_NOMEM;
    }
    c.gain_n = gn;
    c.gain_t = gt;
    s->bands[s->nbands++] = c;
    return RPL_OK;
}

int rpl_edit_set_add_group(rpl_edit_set *s, const rpl_edit_group *g)
{
    rpl_edit_group c = *g;
    void *v = NULL, *e = NULL;
    memset(&c.keys, 0, sizeof c.keys);
    if (dup(&v, g->vert, g->nrep, sizeof(uint32_t)) ||
        dup(&e, g->e, 3 * (size_t)g->nrep, sizeof(double)) ||
        rpl_edit_keys_copy(&c.keys, &g->keys) ||
        grow((void **)&s->groups, s->ngroups, sizeof c)) {
        free(v);
        free(e);
        rpl_edit_keys_free(&c.keys);
        return RPL_ERR_NOMEM;
    }
    c.vert = v;
    c.e = e;
    s->groups[s->ngroups++] = c;
    return RPL_OK;
}

int rpl_edit_set_add_constraint(rpl_edit_set *s, const rpl_edit_constraint *k)
{
    rpl_edit_constraint c = *k;
    void *t = NULL;
    memset(&c.keys, 0, sizeof c.keys);
    if (dup(&t, k->traj, 3 * (size_t)k->ntraj, sizeof(double)) ||
        rpl_edit_keys_copy(&c.keys, &k->keys) ||
        grow((void **)&s->cons, s->ncons, sizeof c)) {
        free(t);
        rpl_edit_keys_free(&c.keys);
        return RPL_ERR_NOMEM;
    }
    c.traj = t;
    s->cons[s->ncons++] = c;
    return RPL_OK;
}
