/* A systematic mutation test of the decoder (include/ripple/decoder.h) on hostile input: the
 * bits of the small golden streams (tests/golden/, and the golden_* seeds of
 * fuzz/corpus/decode/ that are not copies of them) flipped one at a time, the CRCs repaired
 * (fuzz/fuzz_repair.h) so that each flip reaches the payload behind them, each mutant
 * decoded in full with the public API, in one piece and in pieces of a fixed cycle of sizes.
 * Every run must end in RPL_END (with every announced frame) or a documented negative code
 * with an error offset inside the stream and a message; both runs must agree (status,
 * offset, message, frames bit for bit); no crash, no sanitizer report, no endless loop. The
 * decoder runs with tight limits and max_memory = its own estimate for the golden stream's
 * counts, and outside the sanitizer builds (alloc_count.h) under an allocator that refuses
 * any allocation above that cap: no flip may make it allocate more than it was allowed.
 *
 * What is flipped: a chunk whose tag and payload an earlier stream already had (sphere-v2's
 * MESH, HIER and frames are sphere-v1's) is skipped, since its flips would repeat those
 * decodes. The plain build flips every bit of every byte and decodes each mutant in one
 * piece, one per byte (bit i % 8) in pieces too. The sanitizer builds run 10 to 20 times
 * slower, so there each byte gets one flip (bit i % 8), decoded in one piece (in pieces too
 * for every 8th byte). RPL_MUTATION_SHARE "k/n" restricts a run to the bytes i with
 * i % n == k - 1 (.ci/run gives its slower sanitizer build half of them; docs/results.md,
 * "Robustness", has the counts and times). A TAP comment per stream and part counts the
 * outcomes. The reproducers of ../shared/repro (.rpl), when present, are decoded the same
 * way. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <ripple/decoder.h>

#include "alloc_count.h"
#include "common/bytes.h"
#include "common/crc32c.h"
#include "fuzz_repair.h"
#include "support.h"

#define MAX_CHUNK 8192u

/* What one decode did. */
typedef struct outcome {
    int st;            /* RPL_END or the sticky error */
    int64_t off;       /* the error offset, -1 without */
    uint32_t frames;   /* frames delivered */
    uint32_t announced;
    uint32_t crc;      /* CRC-32C of the frames delivered */
    char msg[640];
} outcome;

/* Decodes s[0..n) in pieces of piece(i) bytes (NULL: one piece) into o. */
static void decode(const uint8_t *s, size_t n, const rpl_decoder_params *p,
                   size_t (*piece)(size_t), outcome *o)
{
    memset(o, 0, sizeof *o);
    o->off = -1;
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, p), RPL_OK);
    rpl_in_buffer in = {s, 0, 0};
    float *xyz = NULL;
    size_t cap = 0, pieces = 0, calls = 0;
    int st;
    for (;;) {
        /* no endless loop: each round consumes input, delivers a frame or ends */
        if (++calls > 4 * n + 4 * (size_t)p->max_frames + 16)
            fail_msg("the decoder makes no progress (%zu calls on %zu bytes)", calls, n);
        rpl_decoder_info info;
        if (!xyz && rpl_decoder_get_info(d, &info) == RPL_OK) {
            assert_true(info.vertices >= 1 && info.vertices <= p->max_vertices);
            assert_true(info.frames <= p->max_frames);
            o->announced = info.frames;
            cap = sizeof(float) * 3 * (size_t)info.vertices;
            xyz = malloc(cap);
            assert_non_null(xyz);
        }
        st = xyz ? rpl_decoder_decode_frame(d, xyz, 3 * sizeof(float), cap) : RPL_NEED_INPUT;
        if (st == RPL_OK) {
            assert_true(o->frames < o->announced);
            o->crc = rpl_crc32c(o->crc, xyz, cap);
            o->frames++;
            continue;
        }
        if (st != RPL_NEED_INPUT)
            break;
        if (in.pos == in.size) {
            if (in.size == n) {
                st = rpl_decoder_finish(d);
                if (st == RPL_OK) /* END read: every frame delivered */
                    st = xyz ? rpl_decoder_decode_frame(d, xyz, 12, cap) : RPL_ERR_FORMAT;
                break;
            }
            size_t k = piece ? piece(pieces++) : n;
            in.size = k < n - in.size ? in.size + k : n;
        }
        st = rpl_decoder_push(d, &in);
        if (st < 0)
            break;
    }
    o->st = st;
    if (st < 0) {
        o->off = rpl_decoder_error_offset(d);
        snprintf(o->msg, sizeof o->msg, "%s", rpl_decoder_error_message(d));
    }
    free(xyz);
    rpl_decoder_destroy(&d);
}

