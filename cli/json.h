/* A minimal JSON object writer for --json output: one flat or nested object on stdout.
 * Numbers that are not finite are written as null (JSON has no NaN). */
#ifndef RPL_CLI_JSON_H
#define RPL_CLI_JSON_H

#include <stdint.h>
#include <stdio.h>

typedef struct json_out {
    FILE *f;
    int depth;
    int need_comma[16];
} json_out;

void json_begin(json_out *j, FILE *f);      /* writes "{" */
void json_end(json_out *j);                 /* writes "}\n" */
void json_key_object(json_out *j, const char *key); /* "key": {  (key NULL inside arrays) */
void json_key_array(json_out *j, const char *key);  /* "key": [ */
void json_close_object(json_out *j);
void json_close_array(json_out *j);
void json_object_in_array(json_out *j);     /* { as an array element */
void json_string(json_out *j, const char *key, const char *value);
void json_int(json_out *j, const char *key, int64_t value);
void json_uint(json_out *j, const char *key, uint64_t value);
void json_double(json_out *j, const char *key, double value);
void json_bool(json_out *j, const char *key, int value);
void json_double_array(json_out *j, const char *key, const double *v, int n);

#endif
