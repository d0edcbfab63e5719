/* JSON writer; see json.h. Doubles use %.17g so values round-trip. */
#include "json.h"

#include <math.h>

static void sep(json_out *j)
{
    if (j->need_comma[j->depth])
        fputc(',', j->f);
    j->need_comma[j->depth] = 1;
}

static void put_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\')
            fprintf(f, "\\%c", *p);
        else if (*p < 0x20)
            fprintf(f, "\\u%04x", *p);
        else
            fputc(*p, f);
    }
    fputc('"', f);
}

static void key(json_out *j, const char *k)
{
    sep(j);
    if (k) {
        put_string(j->f, k);
        fputc(':', j->f);
    }
}

static void open_(json_out *j, char c)
{
    fputc(c, j->f);
    if (j->depth < 15)
        j->depth++;
    j->need_comma[j->depth] = 0;
}

void json_begin(json_out *j, FILE *f)
{
    j->f = f;
    j->depth = 0;
    j->need_comma[0] = 0;
    open_(j, '{');
}

void json_end(json_out *j)
{
    json_close_object(j);
    fputc('\n', j->f);
}

void json_key_object(json_out *j, const char *k) { key(j, k); open_(j, '{'); }
void json_key_array(json_out *j, const char *k) { key(j, k); open_(j, '['); }
void json_object_in_array(json_out *j) { key(j, NULL); open_(j, '{'); }

void json_close_object(json_out *j)
{
    fputc('}', j->f);
    if (j->depth > 0)
        j->depth--;
}

void json_close_array(json_out *j)
{
    fputc(']', j->f);
    if (j->depth > 0)
        j->depth--;
}

void json_string(json_out *j, const char *k, const char *v)
{
    key(j, k);
    put_string(j->f, v ? v : "");
}

void json_int(json_out *j, const char *k, int64_t v) { key(j, k); fprintf(j->f, "%lld", (long long)v); }
void json_uint(json_out *j, const char *k, uint64_t v) { key(j, k); fprintf(j->f, "%llu", (unsigned long long)v); }
void json_bool(json_out *j, const char *k, int v) { key(j, k); fputs(v ? "true" : "false", j->f); }

static void put_double(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.17g", v);
    else
        fputs("null", f);
}

void json_double(json_out *j, const char *k, double v)
{
    key(j, k);
    put_double(j->f, v);
}

void json_double_array(json_out *j, const char *k, const double *v, int n)
{
    key(j, k);
    fputc('[', j->f);
    for (int i = 0; i < n; i++) {
        if (i)
            fputc(',', j->f);
        put_double(j->f, v[i]);
    }
    fputc(']', j->f);
}
