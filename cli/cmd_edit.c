/* ripple edit: applies a JSON edit script (docs/editing.md) to every frame of an animation
 * or a .rpl stream, with or without basis smoothing, and writes an animation or a .rpl.
 * Built as its own program (ripple-edit, which `ripple edit` runs) on the public API only:
 * ripple/edit.h and the shared library, as any user of the library would. */
#include <locale.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/edit.h>

#include "encode_opts.h"
#include "inputs.h"
#include "json.h"
#include "options.h"
#include "progress.h"
#include "stream_read.h"

static const char edit_help[] =
    "usage: ripple edit [OPTIONS] IN -o OUT --script EDITS.json\n"
    "\n"
    "Edits an animation in its multiresolution pyramid (editing mode): band gains\n"
    "(smoothing, enhancement), drags, brushes, embossing from PNG height images and\n"
    "constraints, each weighted per frame by its keys; the script format is in\n"
    "docs/editing.md. IN is any animation ripple reads, or a .rpl stream (decoded, and the\n"
    "hierarchy of each of its blocks used for its frames). OUT is an animation (.obj file /\n"
    "folder / pattern, .pc2, .mdd: the connectivity goes beside a cache as for convert) or a\n"
    ".rpl stream (re-encoded with the default settings). An animation's hierarchy is built\n"
    "on the reference frame (--frame, --ratio, --min-vertices), and with --hierarchy adaptive\n"
    "adapted to every frame, a new block (hierarchy) where the adapted one wins, as the\n"
    "encoder does; the pyramid of each frame uses its block's hierarchy and that frame's\n"
    "geometry (or its segment's first frame, --basis-frames). Outputs are written to\n"
    "temporary files and renamed when complete.\n"
    "\n"
    "options:\n" CLI_COMMON_HELP CLI_DECODE_HELP
    "                      (a .rpl input: its frames, all held decoded, count too)\n"
    "  --script FILE       the JSON edit script (required)\n"
    "  --basis-smoothing W process each frame with the pyramids of the frames within W on\n"
    "                      each side and average (paper 3.3; default 0: off)\n"
    "  --basis-frames N    frames sharing one pyramid (default 1; 0: one for the sequence)\n"
    "  --frame F           reference frame of the hierarchy (default 0; not for .rpl input)\n"
    "  --ratio R           fraction of each level's vertices removed per level, in (0, 1)\n"
    "                      (default 0.75; not for .rpl input)\n"
    "  --min-vertices N    coarsest level size bound (default 32; not for .rpl input)\n"
    "  --hierarchy H       static (default: one hierarchy) or adaptive (the time-varying\n"
    "                      hierarchy of `ripple encode --hierarchy adaptive`, without\n"
    "                      random-access blocks; needs --frame 0; not for .rpl input)\n"
    "  --teleport on|off   adaptive: vertex teleportation (default on)\n"
    "  --block-threshold T adaptive: a new block when the adapted hierarchy's quadric error\n"
    "                      is below (1 - T) x the block's (0 <= T < 1, default 0.2)\n"
    "  --min-block N       adaptive: the shortest block an adaptation starts (default 20)\n"
    "  --adapt-first-level K  adaptive: adapt the clusterings of levels K and coarser\n"
    "                      (default 1: the finest stays as built; 0: every level)\n";

enum {
    OPT_SCRIPT = OPT_FIRST_LOCAL,
    OPT_BASIS_SMOOTHING,
    OPT_BASIS_FRAMES,
    OPT_FRAME,
    OPT_RATIO,
    OPT_MIN_VERTICES,
};

/* What the .rpl callbacks fill: the whole animation, and its block hierarchies. */
typedef struct stream_load {
    rpl_anim *a;
    rpl_edit_blocks *hl;
    const rpl_decoder_params *dp; /* max_memory bounds the decoder and the frames */
    const char *path;
    int quiet; /* no note on stderr (-q, --json) */
} stream_load;

