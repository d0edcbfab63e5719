/* Inputs that outputs must not replace; see inputs.h. */
#include "inputs.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int cli_inputs_add(cli_inputs *in, const char *path)
{
    struct stat st;
    if (!path || stat(path, &st) != 0 || S_ISDIR(st.st_mode))
        return RPL_OK;
    if (in->n == in->cap) {
        const size_t cap = in->cap ? 2 * in->cap : 16;
        cli_input *v = realloc(in->v, sizeof *v * cap);
        if (!v)
            return RPL_ERR_NOMEM;
        in->v = v;
        in->cap = cap;
    }
    const size_t n = strlen(path) + 1;
    char *name = malloc(n);
    if (!name)
        return RPL_ERR_NOMEM;
    memcpy(name, path, n);
    in->v[in->n++] = (cli_input){st.st_dev, st.st_ino, name};
    in->sorted = 0;
    return RPL_OK;
}

static int add_one(void *user, const char *path)
{
    return cli_inputs_add(user, path);
}

int cli_inputs_add_reader(cli_inputs *in, const rpl_reader *r)
{
    return rpl_reader_files(r, add_one, in);
}

static int by_id(const void *pa, const void *pb)
{
    const cli_input *a = pa, *b = pb;
    if (a->dev != b->dev)
        return a->dev < b->dev ? -1 : 1;
    return a->ino < b->ino ? -1 : a->ino > b->ino;
}

typedef struct check_ctx {
    cli_inputs *in;
    rpl_diag *d;
} check_ctx;

static int check_one(void *user, const char *path)
{
    check_ctx *c = user;
    cli_inputs *in = c->in;
    struct stat st;
    if (in->n == 0 || stat(path, &st) != 0)
        return RPL_OK; /* a new file replaces nothing */
    if (!in->sorted) {
        qsort(in->v, in->n, sizeof *in->v, by_id);
        in->sorted = 1;
    }
    const cli_input key = {st.st_dev, st.st_ino, NULL};
    const cli_input *hit = bsearch(&key, in->v, in->n, sizeof *in->v, by_id);
    if (!hit)
        return RPL_OK;
    rpl_diag_clear(c->d);
    c->d->code = RPL_ERR_INVALID_ARG;
    if (!strcmp(path, hit->name))
        snprintf(c->d->message, sizeof c->d->message,
                 "%s: is an input of this command; refusing to write over it (give another "
                 "output)", path);
    else
        snprintf(c->d->message, sizeof c->d->message,
                 "%s: is the same file as the input %s; refusing to write over it (give "
                 "another output)", path, hit->name);
    return RPL_ERR_INVALID_ARG;
}

int cli_inputs_check_anim(cli_inputs *in, const char *path, const rpl_write_opts *opts,
                          rpl_diag *d)
{
    check_ctx c = {in, d};
    return rpl_writer_targets(path, opts, check_one, &c, d);
}

int cli_inputs_check(cli_inputs *in, const char *path, rpl_diag *d)
{
    check_ctx c = {in, d};
    return check_one(&c, path);
}

int cli_open_checked(rpl_reader **r, const char *path, const rpl_read_opts *ro,
                     const char *const *outputs, size_t n, rpl_diag *d)
{
    int st = rpl_reader_open(r, path, ro, d);
    if (st < 0)
        return st;
    cli_inputs in;
    memset(&in, 0, sizeof in);
    st = cli_inputs_add_reader(&in, *r);
    for (size_t i = 0; st >= 0 && i < n; i++)
        if (outputs[i])
            st = cli_inputs_check(&in, outputs[i], d);
    cli_inputs_free(&in);
    if (st == RPL_ERR_NOMEM) {
        rpl_diag_clear(d);
        d->code = st;
        snprintf(d->message, sizeof d->message, "%s: out of memory", path);
    }
    if (st < 0)
        rpl_reader_close(r);
    return st;
}

int cli_load_checked(rpl_anim *a, const char *path, const rpl_read_opts *ro,
                     const char *const *outputs, size_t n, rpl_diag *d)
{
    memset(a, 0, sizeof *a);
    rpl_reader *r = NULL;
    int st = cli_open_checked(&r, path, ro, outputs, n, d);
    if (st >= 0)
        st = rpl_anim_read(a, r, d);
    rpl_reader_close(&r);
    return st;
}

void cli_inputs_free(cli_inputs *in)
{
    for (size_t i = 0; i < in->n; i++)
        free(in->v[i].name);
    free(in->v);
    memset(in, 0, sizeof *in);
}
