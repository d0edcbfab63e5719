/* ripple pyramid: builds the multilevel hierarchy and the mesh pyramid of an animation on one
 * reference frame, analyses and resynthesises every frame in both modes, and reports each
 * level: counts, topology, triangle shape, detail sizes, reconstruction error and timings. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/pyramid.h"
#include "encode/adapt.h"
#include "encode/analysis.h"
#include "encode/decimate.h"
#include "inputs.h"
#include "json.h"
#include "options.h"
#include "progress.h"

static const char pyramid_help[] =
    "usage: ripple pyramid [OPTIONS] IN\n"
    "\n"
    "Builds the multilevel hierarchy of IN on one reference frame (greedy edge contraction with\n"
    "subset placement), the relaxation operator and local frames of every level, then analyses\n"
    "and resynthesises every frame in wavelet mode (details for removed vertices only) and in\n"
    "editing mode (smoothing on, a detail for every vertex). Prints per level: vertices,\n"
    "triangles, Euler characteristic, boundary loops, the worst triangle aspect ratio\n"
    "(circumradius / (2 inradius), 1 for equilateral), the RMS of the normal and tangential\n"
    "detail components, and the reconstruction error of each mode (max over vertices and\n"
    "frames, relative to the bounding-box diagonal), with timings. Definitions:\n"
    "docs/pyramid.md.\n"
    "\n"
    "options:\n" CLI_COMMON_HELP
    "  --frame F           reference frame for the hierarchy and the weights (default 0)\n"
    "  --hierarchy H       static (default: decimated on frame F) or adaptive (decimated on\n"
    "                      frame 0, then adapted to every frame up to F by swaps and\n"
    "                      teleports, as the encoder's --hierarchy adaptive does; reports the\n"
    "                      quadric error on frame F of both and the operations applied)\n"
    "  --teleport on|off   with --hierarchy adaptive: vertex teleportation (default on)\n"
    "  --ratio R           fraction of each level's vertices removed per level, in (0, 1)\n"
    "                      (default 0.75)\n"
    "  --min-vertices N    stop before a level would have fewer vertices (default 32)\n"
    "  --export-level K    write level K (0 = input) at the reference frame as an OBJ (-o)\n";

enum { OPT_FRAME = OPT_FIRST_LOCAL, OPT_RATIO, OPT_MIN_VERTICES, OPT_EXPORT_LEVEL, OPT_HIER,
       OPT_TELEPORT };

typedef struct level_stats {
    double worst_aspect;
    double sum_n2[2], sum_t2[2]; /* per mode: squared normal / tangential components */
    uint64_t count[2];           /* details per mode */
} level_stats;

/* circumradius / (2 inradius) = abc (a+b+c) / (8 area^2 * 2) ... computed from edge lengths:
 * R = abc / (4A), r = 2A / (a+b+c), R / (2r) = abc (a+b+c) / (16 A^2). 1 for equilateral,
 * infinite for a degenerate triangle. */
static double aspect_ratio(const float *p0, const float *p1, const float *p2)
{
    double e[3][3], l[3];
    for (int c = 0; c < 3; c++) {
        e[0][c] = (double)p1[c] - p0[c];
        e[1][c] = (double)p2[c] - p1[c];
        e[2][c] = (double)p0[c] - p2[c];
    }
    for (int i = 0; i < 3; i++)
        l[i] = sqrt(e[i][0] * e[i][0] + e[i][1] * e[i][1] + e[i][2] * e[i][2]);
    double cx = e[0][1] * e[2][2] - e[0][2] * e[2][1];
    double cy = e[0][2] * e[2][0] - e[0][0] * e[2][2];
    double cz = e[0][0] * e[2][1] - e[0][1] * e[2][0];
    double a2 = 0.25 * (cx * cx + cy * cy + cz * cz); /* area squared */
    if (!(a2 > 0))
        return INFINITY;
    return l[0] * l[1] * l[2] * (l[0] + l[1] + l[2]) / (16.0 * a2);
}

static int export_level(const rpl_hierarchy *h, uint32_t k, const float *ref, const char *path,
                        int force, rpl_diag *d)
{
    const rpl_level *L = &h->levels[k];
    float *xyz = malloc(sizeof(float) * 3 * (L->nverts ? L->nverts : 1));
    if (!xyz)
        return RPL_ERR_NOMEM;
    for (uint32_t v = 0; v < L->nverts; v++)
        memcpy(xyz + 3 * (size_t)v, ref + 3 * (size_t)L->vid[v], 3 * sizeof(float));
    rpl_mesh m;
    memset(&m, 0, sizeof m);
    m.nverts = L->nverts;
    m.ntris = L->ntris;
    m.tris = L->tris;
    m.npolys = L->ntris;
    int st = rpl_obj_write_mesh(path, &m, xyz, force, d);
    free(xyz);
    return st;
}