static int load_info(void *user, const rpl_decoder *dec, const rpl_decoder_info *info,
                     uint32_t first, uint32_t count, rpl_diag *d)
{
    (void)first;
    stream_load *l = user;
    rpl_anim *a = l->a;
    /* every frame is held: the stream's counts size that, and a few KB of stream may
     * announce any, so the decoder's cap bounds the decoder and the frames together */
    const uint64_t bytes = 12 * (uint64_t)info->vertices * count;
    rpl_decoder_memory dm;
    rpl_decoder_get_memory(dec, &dm); /* its estimate: the stream's bound, from its chunks */
    const uint64_t dbytes = dm.estimate;
    if (l->dp->max_memory && (bytes > l->dp->max_memory || dbytes > l->dp->max_memory - bytes)) {
        char need[32], dneed[32], cap[32];
        cli_format_bytes(need, sizeof need, bytes);
        cli_format_bytes(dneed, sizeof dneed, dbytes);
        cli_format_bytes(cap, sizeof cap, l->dp->max_memory);
        snprintf(d->message, sizeof d->message, "%s: %u frames of %u vertices need %s "
                 "decoded and the decoder up to %s: more than the memory cap of %s "
                 "(--max-memory)", l->path, count, info->vertices, need, dneed, cap);
        return d->code = RPL_ERR_LIMIT;
    }
    /* the stream's mesh whole: triangles, texture coordinates and faces travel to the
     * output as they would through ripple decode */
    rpl_mesh *m = &a->mesh;
    const size_t nt = info->triangles;
    m->nverts = info->vertices;
    m->ntris = info->triangles;
    m->npolys = info->faces ? info->faces : info->triangles;
    m->nfanned = info->fanned;
    m->tris = malloc(sizeof(uint32_t) * 3 * (nt ? nt : 1));
    int ok = m->tris != NULL;
    if (info->nuvs && info->uvs && info->tri_uvs) {
        m->nuvs = info->nuvs;
        m->uv_decimals = info->uv_decimals;
        m->uvs = malloc(sizeof(float) * 2 * (size_t)info->nuvs);
        m->tri_uvs = malloc(sizeof(uint32_t) * 3 * (nt ? nt : 1));
        ok = ok && m->uvs && m->tri_uvs;
        if (ok) {
            memcpy(m->uvs, info->uvs, sizeof(float) * 2 * (size_t)info->nuvs);
            memcpy(m->tri_uvs, info->tri_uvs, sizeof(uint32_t) * 3 * nt);
        }
    }
    if (info->poly_start) {
        m->poly_start = malloc(nt ? nt : 1);
        ok = ok && m->poly_start;
        if (ok)
            memcpy(m->poly_start, info->poly_start, nt);
    }
    a->frames = bytes <= SIZE_MAX ? malloc((size_t)bytes) : NULL;
    a->frame_rate = info->frame_rate;
    if (!ok || !a->frames) {
        snprintf(d->message, sizeof d->message, "%s: out of memory for %u frames of %u "
                 "vertices", l->path, count, info->vertices);
        return d->code = RPL_ERR_NOMEM;
    }
    memcpy(m->tris, info->tris, sizeof(uint32_t) * 3 * nt);
    /* A renumbered stream's hierarchies number the vertices in the stream's order, so the
     * edit is done, and written, in that order: say so, since the script's vertex ids and
     * the output's order are then not the input's. */
    if (info->renumbered && !l->quiet)
        fprintf(stderr, "ripple edit: %s: a renumbered stream (encode --mesh-order renumber): "
                "vertex ids in the script and the output's vertex order are the stream's, not "
                "the input's (ripple decode --stream-order writes that order)\n",
                l->path);
    return RPL_OK;
}