static size_t cycle(size_t i)
{
    static const size_t sizes[] = {1, 5, 17, 64, 3, 300};
    return sizes[i % (sizeof sizes / sizeof *sizes)];
}

/* Outcomes of a set of mutants, for the TAP comments. */
typedef struct tally {
    uint64_t mutants, decodes, end, by_code[16];
    int64_t peak;
    double seconds;
} tally;

static double cpu_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* One outcome obeys the rules above. */
static void check_outcome(const outcome *o, size_t n, const char *what)
{
    if (o->st == RPL_END) {
        if (o->frames != o->announced)
            fail_msg("%s: RPL_END after %u of %u frames", what, o->frames, o->announced);
        return;
    }
    if (o->st != RPL_ERR_FORMAT && o->st != RPL_ERR_TRUNCATED && o->st != RPL_ERR_LIMIT &&
        o->st != RPL_ERR_UNSUPPORTED)
        fail_msg("%s: status %d (%s) %s", what, o->st, rpl_strerror(o->st), o->msg);
    if (o->off < 0 || (uint64_t)o->off > n || !o->msg[0])
        fail_msg("%s: error at byte %lld of %zu, message \"%s\"", what, (long long)o->off, n,
                 o->msg);
}

/* Decodes s[0..n) (in pieces too when split is set) under the allocator's cap and checks
 * every rule; what names the mutant in a failure. */
static void check_stream(const uint8_t *s, size_t n, const rpl_decoder_params *p, int split,
                         const char *what, tally *t)
{
    outcome a, b;
    int64_t peak = 0;
    for (int v = 0; v <= split; v++) {
        alloc_count_start(0, (int64_t)p->max_memory);
        decode(s, n, p, v ? cycle : NULL, v ? &b : &a);
        alloc_count_stop();
        const outcome *o = v ? &b : &a;
        if (alloc_count_over() || o->st == RPL_ERR_NOMEM)
            fail_msg("%s: the decoder wanted more than max_memory = %llu bytes (peak %lld, %llu "
                     "refusals): %s", what, (unsigned long long)p->max_memory,
                     (long long)alloc_count_peak(), (unsigned long long)alloc_count_over(),
                     o->msg);
        check_outcome(o, n, what);
        if (alloc_count_peak() > peak)
            peak = alloc_count_peak();
    }
    if (split && (a.st != b.st || a.off != b.off || strcmp(a.msg, b.msg) ||
                  a.frames != b.frames || a.crc != b.crc))
        fail_msg("%s: one piece gives %d at %lld after %u frames (\"%s\"), pieces %d at %lld "
                 "after %u (\"%s\")", what, a.st, (long long)a.off, a.frames, a.msg, b.st,
                 (long long)b.off, b.frames, b.msg);
    t->mutants++;
    t->decodes += 1 + (unsigned)split;
    if (a.st == RPL_END)
        t->end++;
    else
        t->by_code[-a.st < 16 ? -a.st : 0]++;
    if (peak > t->peak)
        t->peak = peak;
}

static void print_tally(const char *name, const char *part, size_t bytes, const tally *t,
                        const rpl_decoder_params *p)
{
    char codes[512] = "";
    size_t k = 0;
    for (int c = 1; c < 16; c++)
        if (t->by_code[c] && k < sizeof codes)
            k += (size_t)snprintf(codes + k, sizeof codes - k, ", %llu %s",
                                  (unsigned long long)t->by_code[c], rpl_strerror(-c));
    char heap[128] = " (heap not counted under the sanitizer)";
    if (ALLOC_COUNT)
        snprintf(heap, sizeof heap, "; peak heap %lld of max_memory %llu", (long long)t->peak,
                 (unsigned long long)p->max_memory);
    print_message("# %s %s (%zu bytes): %llu mutants, %llu decodes: %llu RPL_END%s%s; %.1f s\n",
                  name, part, bytes, (unsigned long long)t->mutants,
                  (unsigned long long)t->decodes, (unsigned long long)t->end, codes, heap,
                  t->seconds);
}