typedef struct run_result {
    double t_hier, t_pyr, t_an[2], t_syn[2];
    double max_err[2]; /* absolute */
    double lo[3], hi[3];
    uint32_t frames;
} run_result;

/* Pass over every frame: analyse and resynthesise in both modes, gather statistics. */
static int run_frames(rpl_reader *r, const rpl_pyramid *p, rpl_pyramid_work *w, level_stats *ls,
                      run_result *res, int quiet, rpl_diag *d)
{
    const rpl_hierarchy *h = p->h;
    const uint32_t nv = h->levels[0].nverts, nl = h->nlevels;
    size_t ncoef = rpl_pyramid_ncoef(p, RPL_MODE_EDITING); /* the larger of the two */
    float *xyz = malloc(sizeof(float) * 3 * (nv ? nv : 1));
    double *coef = malloc(sizeof(double) * 3 * (ncoef ? ncoef : 1));
    double *out = malloc(sizeof(double) * 3 * (nv ? nv : 1));
    if (!xyz || !coef || !out) {
        free(xyz);
        free(coef);
        free(out);
        return RPL_ERR_NOMEM;
    }
    rpl_anim_info info;
    rpl_reader_info(r, &info);
    cli_progress pr;
    progress_begin(&pr, "pyramid", info.nframes, quiet);
    int st;
    for (int k = 0; k < 3; k++) {
        res->lo[k] = DBL_MAX;
        res->hi[k] = -DBL_MAX;
    }
    while ((st = rpl_reader_read_frame(r, xyz, d)) == RPL_OK) {
        for (uint32_t v = 0; v < 3 * nv; v++) {
            if (xyz[v] < res->lo[v % 3])
                res->lo[v % 3] = xyz[v];
            if (xyz[v] > res->hi[v % 3])
                res->hi[v % 3] = xyz[v];
        }
        for (int m = 0; m < 2; m++) {
            rpl_pyramid_mode mode = m ? RPL_MODE_EDITING : RPL_MODE_WAVELET;
            double t0 = cli_now();
            rpl_pyramid_analyze(p, w, mode, xyz, coef, NULL);
            double t1 = cli_now();
            rpl_pyramid_synthesize(p, w, mode, coef, out);
            double t2 = cli_now();
            res->t_an[m] += t1 - t0;
            res->t_syn[m] += t2 - t1;
            for (uint32_t v = 0; v < nv; v++) {
                double dx = out[3 * v] - xyz[3 * v], dy = out[3 * v + 1] - xyz[3 * v + 1],
                       dz = out[3 * v + 2] - xyz[3 * v + 2];
                double e = sqrt(dx * dx + dy * dy + dz * dz);
                if (!(e <= res->max_err[m]))
                    res->max_err[m] = e; /* NaN propagates: a broken synthesis shows */
            }
            for (uint32_t k = 0; k + 1 < nl; k++) {
                size_t off = rpl_pyramid_coef_offset(p, mode, k);
                size_t cnt = m ? h->levels[k].nverts : p->nodd[k];
                const double *c = coef + 3 * off;
                for (size_t i = 0; i < cnt; i++) {
                    ls[k].sum_n2[m] += c[3 * i] * c[3 * i];
                    ls[k].sum_t2[m] += c[3 * i + 1] * c[3 * i + 1] + c[3 * i + 2] * c[3 * i + 2];
                }
                ls[k].count[m] += cnt;
            }
        }
        progress_update(&pr, ++res->frames);
    }
    progress_end(&pr);
    free(xyz);
    free(coef);
    free(out);
    return st == RPL_END ? RPL_OK : st;
}

static double rms(double sum, uint64_t n) { return n ? sqrt(sum / (double)n) : 0.0; }