static int load_frame(void *user, const rpl_decoder *dec, uint32_t index, const float *xyz,
                      rpl_diag *d)
{
    stream_load *l = user;
    const size_t fs = 3 * (size_t)l->a->mesh.nverts;
    memcpy(l->a->frames + fs * index, xyz, sizeof(float) * fs);
    l->a->nframes = index + 1;
    /* its block's hierarchy, kept when it differs from the last block's */
    int st = rpl_edit_blocks_add_decoded(l->hl, dec, d);
    if (st < 0) { /* out of memory, or a decoder hierarchy that is not canonical (a bug) */
        char msg[sizeof d->message];
        snprintf(msg, sizeof msg, "%s", d->message[0] ? d->message : rpl_strerror(st));
        snprintf(d->message, sizeof d->message, "%.200s: frame %u: the block's hierarchy: "
                 "%.250s", l->path, index, msg);
        d->code = st;
    }
    return st;
}

/* Decodes a whole .rpl file into a (zeroed first), and the hierarchy of each of its blocks
 * into hl (empty first; consecutive blocks on one hierarchy are one entry): every byte of
 * the file through the decoder (stream_read.h), the held frames within --max-memory. */
static int load_rpl(rpl_anim *a, rpl_edit_blocks *hl, const char *path, const cli_common *c,
                    rpl_diag *d)
{
    memset(a, 0, sizeof *a);
    rpl_decoder_params dp;
    cli_decoder_params(c, &dp);
    stream_load l = {a, hl, &dp, path, c->quiet || c->json};
    const cli_decode_cb cb = {load_info, load_frame, &l, 0}; /* the stream's order */
    int st = cli_stream_decode(path, &dp, 0, UINT32_MAX, NULL, &cb, d);
    if (st < 0)
        rpl_anim_free(a);
    return st;
}

/* The options of an animation output at out for a's frames: its connectivity beside a cache
 * (committed with it), unless that is where the input's came from (mesh_in, may be NULL):
 * then it is already the right one. *mesh_out: the sibling's name (malloc'd) or NULL. */
static int out_opts(const char *out, const cli_common *c, const char *mesh_in,
                    const rpl_anim *a, rpl_write_opts *wo, char **mesh_out)
{
    memset(wo, 0, sizeof *wo);
    wo->force = c->force;
    wo->frame_rate = a->frame_rate;
    wo->nframes = a->nframes;
    *mesh_out = NULL;
    if (!cli_cache_output(out))
        return RPL_OK;
    if (!(*mesh_out = cli_sibling_obj(out)))
        return RPL_ERR_NOMEM;
    if (!(mesh_in && cli_same_file(*mesh_out, mesh_in)))
        wo->mesh_path = *mesh_out;
    return RPL_OK;
}

/* Writes the edited animation e to out: an animation with options wo, or (wo NULL) a .rpl
 * stream. */
static int save(const rpl_anim *e, const char *out, const cli_common *c,
                const rpl_write_opts *wo, rpl_diag *d)
{
    if (wo)
        return rpl_anim_save(e, out, wo, d);
    uint8_t *buf = NULL;
    size_t size = 0;
    int st = rpl_encode_anim(e, NULL, &buf, &size, NULL, d);
    if (st >= 0)
        st = rpl_write_file(out, buf, size, c->force, d);
    free(buf);
    return st;
}

/* The progress bar of the per-frame edit (rpl_editor_edit_all's callback). */
static void edit_progress(void *user, uint32_t done, uint32_t total)
{
    (void)total;
    progress_update(user, done);
}

