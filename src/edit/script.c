/* JSON edit scripts with jansson; see script.h and docs/editing.md. */
#include "edit/script.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <ripple/io.h>

#include "edit/author.h"
#include "edit/editor.h"

typedef struct ctx {
    const char *name;   /* the script, for messages */
    char dir[1024];     /* its folder ("" for the current one) */
    rpl_edit_engine *ed;
    const rpl_mesh *mesh;
    rpl_edit_set *s;
    rpl_diag *d;
    size_t index;       /* current edit */
    const char *type;   /* its type, NULL before it is known */
    rpl_diag sub;       /* what a called editor / loader function said (see sub()) */
} ctx;

/* "NAME: edits[I] (TYPE): message" into the diag; returns code. */
static int fail(ctx *c, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static int fail(ctx *c, int code, const char *fmt, ...)
{
    if (!c->d)
        return code;
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (c->index == SIZE_MAX)
        snprintf(c->d->message, sizeof c->d->message, "%s: %s", c->name, msg);
    else if (c->type)
        snprintf(c->d->message, sizeof c->d->message, "%s: edits[%zu] (%s): %s", c->name,
                 c->index, c->type, msg);
    else
        snprintf(c->d->message, sizeof c->d->message, "%s: edits[%zu]: %s", c->name, c->index,
                 msg);
    c->d->code = code;
    return code;
}

/* c->sub, cleared: the diag to hand one called function, whose message fail() then wraps. */
static rpl_diag *sub(ctx *c)
{
    rpl_diag_clear(&c->sub);
    return &c->sub;
}

/* fail() with the message of the function just called with sub(c). */
static int failed(ctx *c, int code)
{
    return fail(c, code, "%s", c->sub.message);
}

/* An authoring function's failure (edit/author.h), after the member checks: what remains is
 * a semantic error of the script (RPL_ERR_FORMAT), except running out of memory. */
static int author_failed(ctx *c, int code)
{
    return failed(c, code == RPL_ERR_NOMEM || code == RPL_ERR_IO ? code : RPL_ERR_FORMAT);
}

/* Every member of o is in allowed (NULL-terminated) or "comment". */
static int check_members(ctx *c, json_t *o, const char *const *allowed)
{
    const char *key;
    json_t *v;
    json_object_foreach(o, key, v) {
        int ok = !strcmp(key, "comment");
        for (size_t i = 0; allowed[i] && !ok; i++)
            ok = !strcmp(key, allowed[i]);
        if (!ok)
            return fail(c, RPL_ERR_FORMAT, "unknown member '%s'", key);
    }
    return RPL_OK;
}

/* A non-negative integer member < limit; absent: def, or an error when required. */
static int get_u32(ctx *c, json_t *o, const char *key, int required, uint32_t def,
                   uint64_t limit, uint32_t *out)
{
    json_t *v = json_object_get(o, key);
    if (!v) {
        if (required)
            return fail(c, RPL_ERR_FORMAT, "missing '%s'", key);
        *out = def;
        return RPL_OK;
    }
    if (!json_is_integer(v) || json_integer_value(v) < 0)
        return fail(c, RPL_ERR_FORMAT, "'%s' must be a non-negative integer", key);
    json_int_t x = json_integer_value(v);
    if ((uint64_t)x >= limit)
        return fail(c, RPL_ERR_FORMAT, "'%s' %lld out of range 0..%llu", key, (long long)x,
                    (unsigned long long)(limit - 1));
    *out = (uint32_t)x;
    return RPL_OK;
}

static int num_of(json_t *v, double *out)
{
    if (!json_is_number(v))
        return -1;
    *out = json_number_value(v);
    return isfinite(*out) ? 0 : -1;
}

static int get_num(ctx *c, json_t *o, const char *key, int required, double def, double *out)
{
    json_t *v = json_object_get(o, key);
    if (!v) {
        if (required)
            return fail(c, RPL_ERR_FORMAT, "missing '%s'", key);
        *out = def;
        return RPL_OK;
    }
    if (num_of(v, out))
        return fail(c, RPL_ERR_FORMAT, "'%s' must be a number", key);
    return RPL_OK;
}

/* An array of n numbers. */
static int get_vec(ctx *c, json_t *o, const char *key, size_t n, double *out)
{
    json_t *v = json_object_get(o, key);
    if (!json_is_array(v) || json_array_size(v) != n)
        return fail(c, RPL_ERR_FORMAT, "'%s' must be an array of %zu numbers", key, n);
    for (size_t i = 0; i < n; i++)
        if (num_of(json_array_get(v, i), out + i))
            return fail(c, RPL_ERR_FORMAT, "'%s'[%zu] must be a number", key, i);
    return RPL_OK;
}

/* A file name member resolved against the script's folder; it must exist. */
static int get_path(ctx *c, json_t *o, const char *key, char *out, size_t cap)
{
    json_t *v = json_object_get(o, key);
    if (!json_is_string(v) || json_string_length(v) == 0)
        return fail(c, RPL_ERR_FORMAT, "'%s' must be a file name", key);
    const char *rel = json_string_value(v);
    int n = rel[0] == '/' || !c->dir[0] ? snprintf(out, cap, "%s", rel)
                                        : snprintf(out, cap, "%s/%s", c->dir, rel);
    if (n < 0 || (size_t)n >= cap)
        return fail(c, RPL_ERR_FORMAT, "'%s': file name too long", key);
    /* a regular file: a folder or a pattern would be read as an OBJ sequence, a FIFO could
     * block */
    struct stat sb;
    if (stat(out, &sb) != 0)
        return fail(c, RPL_ERR_IO, "%s '%s': %s", key, out, strerror(errno));
    if (!S_ISREG(sb.st_mode))
        return fail(c, RPL_ERR_IO, "%s '%s': not a regular file", key, out);
    return RPL_OK;
}

/* The edit's keys as (frame, weight) pairs in k->pairs (malloc'd, NULL without keys). */
typedef struct keys_in {
    double *pairs;
    uint32_t n;
} keys_in;

static int get_keys(ctx *c, json_t *o, keys_in *k)
{
    memset(k, 0, sizeof *k);
    json_t *v = json_object_get(o, "keys");
    if (!v)
        return RPL_OK;
    if (!json_is_array(v) || json_array_size(v) == 0 || json_array_size(v) > UINT32_MAX)
        return fail(c, RPL_ERR_FORMAT, "'keys' must be a non-empty array of [frame, weight]");
    size_t n = json_array_size(v);
    k->pairs = malloc(sizeof(double) * 2 * n);
    if (!k->pairs)
        return RPL_ERR_NOMEM;
    for (size_t i = 0; i < n; i++) {
        json_t *p = json_array_get(v, i);
        if (!json_is_array(p) || json_array_size(p) != 2 ||
            num_of(json_array_get(p, 0), &k->pairs[2 * i]) ||
            num_of(json_array_get(p, 1), &k->pairs[2 * i + 1])) {
            free(k->pairs);
            k->pairs = NULL;
            return fail(c, RPL_ERR_FORMAT, "keys[%zu] must be [frame, weight]", i);
        }
    }
    k->n = (uint32_t)n;
    rpl_edit_keys check; /* frames >= 0, increasing: the authoring functions' own rule */
    int st = rpl_edit_keys_from_pairs(&check, k->pairs, k->n, sub(c));
    rpl_edit_keys_free(&check);
    if (st < 0) {
        free(k->pairs);
        memset(k, 0, sizeof *k);
        return author_failed(c, st);
    }
    return RPL_OK;
}

/* The frame member (default 0) and the top level of its pyramid. */
static int get_frame(ctx *c, json_t *o, uint32_t *f, uint32_t *top)
{
    int st = get_u32(c, o, "frame", 0, 0, c->ed->nframes, f);
    if (st < 0)
        return st;
    st = rpl_edit_engine_top_level(c->ed, *f, top, sub(c));
    if (st < 0)
        return fail(c, st, "frame %u: %s", *f, c->sub.message);
    return RPL_OK;
}

static int gains_of(ctx *c, json_t *o, const char *key, uint32_t top, double **g, uint32_t *n)
{
    json_t *v = json_object_get(o, key);
    *g = NULL;
    if (!v)
        return RPL_OK;
    if (!json_is_array(v) || json_array_size(v) == 0)
        return fail(c, RPL_ERR_FORMAT, "'%s' must be a non-empty array of numbers", key);
    size_t m = json_array_size(v);
    if (m > top)
        return fail(c, RPL_ERR_FORMAT, "'%s' has %zu gains: level %zu out of range (detail "
                    "levels 0..%u)", key, m, m - 1, top ? top - 1 : 0);
    *g = malloc(sizeof(double) * m);
    if (!*g)
        return RPL_ERR_NOMEM;
    for (size_t i = 0; i < m; i++)
        if (num_of(json_array_get(v, i), *g + i)) {
            free(*g);
            *g = NULL;
            return fail(c, RPL_ERR_FORMAT, "'%s'[%zu] must be a number", key, i);
        }
    if (m > *n)
        *n = (uint32_t)m;
    return RPL_OK;
}

static int parse_band(ctx *c, json_t *o)
{
    static const char *const allowed[] = {"type", "gains", "normal_gains", "tangent_gains",
                                          "keys", NULL};
    int st = check_members(c, o, allowed);
    if (st < 0)
        return st;
    uint32_t top, f0 = 0;
    st = rpl_edit_engine_top_level(c->ed, f0, &top, sub(c));
    if (st < 0)
        return failed(c, st);
    double *g = NULL, *gn = NULL, *gt = NULL, *bn = NULL, *bt = NULL;
    uint32_t n = 0;
    keys_in keys = {NULL, 0};
    if ((st = gains_of(c, o, "gains", top, &g, &n)) < 0 ||
        (st = gains_of(c, o, "normal_gains", top, &gn, &n)) < 0 ||
        (st = gains_of(c, o, "tangent_gains", top, &gt, &n)) < 0)
        goto done;
    if (!g && !gn && !gt) {
        st = fail(c, RPL_ERR_FORMAT, "needs 'gains' (or 'normal_gains' / 'tangent_gains')");
        goto done;
    }
    bn = malloc(sizeof(double) * n);
    bt = malloc(sizeof(double) * n);
    if (!bn || !bt) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    const uint32_t ng = g ? (uint32_t)json_array_size(json_object_get(o, "gains")) : 0;
    const uint32_t nn = gn ? (uint32_t)json_array_size(json_object_get(o, "normal_gains")) : 0;
    const uint32_t nt = gt ? (uint32_t)json_array_size(json_object_get(o, "tangent_gains")) : 0;
    for (uint32_t k = 0; k < n; k++) {
        double base = k < ng ? g[k] : 1.0;
        bn[k] = k < nn ? gn[k] : base;
        bt[k] = k < nt ? gt[k] : base;
    }
    if ((st = get_keys(c, o, &keys)) < 0)
        goto done;
    const rpl_band_edit b = {n, bn, bt, keys.pairs, keys.n};
    if ((st = rpl_edit_author_band(c->ed, c->s, &b, sub(c))) < 0)
        st = author_failed(c, st);
done:
    free(g);
    free(gn);
    free(gt);
    free(bn);
    free(bt);
    free(keys.pairs);
    return st;
}

static int parse_drag(ctx *c, json_t *o)
{
    static const char *const allowed[] = {"type", "vertex", "level", "frame", "offset", "keys",
                                          NULL};
    int st = check_members(c, o, allowed);
    uint32_t top;
    rpl_drag_edit x;
    memset(&x, 0, sizeof x);
    keys_in keys;
    if (st < 0 || (st = get_frame(c, o, &x.frame, &top)) < 0 ||
        (st = get_u32(c, o, "vertex", 1, 0, c->ed->nverts, &x.vertex)) < 0 ||
        (st = get_u32(c, o, "level", 1, 0, (uint64_t)top + 1, &x.level)) < 0 ||
        (st = get_vec(c, o, "offset", 3, x.offset)) < 0 || (st = get_keys(c, o, &keys)) < 0)
        return st;
    x.keys = keys.pairs;
    x.nkeys = keys.n;
    if ((st = rpl_edit_author_drag(c->ed, c->s, &x, sub(c))) < 0)
        st = author_failed(c, st);
    free(keys.pairs);
    return st;
}

/* The area of a brush or emboss: "uv" [u0, v0, u1, v1], else "vertex" + "radius". */
static int get_area(ctx *c, json_t *o, rpl_edit_area *a)
{
    memset(a, 0, sizeof *a);
    int st;
    if (json_object_get(o, "uv")) {
        if (json_object_get(o, "vertex") || json_object_get(o, "radius"))
            return fail(c, RPL_ERR_FORMAT, "give either 'uv' or 'vertex' and 'radius'");
        a->use_uv = 1;
        return get_vec(c, o, "uv", 4, a->uv);
    }
    if ((st = get_u32(c, o, "vertex", 1, 0, c->ed->nverts, &a->vertex)) < 0 ||
        (st = get_num(c, o, "radius", 1, 0, &a->radius)) < 0)
        return st;
    if (!(a->radius > 0))
        return fail(c, RPL_ERR_FORMAT, "'radius' must be positive");
    return RPL_OK;
}

static int get_image(ctx *c, json_t *o, rpl_edit_image *im)
{
    char path[1100];
    int st = get_path(c, o, "image", path, sizeof path);
    if (st < 0)
        return st;
    st = rpl_edit_image_load_png(im, path, sub(c));
    if (st < 0)
        return failed(c, st);
    return RPL_OK;
}

static int parse_brush(ctx *c, json_t *o)
{
    static const char *const allowed[] = {"type", "vertex", "radius", "uv", "level", "frame",
                                          "amount", "offset", "falloff", "image", "keys", NULL};
    int st = check_members(c, o, allowed);
    uint32_t top;
    rpl_brush_edit x;
    memset(&x, 0, sizeof x);
    if (st < 0 || (st = get_frame(c, o, &x.frame, &top)) < 0 ||
        (st = get_u32(c, o, "level", 0, 0, (uint64_t)top + 1, &x.level)) < 0)
        return st;
    x.along_normal = json_object_get(o, "amount") != NULL;
    if (x.along_normal == (json_object_get(o, "offset") != NULL))
        return fail(c, RPL_ERR_FORMAT, "give exactly one of 'amount' (along the normal) and "
                    "'offset' [x, y, z]");
    if ((x.along_normal && (st = get_num(c, o, "amount", 1, 0, &x.amount)) < 0) ||
        (!x.along_normal && (st = get_vec(c, o, "offset", 3, x.offset)) < 0))
        return st;
    x.falloff = RPL_FALLOFF_SMOOTH;
    json_t *fv = json_object_get(o, "falloff");
    if (fv) {
        const char *s = json_string_value(fv);
        if (s && !strcmp(s, "smooth"))
            x.falloff = RPL_FALLOFF_SMOOTH;
        else if (s && !strcmp(s, "linear"))
            x.falloff = RPL_FALLOFF_LINEAR;
        else if (s && !strcmp(s, "constant"))
            x.falloff = RPL_FALLOFF_CONSTANT;
        else
            return fail(c, RPL_ERR_FORMAT, "'falloff' must be \"smooth\", \"linear\" or "
                        "\"constant\"");
    }
    rpl_edit_image im;
    memset(&im, 0, sizeof im);
    if (json_object_get(o, "image") && (st = get_image(c, o, &im)) < 0)
        return st;
    keys_in keys = {NULL, 0};
    if ((st = get_area(c, o, &x.area)) >= 0 && (st = get_keys(c, o, &keys)) >= 0) {
        x.image = im.pix ? &im : NULL;
        x.keys = keys.pairs;
        x.nkeys = keys.n;
        if ((st = rpl_edit_author_brush(c->ed, c->mesh, c->s, &x, sub(c))) < 0)
            st = author_failed(c, st);
    }
    free(keys.pairs);
    rpl_edit_image_free(&im);
    return st;
}

static int parse_emboss(ctx *c, json_t *o)
{
    static const char *const allowed[] = {"type", "vertex", "radius", "uv", "level", "frame",
                                          "depth", "image", "keys", NULL};
    int st = check_members(c, o, allowed);
    uint32_t top;
    rpl_emboss_edit x;
    memset(&x, 0, sizeof x);
    if (st < 0 || (st = get_frame(c, o, &x.frame, &top)) < 0 ||
        (st = get_u32(c, o, "level", 0, top, (uint64_t)top + 1, &x.level)) < 0 ||
        (st = get_num(c, o, "depth", 1, 0, &x.depth)) < 0)
        return st;
    if (!json_object_get(o, "image"))
        return fail(c, RPL_ERR_FORMAT, "missing 'image' (a grayscale PNG height image)");
    rpl_edit_image im;
    if ((st = get_image(c, o, &im)) < 0)
        return st;
    keys_in keys = {NULL, 0};
    if ((st = get_area(c, o, &x.area)) >= 0 && (st = get_keys(c, o, &keys)) >= 0) {
        x.image = &im;
        x.keys = keys.pairs;
        x.nkeys = keys.n;
        if ((st = rpl_edit_author_emboss(c->ed, c->mesh, c->s, &x, sub(c))) < 0)
            st = author_failed(c, st);
    }
    free(keys.pairs);
    rpl_edit_image_free(&im);
    return st;
}

/* A trajectory: a text file of "x y z" lines (.txt, .xyz), else an animation whose vertex
 * trajectory_vertex is followed. */
static int load_trajectory(ctx *c, json_t *o, rpl_edit_constraint *k)
{
    char path[1100];
    int st = get_path(c, o, "trajectory", path, sizeof path);
    if (st < 0)
        return st;
    size_t n = strlen(path);
    const int text = (n > 4 && !strcmp(path + n - 4, ".txt")) ||
                     (n > 4 && !strcmp(path + n - 4, ".xyz"));
    if (text) {
        FILE *f = fopen(path, "r");
        if (!f)
            return fail(c, RPL_ERR_IO, "trajectory '%s': %s", path, strerror(errno));
        char line[512];
        size_t cap = 0;
        long lineno = 0;
        while (fgets(line, sizeof line, f)) {
            lineno++;
            char *p = line;
            while (*p == ' ' || *p == '\t')
                p++;
            if (*p == '#' || *p == '\n' || *p == '\r' || !*p)
                continue;
            double x[3];
            char *end = p;
            for (int i = 0; i < 3; i++) {
                x[i] = strtod(end, &end);
                if (!isfinite(x[i])) {
                    fclose(f);
                    return fail(c, RPL_ERR_FORMAT, "trajectory %s:%ld: not finite", path, lineno);
                }
            }
            while (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n')
                end++;
            if (*end || end == p) {
                fclose(f);
                return fail(c, RPL_ERR_FORMAT, "trajectory %s:%ld: expected 'x y z'", path,
                            lineno);
            }
            if (k->ntraj == cap) {
                cap = cap ? 2 * cap : 64;
                double *t = realloc(k->traj, sizeof(double) * 3 * cap);
                if (!t) {
                    fclose(f);
                    return RPL_ERR_NOMEM;
                }
                k->traj = t;
            }
            memcpy(k->traj + 3 * (size_t)k->ntraj++, x, sizeof x);
        }
        fclose(f);
        if (k->ntraj == 0)
            return fail(c, RPL_ERR_FORMAT, "trajectory %s: no points", path);
        return RPL_OK;
    }
    rpl_anim a;
    st = rpl_anim_load(&a, path, NULL, sub(c));
    if (st < 0)
        return fail(c, st, "trajectory: %s", c->sub.message);
    uint32_t tv;
    st = get_u32(c, o, "trajectory_vertex", 0, 0, a.mesh.nverts, &tv);
    if (st >= 0) {
        k->traj = malloc(sizeof(double) * 3 * a.nframes);
        if (!k->traj)
            st = RPL_ERR_NOMEM;
    }
    if (st >= 0) {
        for (uint32_t fr = 0; fr < a.nframes; fr++)
            for (int i = 0; i < 3; i++)
                k->traj[3 * (size_t)fr + i] = a.frames[3 * ((size_t)a.mesh.nverts * fr + tv) + i];
        k->ntraj = a.nframes;
    }
    rpl_anim_free(&a);
    return st;
}

static int parse_constraint(ctx *c, json_t *o)
{
    static const char *const allowed[] = {"type", "vertex", "level", "target", "trajectory",
                                          "trajectory_vertex", "hard", "weight", "keys", NULL};
    int st = check_members(c, o, allowed);
    uint32_t top;
    if (st < 0)
        return st;
    if ((st = rpl_edit_engine_top_level(c->ed, 0, &top, sub(c))) < 0)
        return failed(c, st);
    rpl_edit_constraint k; /* the target and trajectory as load_trajectory() fills them */
    memset(&k, 0, sizeof k);
    if ((st = get_u32(c, o, "vertex", 1, 0, c->ed->nverts, &k.vertex)) < 0 ||
        (st = get_u32(c, o, "level", 0, 0, (uint64_t)top + 1, &k.level)) < 0)
        return st;
    json_t *hv = json_object_get(o, "hard");
    if (hv && !json_is_boolean(hv))
        return fail(c, RPL_ERR_FORMAT, "'hard' must be true or false");
    const int hard = !hv || json_is_true(hv);
    if (hard && json_object_get(o, "weight"))
        return fail(c, RPL_ERR_FORMAT, "'weight' is for soft constraints (\"hard\": false)");
    if ((st = get_num(c, o, "weight", 0, hard ? 1.0 : 0.5, &k.weight)) < 0)
        return st;
    if (!(k.weight >= 0 && k.weight <= 1))
        return fail(c, RPL_ERR_FORMAT, "'weight' must be in [0, 1]");
    const int has_target = json_object_get(o, "target") != NULL;
    if (has_target == (json_object_get(o, "trajectory") != NULL))
        return fail(c, RPL_ERR_FORMAT, "give exactly one of 'target' [x, y, z] and "
                    "'trajectory' (a file)");
    if (!has_target && json_object_get(o, "trajectory_vertex") &&
        !json_is_integer(json_object_get(o, "trajectory_vertex")))
        return fail(c, RPL_ERR_FORMAT, "'trajectory_vertex' must be a non-negative integer");
    if (has_target)
        st = get_vec(c, o, "target", 3, k.target);
    else
        st = load_trajectory(c, o, &k);
    keys_in keys = {NULL, 0};
    if (st >= 0)
        st = get_keys(c, o, &keys);
    if (st >= 0) {
        const rpl_constraint_edit x = {k.vertex, k.level, k.weight, {k.target[0], k.target[1],
                                       k.target[2]}, k.traj, k.ntraj, keys.pairs, keys.n};
        if ((st = rpl_edit_author_constraint(c->ed, c->s, &x, sub(c))) < 0)
            st = author_failed(c, st);
    }
    free(keys.pairs);
    rpl_edit_constraint_free(&k);
    return st;
}

static int parse_root(ctx *c, json_t *root)
{
    c->index = SIZE_MAX;
    if (!json_is_object(root))
        return fail(c, RPL_ERR_FORMAT, "the script must be an object with an 'edits' array");
    static const char *const allowed[] = {"edits", "semantics", NULL};
    int st = check_members(c, root, allowed);
    if (st < 0)
        return st;
    json_t *sem = json_object_get(root, "semantics");
    if (sem) {
        const char *s = json_string_value(sem);
        if (s && !strcmp(s, "average"))
            c->s->semantics = RPL_EDIT_AVERAGING;
        else if (s && !strcmp(s, "cumulative"))
            c->s->semantics = RPL_EDIT_CUMULATIVE;
        else
            return fail(c, RPL_ERR_FORMAT, "'semantics' must be \"average\" or \"cumulative\"");
    }
    json_t *edits = json_object_get(root, "edits");
    if (!json_is_array(edits))
        return fail(c, RPL_ERR_FORMAT, "missing 'edits' array");
    for (size_t i = 0; i < json_array_size(edits); i++) {
        c->index = i;
        c->type = NULL;
        json_t *e = json_array_get(edits, i);
        if (!json_is_object(e))
            return fail(c, RPL_ERR_FORMAT, "an edit must be an object");
        const char *type = json_string_value(json_object_get(e, "type"));
        if (!type)
            return fail(c, RPL_ERR_FORMAT, "missing 'type' (band, drag, brush, emboss, "
                        "constraint)");
        c->type = type;
        if (!strcmp(type, "band"))
            st = parse_band(c, e);
        else if (!strcmp(type, "drag"))
            st = parse_drag(c, e);
        else if (!strcmp(type, "brush"))
            st = parse_brush(c, e);
        else if (!strcmp(type, "emboss"))
            st = parse_emboss(c, e);
        else if (!strcmp(type, "constraint"))
            st = parse_constraint(c, e);
        else {
            c->type = NULL;
            st = fail(c, RPL_ERR_FORMAT, "unknown type '%s' (band, drag, brush, emboss, "
                      "constraint)", type);
        }
        if (st < 0)
            return st;
    }
    return RPL_OK;
}

static void init_ctx(ctx *c, const char *name, rpl_edit_engine *ed, const rpl_mesh *mesh,
                     rpl_edit_set *s, rpl_diag *diag)
{
    memset(c, 0, sizeof *c);
    c->name = name ? name : "script";
    c->ed = ed;
    c->mesh = mesh;
    c->s = s;
    c->d = diag;
    const char *slash = name ? strrchr(name, '/') : NULL;
    if (slash) {
        size_t n = (size_t)(slash - name);
        if (n == 0)
            snprintf(c->dir, sizeof c->dir, "/");
        else if (n < sizeof c->dir)
            snprintf(c->dir, sizeof c->dir, "%.*s", (int)n, name);
    }
}

static int finish(ctx *c, json_t *root, const json_error_t *err)
{
    if (!root) {
        if (c->d) {
            c->d->line = err->line;
            c->d->column = err->column;
            c->d->code = RPL_ERR_FORMAT;
            snprintf(c->d->message, sizeof c->d->message, "%s:%d:%d: %s", c->name, err->line,
                     err->column, err->text);
        }
        return RPL_ERR_FORMAT;
    }
    int st = parse_root(c, root);
    json_decref(root);
    return st;
}

int rpl_edit_script_load(const char *path, rpl_edit_engine *ed, const rpl_mesh *mesh,
                         rpl_edit_set *s, rpl_diag *diag)
{
    if (!path || !ed || !mesh || !s)
        return RPL_ERR_INVALID_ARG;
    ctx c;
    init_ctx(&c, path, ed, mesh, s, diag);
    FILE *f = fopen(path, "rb");
    if (!f) {
        if (diag)
            snprintf(diag->message, sizeof diag->message, "%s: cannot open script: %s", path,
                     strerror(errno));
        return RPL_ERR_IO;
    }
    struct stat st;
    if (fstat(fileno(f), &st) == 0 && S_ISDIR(st.st_mode)) {
        fclose(f);
        if (diag)
            snprintf(diag->message, sizeof diag->message,
                     "%s: is a directory, not an edit script", path);
        return RPL_ERR_IO;
    }
    json_error_t err;
    json_t *root = json_loadf(f, JSON_REJECT_DUPLICATES, &err);
    fclose(f);
    return finish(&c, root, &err);
}

int rpl_edit_script_parse(const char *text, size_t len, const char *name, rpl_edit_engine *ed,
                          const rpl_mesh *mesh, rpl_edit_set *s, rpl_diag *diag)
{
    if (!text || !ed || !mesh || !s)
        return RPL_ERR_INVALID_ARG;
    ctx c;
    init_ctx(&c, name, ed, mesh, s, diag);
    json_error_t err;
    json_t *root = json_loadb(text, len, JSON_REJECT_DUPLICATES, &err);
    return finish(&c, root, &err);
}

int rpl_edit_set_parse(rpl_edit_set *s, rpl_editor *ed, const char *text, size_t len,
                       const char *name, rpl_diag *diag)
{
    rpl_diag_clear(diag);
    if (!ed)
        return RPL_ERR_INVALID_ARG;
    return rpl_edit_script_parse(text, len, name, &ed->eng, ed->mesh, s, diag);
}

int rpl_edit_set_load(rpl_edit_set *s, rpl_editor *ed, const char *path, rpl_diag *diag)
{
    rpl_diag_clear(diag);
    if (!ed)
        return RPL_ERR_INVALID_ARG;
    return rpl_edit_script_load(path, &ed->eng, ed->mesh, s, diag);
}