int cmd_pyramid(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_COMMON_LONGOPTS,
        {"frame", required_argument, NULL, OPT_FRAME},
        {"ratio", required_argument, NULL, OPT_RATIO},
        {"min-vertices", required_argument, NULL, OPT_MIN_VERTICES},
        {"export-level", required_argument, NULL, OPT_EXPORT_LEVEL},
        {"hierarchy", required_argument, NULL, OPT_HIER},
        {"teleport", required_argument, NULL, OPT_TELEPORT},
        {NULL, 0, NULL, 0}};
    cli_common c;
    cli_common_init(&c);
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    uint32_t ref_frame = 0, export_k = 0;
    int do_export = 0, adaptive = 0, teleport = 1, opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, CLI_COMMON_SHORTOPTS, longopts, NULL)) != -1) {
        switch (opt) {
        case 'h': fputs(pyramid_help, stdout); return EXIT_OK;
        case OPT_FRAME:
            if (cli_parse_u32(optarg, &ref_frame))
                return cli_usage_error("pyramid", "--frame needs a frame number, not '%s'", optarg);
            continue;
        case OPT_RATIO:
            if (cli_parse_ratio("pyramid", optarg, &dp.remove_fraction))
                return EXIT_USAGE;
            continue;
        case OPT_MIN_VERTICES:
            if (cli_parse_min_vertices("pyramid", optarg, &dp.min_vertices))
                return EXIT_USAGE;
            continue;
        case OPT_HIER:
            if (strcmp(optarg, "static") && strcmp(optarg, "adaptive"))
                return cli_usage_error("pyramid", "--hierarchy is static or adaptive, not '%s'",
                                       optarg);
            adaptive = !strcmp(optarg, "adaptive");
            continue;
        case OPT_TELEPORT:
            if (strcmp(optarg, "on") && strcmp(optarg, "off"))
                return cli_usage_error("pyramid", "--teleport is on or off, not '%s'", optarg);
            teleport = !strcmp(optarg, "on");
            continue;
        case OPT_EXPORT_LEVEL:
            if (cli_parse_u32(optarg, &export_k))
                return cli_usage_error("pyramid", "--export-level needs a level number, not '%s'",
                                       optarg);
            do_export = 1;
            continue;
        default: break;
        }
        int k = cli_common_option(&c, "pyramid", opt, optarg);
        if (k < 0)
            return EXIT_USAGE;
        if (k == 0)
            return cli_usage_error("pyramid", "unexpected option");
    }
    if (argc - optind != 1)
        return cli_usage_error("pyramid", "needs one input animation (got %d)", argc - optind);
    if (do_export && !c.output)
        return cli_usage_error("pyramid", "--export-level needs -o level.obj");
    if (c.output && !do_export)
        return cli_usage_error("pyramid", "-o is only used with --export-level");
    const char *in = argv[optind];

    rpl_diag d;
    rpl_diag_clear(&d);
    rpl_read_opts ro = cli_read_opts(&c);
    rpl_reader *r = NULL;
    rpl_hierarchy h;
    rpl_pyramid p;
    rpl_pyramid_work w;
    memset(&h, 0, sizeof h);
    memset(&p, 0, sizeof p);
    memset(&w, 0, sizeof w);
    float *ref = NULL;
    level_stats *ls = NULL;
    run_result res;
    memset(&res, 0, sizeof res);
    const char *outs[] = {c.output}; /* --export-level's */
    int st = cli_open_checked(&r, in, &ro, outs, 1, &d);
    if (st < 0)
        return cli_report("pyramid", st, &d);
    const rpl_mesh *m = rpl_reader_mesh(r);
    rpl_anim_info info;
    rpl_reader_info(r, &info);
    if (ref_frame >= info.nframes) {
        rpl_reader_close(&r);
        return cli_usage_error("pyramid", "--frame %u: %s has %u frames", ref_frame, in,
                               info.nframes);
    }
    ref = malloc(sizeof(float) * 3 * (m->nverts ? m->nverts : 1));
    if (!ref) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    double t0 = 0, t1 = 0;
    rpl_decimate_stats ds;
    rpl_adapt_stats as;
    memset(&as, 0, sizeof as);
    double err_static = 0, err_adapted = 0;
    if (!adaptive) {
        for (uint32_t f = 0; f <= ref_frame && st >= 0; f++)
            st = rpl_reader_read_frame(r, ref, &d);
        if (st < 0)
            goto done;
        t0 = cli_now();
        st = rpl_decimate(&h, m->tris, m->ntris, m->nverts, ref, &dp, &ds, &d);
        if (st < 0)
            goto done;
        t1 = cli_now();
    } else {
        /* the encoder's adaptation: decimate on frame 0, adapt frame by frame up to F */
        if ((st = rpl_reader_read_frame(r, ref, &d)) < 0)
            goto done;
        t0 = cli_now();
        rpl_hierarchy h0;
        if ((st = rpl_decimate(&h0, m->tris, m->ntris, m->nverts, ref, &dp, &ds, &d)) < 0)
            goto done;
        rpl_adapt_params ap;
        rpl_adapt_default_params(&ap);
        ap.teleport = teleport;
        rpl_adapter *ad = NULL;
        st = rpl_adapter_create(&ad, &h0, m->tris, m->ntris, m->nverts, ref, &dp, &ap, &d);
        for (uint32_t f = 1; f <= ref_frame && st >= 0; f++)
            if ((st = rpl_reader_read_frame(r, ref, &d)) >= 0)
                st = rpl_adapter_improve(ad, ref, &as);
        if (st >= 0)
            st = rpl_adapter_get(ad, &h, &d);
        if (st >= 0)
            st = rpl_adapter_error(ad, &h0, ref, &err_static);
        if (st >= 0)
            st = rpl_adapter_error(ad, &h, ref, &err_adapted);
        rpl_adapter_free(ad);
        rpl_hierarchy_free(&h0);
        if (st < 0)
            goto done;
        t1 = cli_now();
    }
    st = rpl_pyramid_build(&p, NULL, &h, ref, NULL);
    if (st >= 0)
        st = rpl_pyramid_work_init(&w, NULL, &p);
    if (st < 0)
        goto done;
    res.t_hier = t1 - t0;
    res.t_pyr = cli_now() - t1;
    if (do_export) {
        if (export_k >= h.nlevels) {
            st = RPL_ERR_INVALID_ARG;
            snprintf(d.message, sizeof d.message, "--export-level %u: the hierarchy has levels "
                     "0..%u", export_k, h.nlevels - 1);
            goto done;
        }
        st = export_level(&h, export_k, ref, c.output, c.force, &d);
        if (st < 0)
            goto done;
    }
    ls = calloc(h.nlevels, sizeof *ls);
    if (!ls) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    for (uint32_t k = 0; k < h.nlevels; k++) {
        const rpl_level *L = &h.levels[k];
        ls[k].worst_aspect = 1.0;
        for (uint32_t t = 0; t < L->ntris; t++) {
            const uint32_t *tv = L->tris + 3 * (size_t)t;
            double a = aspect_ratio(ref + 3 * (size_t)L->vid[tv[0]], ref + 3 * (size_t)L->vid[tv[1]],
                                    ref + 3 * (size_t)L->vid[tv[2]]);
            if (!(a <= ls[k].worst_aspect))
                ls[k].worst_aspect = a;
        }
    }
    st = rpl_reader_rewind(r, &d);
    if (st >= 0)
        st = run_frames(r, &p, &w, ls, &res, c.quiet, &d);
    if (st < 0)
        goto done;

    double diag = 0;
    for (int k = 0; k < 3; k++)
        diag += (res.hi[k] - res.lo[k]) * (res.hi[k] - res.lo[k]);
    diag = sqrt(diag);
    double rel[2];
    for (int mo = 0; mo < 2; mo++)
        rel[mo] = diag > 0 ? res.max_err[mo] / diag : res.max_err[mo];
    double vf = (double)m->nverts * res.frames;
    if (c.json) {
        json_out j;
        json_begin(&j, stdout);
        json_string(&j, "file", in);
        json_uint(&j, "frames", res.frames);
        json_uint(&j, "reference_frame", ref_frame);
        json_double(&j, "ratio", dp.remove_fraction);
        json_key_array(&j, "levels");
        for (uint32_t k = 0; k < h.nlevels; k++) {
            const rpl_mesh_report *rep = &p.topo[k].report;
            json_object_in_array(&j);
            json_uint(&j, "vertices", h.levels[k].nverts);
            json_uint(&j, "triangles", h.levels[k].ntris);
            json_int(&j, "euler", rep->euler);
            json_uint(&j, "boundary_loops", rep->boundary_loops);
            json_double(&j, "worst_aspect", ls[k].worst_aspect);
            json_uint(&j, "odd", k + 1 < h.nlevels ? p.nodd[k] : 0);
            json_double(&j, "detail_rms_normal", rms(ls[k].sum_n2[0], ls[k].count[0]));
            json_double(&j, "detail_rms_tangent", rms(ls[k].sum_t2[0], ls[k].count[0]));
            json_double(&j, "editing_detail_rms_normal", rms(ls[k].sum_n2[1], ls[k].count[1]));
            json_double(&j, "editing_detail_rms_tangent", rms(ls[k].sum_t2[1], ls[k].count[1]));
            json_close_object(&j);
        }
        json_close_array(&j);
        json_key_object(&j, "reconstruction_error");
        json_double(&j, "wavelet", rel[0]);
        json_double(&j, "editing", rel[1]);
        json_close_object(&j);
        json_key_object(&j, "seconds");
        json_double(&j, "hierarchy", res.t_hier);
        json_double(&j, "operators", res.t_pyr);
        json_double(&j, "analysis_wavelet", res.t_an[0]);
        json_double(&j, "synthesis_wavelet", res.t_syn[0]);
        json_double(&j, "analysis_editing", res.t_an[1]);
        json_double(&j, "synthesis_editing", res.t_syn[1]);
        json_close_object(&j);
        json_uint(&j, "locked_vertices", ds.locked_vertices);
        json_string(&j, "hierarchy", adaptive ? "adaptive" : "static");
        if (adaptive) {
            json_key_object(&j, "adaptation");
            json_uint(&j, "swaps", as.swaps);
            json_uint(&j, "rep_changes", as.rep_changes);
            json_uint(&j, "teleports", as.teleports);
            json_double(&j, "quadric_error_static", err_static);
            json_double(&j, "quadric_error_adapted", err_adapted);
            json_close_object(&j);
        }
        json_end(&j);
    } else if (!c.quiet) {
        if (adaptive)
            printf("%s: %u vertices, %u frames, hierarchy decimated on frame 0 (ratio %g) and "
                   "adapted to frames 1..%u: %u levels\n"
                   "  adaptation: %llu swaps, %llu representative changes, %llu teleports; "
                   "quadric error on frame %u: static %.6g, adapted %.6g (x%.3f)\n",
                   in, m->nverts, res.frames, dp.remove_fraction, ref_frame, h.nlevels,
                   (unsigned long long)as.swaps, (unsigned long long)as.rep_changes,
                   (unsigned long long)as.teleports, ref_frame, err_static, err_adapted,
                   err_static > 0 ? err_adapted / err_static : 1.0);
        else
            printf("%s: %u vertices, %u frames, hierarchy on frame %u (ratio %g): %u levels\n",
                   in, m->nverts, res.frames, ref_frame, dp.remove_fraction, h.nlevels);
        printf("  level  vertices  triangles  euler  loops  worst aspect   wavelet details "
               "(rms n / t)      editing details (rms n / t)\n");
        for (uint32_t k = 0; k < h.nlevels; k++) {
            const rpl_mesh_report *rep = &p.topo[k].report;
            printf("  %5u  %8u  %9u  %5lld  %5u  %12.4g", k, h.levels[k].nverts,
                   h.levels[k].ntris, (long long)rep->euler, rep->boundary_loops,
                   ls[k].worst_aspect);
            if (k + 1 < h.nlevels)
                printf("   %6u: %.3e / %.3e   %.3e / %.3e\n", p.nodd[k],
                       rms(ls[k].sum_n2[0], ls[k].count[0]), rms(ls[k].sum_t2[0], ls[k].count[0]),
                       rms(ls[k].sum_n2[1], ls[k].count[1]), rms(ls[k].sum_t2[1], ls[k].count[1]));
            else
                printf("   (coarsest: positions)\n");
        }
        printf("  reconstruction error (max, of the diagonal %.6g): wavelet %.3e, editing %.3e\n",
               diag, rel[0], rel[1]);
        printf("  time: hierarchy %.3f s, operators %.3f s; per frame analysis / synthesis: "
               "wavelet %.2f / %.2f ms, editing %.2f / %.2f ms\n",
               res.t_hier, res.t_pyr, 1e3 * res.t_an[0] / res.frames,
               1e3 * res.t_syn[0] / res.frames, 1e3 * res.t_an[1] / res.frames,
               1e3 * res.t_syn[1] / res.frames);
        printf("  synthesis throughput: wavelet %.3g, editing %.3g vertices/s\n",
               vf / res.t_syn[0], vf / res.t_syn[1]);
        if (do_export)
            printf("  level %u written to %s\n", export_k, c.output);
    }
done:
    free(ls);
    free(ref);
    rpl_pyramid_work_free(&w);
    rpl_pyramid_free(&p);
    rpl_hierarchy_free(&h);
    rpl_reader_close(&r);
    if (st < 0)
        return cli_report("pyramid", st, &d);
    return EXIT_OK;
}