int cmd_edit(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_COMMON_LONGOPTS,
        CLI_DECODE_LONGOPTS,
        {"script", required_argument, NULL, OPT_SCRIPT},
        {"basis-smoothing", required_argument, NULL, OPT_BASIS_SMOOTHING},
        {"basis-frames", required_argument, NULL, OPT_BASIS_FRAMES},
        {"frame", required_argument, NULL, OPT_FRAME},
        {"ratio", required_argument, NULL, OPT_RATIO},
        {"min-vertices", required_argument, NULL, OPT_MIN_VERTICES},
        {"hierarchy", required_argument, NULL, OPT_TUNE_HIER},
        {"teleport", required_argument, NULL, OPT_TUNE_TELEPORT},
        {"block-threshold", required_argument, NULL, OPT_TUNE_BTHRESH},
        {"min-block", required_argument, NULL, OPT_TUNE_MINBLOCK},
        {"adapt-first-level", required_argument, NULL, OPT_TUNE_ADAPT_FIRST},
        {NULL, 0, NULL, 0}};
    cli_common c;
    cli_common_init(&c);
    /* the hierarchy: decimation options, and the adaptive hierarchy's as `ripple encode`
     * reads them */
    rpl_edit_hierarchy_params hp;
    rpl_edit_hierarchy_default_params(&hp);
    rpl_editor_params edp;
    rpl_editor_default_params(&edp);
    const char *adapt_opt = NULL; /* an adaptive-only option given (checked after parsing) */
    const char *script = NULL;
    uint32_t window = 0, fpb = 1, ref_frame = 0;
    int opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, CLI_COMMON_SHORTOPTS, longopts, NULL)) != -1) {
        switch (opt) {
        case 'h':
            fputs(edit_help, stdout);
            cli_print_memory_default(stdout);
            return EXIT_OK;
        case OPT_SCRIPT: script = optarg; continue;
        case OPT_BASIS_SMOOTHING:
            if (cli_parse_u32(optarg, &window) || window > 1000)
                return cli_usage_error("edit", "--basis-smoothing needs a window of 0..1000 "
                                       "frames, not '%s'", optarg);
            continue;
        case OPT_BASIS_FRAMES:
            if (cli_parse_u32(optarg, &fpb))
                return cli_usage_error("edit", "--basis-frames needs a frame count, not '%s'",
                                       optarg);
            continue;
        case OPT_FRAME:
            if (cli_parse_u32(optarg, &ref_frame))
                return cli_usage_error("edit", "--frame needs a frame number, not '%s'", optarg);
            continue;
        case OPT_TUNE_HIER:
        case OPT_TUNE_TELEPORT:
        case OPT_TUNE_BTHRESH:
        case OPT_TUNE_MINBLOCK:
        case OPT_TUNE_ADAPT_FIRST:
            if (cli_encode_tuning_option("edit", opt, optarg, &hp.adapt) != 1)
                return EXIT_USAGE;
            if (opt != OPT_TUNE_HIER)
                adapt_opt = opt == OPT_TUNE_TELEPORT   ? "--teleport"
                            : opt == OPT_TUNE_BTHRESH  ? "--block-threshold"
                            : opt == OPT_TUNE_MINBLOCK ? "--min-block"
                                                       : "--adapt-first-level";
            continue;
        case OPT_RATIO:
            if (cli_parse_ratio("edit", optarg, &hp.remove_fraction))
                return EXIT_USAGE;
            continue;
        case OPT_MIN_VERTICES:
            if (cli_parse_min_vertices("edit", optarg, &hp.min_vertices))
                return EXIT_USAGE;
            continue;
        default: break;
        }
        int k = cli_common_option(&c, "edit", opt, optarg);
        if (k < 0)
            return EXIT_USAGE;
        if (k == 0)
            return cli_usage_error("edit", "unexpected option");
    }
    if (argc - optind != 1)
        return cli_usage_error("edit", "needs one input (got %d)", argc - optind);
    if (!c.output)
        return cli_usage_error("edit", "no output: give -o OUT");
    if (!script)
        return cli_usage_error("edit", "no edit script: give --script EDITS.json");
    const char *in = argv[optind];
    const int adaptive = hp.adapt.hierarchy == RPL_HIERARCHY_ADAPTIVE;
    if (hp.adapt.hierarchy == RPL_HIERARCHY_AUTO)
        return cli_usage_error("edit", "--hierarchy is static or adaptive here (auto is for "
                               "ripple encode)");
    if (adapt_opt && !adaptive)
        return cli_usage_error("edit", "%s is for --hierarchy adaptive", adapt_opt);
    if (adaptive && cli_has_ext(in, ".rpl"))
        return cli_usage_error("edit", "--hierarchy adaptive is for animation inputs: a .rpl "
                               "stream's own block hierarchies are used");
    /* the adapter locks vertices from frame 0, the frame the hierarchy must be built on */
    if (adaptive && ref_frame != 0)
        return cli_usage_error("edit", "--hierarchy adaptive builds the hierarchy on frame 0, "
                               "not --frame %u", ref_frame);
    hp.reference_frame = ref_frame;
    edp.basis_smoothing = window;
    edp.basis_frames = fpb;

    rpl_diag d;
    rpl_diag_clear(&d);
    rpl_anim a, e;
    memset(&a, 0, sizeof a);
    memset(&e, 0, sizeof e);
    rpl_edit_blocks *hl = NULL;
    rpl_editor *ed = NULL;
    rpl_edit_set *s = NULL;
    char mesh_in[1024] = "";
    cli_inputs ins;
    memset(&ins, 0, sizeof ins);
    const int to_rpl = cli_has_ext(c.output, ".rpl");
    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    char *mesh_out = NULL;
    /* An existing output is refused before any work (the writers check again at the end). */
    int st = cli_has_ext(c.output, ".rpl") || cli_has_ext(c.output, ".pc2") ||
                     cli_has_ext(c.output, ".mdd")
                 ? rpl_output_check(c.output, c.force, &d)
                 : RPL_OK;
    if (st < 0)
        goto done;
    /* the inputs: the script, the stream or every file of the animation */
    st = cli_inputs_add(&ins, script);
    if (st >= 0 && cli_has_ext(in, ".rpl")) {
        st = cli_inputs_add(&ins, in);
        if (st >= 0)
            st = rpl_edit_blocks_create(&hl);
        if (st >= 0)
            st = load_rpl(&a, hl, in, &c, &d);
    } else if (st >= 0) {
        rpl_read_opts ro = cli_read_opts(&c);
        rpl_reader *r = NULL;
        st = rpl_reader_open(&r, in, &ro, &d);
        if (st >= 0) {
            rpl_anim_info info;
            rpl_reader_info(r, &info);
            snprintf(mesh_in, sizeof mesh_in, "%s", info.mesh_path);
            st = cli_inputs_add_reader(&ins, r);
            if (st >= 0)
                st = rpl_anim_read(&a, r, &d);
            rpl_reader_close(&r);
        }
    }
    /* no output may replace an input (checked now that the frame count is known) */
    if (st >= 0 && !to_rpl)
        st = out_opts(c.output, &c, mesh_in[0] ? mesh_in : NULL, &a, &wo, &mesh_out);
    if (st >= 0)
        st = to_rpl ? cli_inputs_check(&ins, c.output, &d)
                    : cli_inputs_check_anim(&ins, c.output, &wo, &d);
    if (st < 0)
        goto done;
    if (ref_frame >= a.nframes) {
        const uint32_t nf = a.nframes;
        rpl_anim_free(&a);
        rpl_edit_blocks_destroy(&hl);
        cli_inputs_free(&ins);
        free(mesh_out);
        return cli_usage_error("edit", "--frame %u: %s has %u frames", ref_frame, in, nf);
    }
    const uint32_t nv = a.mesh.nverts;
    const size_t n3 = 3 * (size_t)nv;
    double t0 = cli_now();
    /* a stream's block hierarchies were collected while decoding; an animation's is built on
     * the reference frame, and adapted when asked (blocks where the adapted one wins) */
    if (!hl)
        st = rpl_edit_blocks_build(&hl, &a.mesh, a.frames, a.nframes, &hp, &d);
    else if (rpl_edit_blocks_count(hl) == 0)
        st = RPL_ERR_FORMAT; /* a decoded stream has frames, each on a hierarchy */
    if (st >= 0)
        st = rpl_editor_create(&ed, &a.mesh, a.frames, a.nframes, hl, &edp, &d);
    if (st >= 0)
        st = rpl_edit_set_create(&s);
    if (st >= 0)
        st = rpl_edit_set_load(s, ed, script, &d);
    if (st < 0)
        goto done;
    double t1 = cli_now();
    /* the output: the input's connectivity (borrowed), edited frames */
    e.mesh = a.mesh;
    e.nframes = a.nframes;
    e.frame_rate = a.frame_rate;
    e.frames = malloc(sizeof(float) * n3 * a.nframes);
    if (!e.frames) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    cli_progress pr;
    progress_begin(&pr, "edit", a.nframes, c.quiet || c.json);
    st = rpl_editor_edit_all(ed, s, e.frames, edit_progress, &pr, &d);
    progress_end(&pr);
    if (st == RPL_ERR_NONFINITE) { /* "the edits take frame F, vertex V out of ..." */
        char msg[sizeof d.message];
        snprintf(msg, sizeof msg, "%s", d.message);
        snprintf(d.message, sizeof d.message, "%.200s: %.300s", script, msg);
    }
    if (st < 0)
        goto done;
    double t2 = cli_now();
    st = save(&e, c.output, &c, to_rpl ? NULL : &wo, &d);
    if (st < 0)
        goto done;
    rpl_editor_stats es;
    rpl_editor_get_stats(ed, &es);
    const double mean_bases = (double)es.bases_used / a.nframes;
    uint32_t levels = 0, nb = 0, ng = 0, nc = 0;
    rpl_edit_blocks_get(hl, 0, NULL, &levels);
    rpl_edit_set_counts(s, &nb, &ng, &nc);
    const uint32_t nblocks = rpl_edit_blocks_count(hl);
    if (c.json) {
        json_out j;
        json_begin(&j, stdout);
        json_string(&j, "input", in);
        json_string(&j, "output", c.output);
        json_string(&j, "script", script);
        json_uint(&j, "vertices", nv);
        json_uint(&j, "frames", a.nframes);
        json_uint(&j, "levels", levels);
        json_string(&j, "hierarchy", adaptive ? "adaptive" : "static");
        json_uint(&j, "blocks", nblocks);
        json_uint(&j, "bands", nb);
        json_uint(&j, "replicator_groups", ng);
        json_uint(&j, "constraints", nc);
        json_uint(&j, "basis_smoothing", window);
        json_double(&j, "mean_bases_per_frame", mean_bases);
        json_double(&j, "pyramids_built", (double)es.pyramids_built);
        json_double(&j, "setup_seconds", t1 - t0);
        json_double(&j, "ms_per_frame", 1e3 * (t2 - t1) / a.nframes);
        json_end(&j);
    } else if (!c.quiet) {
        fprintf(stderr, "ripple edit: %s -> %s: %u frames of %u vertices, %u levels, %u "
                "hierarch%s; %u band, %u replicator, %u constraint edits; basis smoothing %u "
                "(%.2f bases per frame); %.2f ms per frame\n", in, c.output, a.nframes, nv,
                levels, nblocks, nblocks == 1 ? "y" : "ies", nb, ng, nc, window, mean_bases,
                1e3 * (t2 - t1) / a.nframes);
    }
done:
    free(mesh_out);
    cli_inputs_free(&ins);
    free(e.frames);
    rpl_edit_set_destroy(&s);
    rpl_editor_destroy(&ed);
    rpl_edit_blocks_destroy(&hl);
    rpl_anim_free(&a);
    if (st < 0)
        return cli_report("edit", st, &d);
    return EXIT_OK;
}

/* The program: `ripple edit ARGS` runs `ripple-edit ARGS` (cli/subprogram.c). */
int main(int argc, char **argv)
{
    /* Numbers in files and in output always use '.' whatever the user's locale. */
    setlocale(LC_ALL, "C");
    /* Interrupted, no temporary file or half-committed output stays (ripple's handlers do
     * not survive its exec of this program). */
    rpl_output_cleanup_on_signals();
    return cmd_edit(argc, argv);
}
