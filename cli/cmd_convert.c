/* ripple convert: streams an animation from one format to another, frame by frame. */
#include <stdlib.h>
#include <string.h>

#include "inputs.h"
#include "json.h"
#include "options.h"
#include "progress.h"

static const char convert_help[] =
    "usage: ripple convert [OPTIONS] IN -o OUT\n"
    "\n"
    "Converts between OBJ (one file; a folder of .obj frames; a printf pattern such as\n"
    "frame_%04d.obj), PC2 and MDD, frame by frame. The output format follows OUT: a .pc2 or\n"
    ".mdd file (its connectivity is written beside it as the .obj of the same base name, so\n"
    "ripple finds it again), a .obj file for a one-frame animation, or a pattern / existing\n"
    "folder for an OBJ sequence (frames numbered from 0). Outputs are written to temporary\n"
    "files and renamed when complete; existing outputs are kept unless --force.\n"
    "\n"
    "options:\n" CLI_COMMON_HELP
    "  --no-mesh           do not write the connectivity .obj beside a .pc2 / .mdd output\n"
    "  --fps R             frame rate to record in the output (default: the input's, else 25\n"
    "                      for MDD times)\n";

enum { OPT_NO_MESH = OPT_FIRST_LOCAL, OPT_FPS };

int cmd_convert(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_COMMON_LONGOPTS,
        {"no-mesh", no_argument, NULL, OPT_NO_MESH},
        {"fps", required_argument, NULL, OPT_FPS},
        {NULL, 0, NULL, 0}};
    cli_common c;
    cli_common_init(&c);
    int opt, no_mesh = 0;
    double fps = 0;
    optind = 1;
    while ((opt = getopt_long(argc, argv, CLI_COMMON_SHORTOPTS, longopts, NULL)) != -1) {
        if (opt == 'h') {
            fputs(convert_help, stdout);
            return EXIT_OK;
        }
        if (opt == OPT_NO_MESH) {
            no_mesh = 1;
            continue;
        }
        if (opt == OPT_FPS) {
            char *end;
            fps = strtod(optarg, &end);
            if (*end || !(fps > 0) || fps > 1e6)
                return cli_usage_error("convert", "--fps needs a positive number, not '%s'",
                                       optarg);
            continue;
        }
        int k = cli_common_option(&c, "convert", opt, optarg);
        if (k < 0)
            return EXIT_USAGE;
        if (k == 0)
            return cli_usage_error("convert", "unexpected option");
    }
    if (optind >= argc)
        return cli_usage_error("convert", "no input file");
    if (argc - optind > 1)
        return cli_usage_error("convert", "one input only (got %d)", argc - optind);
    if (!c.output)
        return cli_usage_error("convert", "no output: give -o OUT");
    const char *in = argv[optind];

    rpl_diag d;
    rpl_diag_clear(&d);
    rpl_read_opts ro = cli_read_opts(&c);
    rpl_reader *r = NULL;
    rpl_writer *w = NULL;
    float *xyz = NULL;
    char *mesh_out = NULL;
    int st = rpl_reader_open(&r, in, &ro, &d);
    if (st < 0)
        return cli_report("convert", st, &d);
    const rpl_mesh *m = rpl_reader_mesh(r);
    rpl_anim_info info;
    rpl_reader_info(r, &info);

    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    wo.format = RPL_FORMAT_AUTO;
    wo.force = c.force;
    wo.nframes = info.nframes;
    wo.frame_rate = fps > 0 ? fps : info.frame_rate;
    wo.start_time = info.start_time;
    /* A cache holds positions only: its connectivity goes beside it, committed with it (so
     * that a failure leaves neither), unless that file is the input's own connectivity. */
    if (cli_cache_output(c.output) && !no_mesh) {
        if (!(mesh_out = cli_sibling_obj(c.output))) {
            st = RPL_ERR_NOMEM;
            goto fail;
        }
        if (!cli_same_file(mesh_out, info.mesh_path))
            wo.mesh_path = mesh_out;
    }
    cli_inputs ins;
    memset(&ins, 0, sizeof ins);
    st = cli_inputs_add_reader(&ins, r);
    if (st >= 0)
        st = cli_inputs_check_anim(&ins, c.output, &wo, &d);
    cli_inputs_free(&ins);
    if (st < 0)
        goto fail;
    xyz = malloc(sizeof(float) * 3 * (size_t)(m->nverts ? m->nverts : 1));
    if (!xyz) {
        st = RPL_ERR_NOMEM;
        goto fail;
    }
    st = rpl_writer_open(&w, c.output, m, &wo, &d);
    if (st < 0)
        goto fail;
    cli_progress pr;
    progress_begin(&pr, "convert", info.nframes, c.quiet);
    uint32_t f = 0;
    while ((st = rpl_reader_read_frame(r, xyz, &d)) == RPL_OK) {
        st = rpl_writer_write_frame(w, xyz, &d);
        if (st < 0)
            break;
        progress_update(&pr, ++f);
    }
    progress_end(&pr);
    if (st < 0)
        goto fail;
    st = rpl_writer_commit(&w, &d);
    if (st < 0)
        goto fail;
    if (c.json) {
        json_out j;
        json_begin(&j, stdout);
        json_string(&j, "input", in);
        json_string(&j, "output", c.output);
        if (mesh_out)
            json_string(&j, "mesh", mesh_out);
        json_uint(&j, "vertices", m->nverts);
        json_uint(&j, "triangles", m->ntris);
        json_uint(&j, "frames", f);
        json_end(&j);
    } else if (!c.quiet) {
        fprintf(stderr, "ripple convert: %s -> %s: %u frames of %u vertices", in, c.output, f,
                m->nverts);
        if (mesh_out)
            fprintf(stderr, " (connectivity in %s)", mesh_out);
        fprintf(stderr, "\n");
    }
    free(xyz);
    free(mesh_out);
    rpl_reader_close(&r);
    return EXIT_OK;
fail:
    rpl_writer_abort(&w);
    free(xyz);
    free(mesh_out);
    rpl_reader_close(&r);
    return cli_report("convert", st, &d);
}