/* The parts of a stream the tallies are kept by: the header, each chunk tag (the chunk's
 * framing with it), and bytes outside the framing. */
enum { PART_HEADER, PART_MESH, PART_HIER, PART_INDX, PART_BLCK, PART_FRAM, PART_END,
       PART_OTHER, PART_COUNT };
static const char *const part_name[PART_COUNT] = {"header", "MESH", "HIER", "INDX", "BLCK",
                                                  "FRAM", "END", "other"};

/* The chunks mutated so far (tag, length and payload CRC), to skip repeats. */
typedef struct seen_set {
    uint32_t crc[4096];
    size_t len[4096];
    int n;
} seen_set;

static int seen_before(seen_set *seen, const uint8_t *chunk, size_t len)
{
    uint32_t c = rpl_crc32c(0, chunk, 8 + len);
    for (int i = 0; i < seen->n; i++)
        if (seen->crc[i] == c && seen->len[i] == len)
            return 1;
    if (seen->n < 4096) {
        seen->crc[seen->n] = c;
        seen->len[seen->n++] = len;
    }
    return 0;
}

/* The part of each byte of s (part[n]), PART_COUNT for the bytes of chunks seen before. */
static void parts(const uint8_t *s, size_t n, uint8_t *part, seen_set *seen)
{
    static const char tags[][5] = {"MESH", "HIER", "INDX", "BLCK", "FRAM", "END "};
    memset(part, PART_OTHER, n);
    size_t hs = fuzz_header_size(s, n), len;
    memset(part, PART_HEADER, hs);
    for (size_t off = hs; hs && fuzz_chunk_at(s, n, off, &len); off += RPL_CHUNK_OVERHEAD + len)
        for (int t = 0; t < 6; t++)
            if (!memcmp(s + off, tags[t], 4))
                memset(part + off, seen_before(seen, s + off, len) ? PART_COUNT : PART_MESH + t,
                       RPL_CHUNK_OVERHEAD + len);
}

/* This run's share of the bytes (RPL_MUTATION_SHARE "k/n": i % n == k - 1; default all). */
static void share(size_t *k, size_t *n)
{
    const char *e = getenv("RPL_MUTATION_SHARE");
    unsigned a = 1, b = 1;
    if (e && (sscanf(e, "%u/%u", &a, &b) != 2 || a < 1 || a > b))
        fail_msg("RPL_MUTATION_SHARE=%s: expected k/n with 1 <= k <= n", e);
    *k = a - 1;
    *n = b;
}

static seen_set g_seen;

