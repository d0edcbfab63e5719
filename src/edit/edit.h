/* Internal (editing): an edit set and its application to one frame (paper §4). The public
 * API (ripple/edit.h) holds it as the opaque rpl_edit_set and the semantics enum.
 *
 * Edits are filters on the detail vectors of the editing-mode pyramid (common/pyramid.h):
 * applying an edit set to frame g with pyramid P analyses g's geometry with P (a detail for
 * every vertex of every level, each in its canonical local frame F^c: the frame of the
 * unedited geometry), filters the details, and synthesises, applying constraints level by
 * level during the synthesis. The filters:
 * - band gains (§4.4): the details of level k (0 = finest) are scaled by gain_n[k] (normal
 *   component) and gain_t[k] (the two tangential ones); a band edit with temporal weight t
 *   applies 1 + t (gain - 1); several band edits multiply;
 * - replicator groups (§4.1, drag, brush, emboss): displacements e_v stored per finest
 *   vertex v in the canonical frame F0_v of the finest mesh (the frame rpl_frames_compute
 *   gives M_0 itself, which every hierarchy shares), with a level k. On frame g with the
 *   hierarchy of P, each vertex u of level k that represents some v gets
 *       a_u = (sum over the v below u of t F0_v(g) e_v) / |W_u|
 *   (W_u: every finest vertex below u, t the edit's temporal weight), added to u's detail
 *   as (F^c_u)^T a_u (the coarsest level holds positions: a_u is added as is). Replicators
 *   therefore move with the finest surface, and the added details turn with the edited
 *   coarse surface during synthesis.
 *   Semantics (§4.1): RPL_EDIT_CUMULATIVE adds every group's effect; RPL_EDIT_AVERAGING
 *   (default) pools the groups authored on the same frame at the same level into one set:
 *   where several carry a replicator for the same vertex, that vertex's replicator is
 *   (sum of t_i e_i) / (number of those groups with t_i != 0), so nearby edits that meet at
 *   one coarse vertex average instead of add (a group of weight 0 on a frame is absent).
 * - constraints (§4.3): finest vertex v, coarsest affected level k, target p (fixed or per
 *   frame), hard or soft with weight w. After each level j <= k is synthesised, u = r^j(v)
 *   is moved to (1 - w t) x_u + w t (p + x^g_u - x^g_v) where x^g are frame g's unedited
 *   positions: a coarse vertex moves by the constrained vertex's displacement p - x^g_v,
 *   and on level 0, u = v lands on p (hard, t = 1: exactly). Constraints meeting at one
 *   vertex average their weights and (weighted) targets.
 *
 * Ownership: an edit set owns everything in it (rpl_edit_set_free()). It is immutable while
 * applied and may be shared by threads that each have their own rpl_edit_engine.
 */
#ifndef RPL_EDIT_EDIT_H
#define RPL_EDIT_EDIT_H

#include <stdint.h>

#include <ripple/edit.h>

#include "edit/keys.h"

typedef struct rpl_edit_band {
    uint32_t nlevels;  /**< gains given for levels 0 .. nlevels-1; later levels keep 1 */
    double *gain_n;    /**< nlevels: normal component */
    double *gain_t;    /**< nlevels: tangential components */
    rpl_edit_keys keys;
} rpl_edit_band;

typedef struct rpl_edit_group {
    uint32_t level;    /**< the level the replicators act on (clamped to a pyramid's top) */
    uint32_t frame;    /**< authoring frame (averaging semantics pool by (frame, level)) */
    uint32_t nrep;
    uint32_t *vert;    /**< nrep finest vertices, strictly increasing */
    double *e;         /**< 3 * nrep: e_v in F0_v coordinates (normal, tangent, bitangent) */
    rpl_edit_keys keys;
} rpl_edit_group;

typedef struct rpl_edit_constraint {
    uint32_t vertex;   /**< finest vertex */
    uint32_t level;    /**< coarsest affected level (clamped to a pyramid's top) */
    double weight;     /**< in [0, 1]; a hard constraint has 1 */
    double target[3];  /**< used when ntraj == 0 */
    uint32_t ntraj;    /**< > 0: a target per frame (frames past the end keep the last) */
    double *traj;      /**< 3 * ntraj */
    rpl_edit_keys keys;
} rpl_edit_constraint;

struct rpl_edit_set {
    rpl_edit_semantics semantics;
    uint32_t nbands, ngroups, ncons;
    rpl_edit_band *bands;
    rpl_edit_group *groups;
    rpl_edit_constraint *cons;
};

/** Empty set, averaging semantics. */
void rpl_edit_set_init(rpl_edit_set *s);

/** Frees everything s owns; zeroes it (then empty again). NULL is ignored. */
void rpl_edit_set_free(rpl_edit_set *s);

/** Appends a copy of *b (its arrays and keys are copied). RPL_OK or RPL_ERR_NOMEM (s
 * unchanged). The add functions never take ownership of their arguments. */
int rpl_edit_set_add_band(rpl_edit_set *s, const rpl_edit_band *b);
int rpl_edit_set_add_group(rpl_edit_set *s, const rpl_edit_group *g);
int rpl_edit_set_add_constraint(rpl_edit_set *s, const rpl_edit_constraint *c);

/** Frees the arrays of one element (what the add functions copied); zeroes it. */
void rpl_edit_band_free(rpl_edit_band *b);
void rpl_edit_group_free(rpl_edit_group *g);
void rpl_edit_constraint_free(rpl_edit_constraint *c);

#endif
