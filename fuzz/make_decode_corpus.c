/* Writes the seed corpora of fuzz_decode and fuzz_decode_stream (fuzz/corpus/decode/ and
 * fuzz/corpus/decode_stream/): small valid streams of the synthetic animations of
 * tests/synth.h (one block and several), their truncations, and for decode_stream the same
 * behind the 4 split-choosing bytes. Run after a format change:
 *     build/fuzz/make_decode_corpus fuzz/corpus
 * The output is checked in. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/encoder.h>
#include <ripple/io.h>

#include "synth.h"

static int put(const char *dir, const char *kind, const char *name, const char *suffix,
               const uint8_t *pre, size_t npre, const uint8_t *d, size_t n)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s/%s%s", dir, kind, name, suffix);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(pre, 1, npre, f) != npre || fwrite(d, 1, n, f) != n || fclose(f)) {
        fprintf(stderr, "cannot write %s\n", path);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
        return 2;
    }
    struct {
        const char *name;
        int kind;
        unsigned a, b, f, keyint;
        int adaptive; /* 0 static, else 1 + the block start */
    } cases[] = {
        {"grid2x2_f1", 0, 2, 2, 1, 0, 0},  {"grid4x3_f5", 0, 4, 3, 5, 0, 0},
        {"grid6x5_f4_k2", 0, 6, 5, 4, 2, 0}, {"sphere4x6_f3", 1, 4, 6, 3, 0, 0},
        {"two3_f2", 2, 3, 0, 2, 0, 0},     {"grid8x6_f6_k3", 0, 8, 6, 6, 3, 0},
        /* the time-varying hierarchy: transitions, own hierarchies, both weight sources */
        {"morph8x10_f6_seamless", 3, 8, 10, 6, 0, 1},
        {"morph8x10_f6_last_k4", 3, 8, 10, 6, 4, 2},
        {"morph8x10_f5_iframe", 3, 8, 10, 5, 0, 3},
    };
    static const uint8_t one[4] = {0, 0, 0, 0}, splits[4] = {7, 0, 13, 64};
    int bad = 0;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        rpl_anim a;
        int st = cases[i].kind == 0   ? synth_grid(&a, cases[i].a, cases[i].b, cases[i].f)
                 : cases[i].kind == 1 ? synth_sphere(&a, cases[i].a, cases[i].b, cases[i].f)
                 : cases[i].kind == 3 ? synth_morph(&a, cases[i].a, cases[i].b, cases[i].f)
                                      : synth_two_components(&a, cases[i].a, cases[i].f);
        if (st)
            return 1;
        rpl_encoder_params p;
        rpl_encoder_default_params(&p);
        p.rel_step = 2e-3;
        p.keyframe_interval = cases[i].keyint;
        if (cases[i].adaptive) {
            p.hierarchy = RPL_HIERARCHY_ADAPTIVE;
            p.block_start = (uint8_t)(cases[i].adaptive - 1);
            p.block_threshold = 0.001;
            p.min_block = 1;
            p.adapt_first_level = 0;
        }
        uint8_t *d = NULL;
        size_t n = 0;
        rpl_diag dg;
        rpl_diag_clear(&dg);
        if (rpl_encode_anim(&a, &p, &d, &n, NULL, &dg)) {
            fprintf(stderr, "%s: %s\n", cases[i].name, dg.message);
            return 1;
        }
        const char *nm = cases[i].name;
        bad |= put(argv[1], "decode", nm, "", NULL, 0, d, n);
        bad |= put(argv[1], "decode_stream", nm, "_one", one, 4, d, n);
        bad |= put(argv[1], "decode_stream", nm, "_splits", splits, 4, d, n);
        size_t cuts[4] = {20, n / 4, n / 2, n - 1};
        for (int c = 0; c < 4; c++) {
            char suf[32];
            snprintf(suf, sizeof suf, "_cut%zu", cuts[c]);
            bad |= put(argv[1], "decode", nm, suf, NULL, 0, d, cuts[c]);
            snprintf(suf, sizeof suf, "_cut%zu_s", cuts[c]);
            bad |= put(argv[1], "decode_stream", nm, suf, splits, 4, d, cuts[c]);
        }
        free(d);
        rpl_anim_free(&a);
    }
    return bad;
}