/* Every flip of one stream (the plan above). */
static void mutate_all(const char *name, const uint8_t *g, size_t n)
{
    rpl_decoder_params p;
    rpl_decoder_default_params(&p);
    assert_true(n >= 32);
    p.max_vertices = 2 * rpl_load_le32(g + 20);
    p.max_triangles = 2 * rpl_load_le32(g + 24);
    p.max_frames = 2 * rpl_load_le32(g + 28);
    p.max_chunk_size = MAX_CHUNK;
    p.max_memory = rpl_decoder_memory_estimate(&p, g, n); /* the stream's own bound */
    assert_true(p.max_memory > 0);
    tally t[PART_COUNT + 1], all;
    memset(t, 0, sizeof t);
    memset(&all, 0, sizeof all);
    /* the stream itself decodes, within the cap */
    check_stream(g, n, &p, 1, name, &all);
    assert_int_equal(all.end, 1);
    uint8_t *s = malloc(n), *part = malloc(n);
    assert_true(s && part);
    parts(g, n, part, &g_seen);
    size_t bytes[PART_COUNT + 1] = {0}, k, of;
    share(&k, &of);
    char what[512];
    uint64_t mine = 0;
    for (size_t i = 0; i < n; i++) {
        bytes[part[i]]++;
        if (part[i] == PART_COUNT || i % of != k)
            continue;
        const int eighth = mine++ % 8 == 0;
        double t0 = cpu_seconds();
        for (unsigned bit = 0; bit < 8; bit++) {
            if (!ALLOC_COUNT && bit != i % 8) /* a sanitizer build: one bit */
                continue;
            const int split = ALLOC_COUNT ? bit == i % 8 : eighth;
            memcpy(s, g, n);
            s[i] ^= (uint8_t)(1u << bit);
            fuzz_repair_crcs(s, n);
            snprintf(what, sizeof what, "%s, byte %zu bit %u flipped, CRCs repaired", name, i,
                     bit);
            check_stream(s, n, &p, split, what, &t[part[i]]);
        }
        t[part[i]].seconds += cpu_seconds() - t0;
    }
    for (int q = 0; q < PART_COUNT; q++)
        if (bytes[q])
            print_tally(name, part_name[q], bytes[q], &t[q], &p);
    if (bytes[PART_COUNT])
        print_message("# %s: %zu bytes in chunks an earlier stream had, skipped\n", name,
                      bytes[PART_COUNT]);
    free(part);
    free(s);
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Calls fn on each file of dir whose name starts with prefix (NULL: every file ending in
 * .rpl), in name order, and returns the count; a stream whose bytes equal an earlier one's
 * (by CRC and size, in done[0 .. *ndone)) is skipped when done is not NULL. */
static int each_stream(const char *dir, const char *prefix, uint32_t *done, int *ndone,
                       void (*fn)(const char *, const uint8_t *, size_t))
{
    DIR *d = dir ? opendir(dir) : NULL;
    if (!d)
        return 0;
    char *names[256];
    int k = 0, count = 0;
    struct dirent *e;
    while ((e = readdir(d)) && k < 256) {
        size_t l = strlen(e->d_name);
        if (prefix ? !strncmp(e->d_name, prefix, strlen(prefix))
                   : l > 4 && !strcmp(e->d_name + l - 4, ".rpl"))
            names[k++] = strdup(e->d_name);
    }
    closedir(d);
    qsort(names, (size_t)k, sizeof *names, by_name);
    for (int i = 0; i < k; i++) {
        char *path = test_join(dir, names[i]);
        size_t n = 0;
        uint8_t *s = test_read_file(path, &n);
        assert_non_null(s);
        uint32_t c = rpl_crc32c(0, s, n) ^ (uint32_t)n;
        int again = 0;
        for (int j = 0; done && j < *ndone; j++)
            again |= done[j] == c;
        if (!again) {
            if (done && *ndone < 64)
                done[(*ndone)++] = c;
            fn(names[i], s, n);
            count++;
        }
        free(s);
        free(path);
        free(names[i]);
    }
    return count;
}

static void test_golden_flips(void **state)
{
    (void)state;
    uint32_t done[64];
    int ndone = 0;
    memset(&g_seen, 0, sizeof g_seen);
    int k = each_stream(getenv("RPL_GOLDEN_DIR"), NULL, done, &ndone, mutate_all);
    assert_true(k >= 3);
    char *corpus = test_join(getenv("RPL_FUZZ_CORPUS"), "decode");
    k += each_stream(corpus, "golden_", done, &ndone, mutate_all);
    free(corpus);
    print_message("# %d distinct golden streams\n", k);
}

/* A reproducer is decoded as a mutant is, with limits that refuse what it announces beyond
 * 2^16 vertices or triangles and a cap of 64 MiB (about the estimate of a stream of 2^14
 * vertices: docs/results.md's estimates are 2.3 KB per vertex). */
static void replay(const char *name, const uint8_t *s, size_t n)
{
    rpl_decoder_params p;
    rpl_decoder_default_params(&p);
    p.max_vertices = p.max_triangles = 1u << 16;
    p.max_frames = 1u << 12;
    p.max_chunk_size = 1u << 20;
    p.max_memory = (uint64_t)64 << 20;
    tally t;
    memset(&t, 0, sizeof t);
    check_stream(s, n, &p, 1, name, &t);
    print_message("# %s: %s\n", name, t.end ? "RPL_END" : "refused");
}

static void test_shared_reproducers(void **state)
{
    (void)state;
    const char *data = test_shared_data();
    if (!data)
        skip();
    char *dir = test_join(data, "../repro");
    int k = each_stream(dir, NULL, NULL, NULL, replay);
    free(dir);
    if (!k)
        skip();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_golden_flips),
        cmocka_unit_test(test_shared_reproducers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
