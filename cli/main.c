/* ripple: the command-line program. Dispatches to one subcommand per file (cmd_*.c). */
#include <locale.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"

static const char usage[] =
    "usage: ripple COMMAND [OPTIONS] ...\n"
    "\n"
    "Deforming-mesh animations: one triangle connectivity, new vertex positions every frame.\n"
    "\n"
    "commands:\n"
    "  info FILE...                 counts, topology report and extent of animations\n"
    "  convert IN -o OUT            convert between OBJ (file, folder or %d pattern), PC2, MDD\n"
    "  eval ORIGINAL DECODED        rate and error of DECODED (an animation or a .rpl)\n"
    "  pyramid IN                   the multiresolution pyramid: levels, details, round trip\n"
    "  encode IN -o OUT.rpl         compress an animation into a .rpl stream\n"
    "  decode IN.rpl -o OUT         decompress a .rpl stream (to OBJ, PC2 or MDD)\n"
    "  rd IN... --rates R,.. -o RD.csv  rate-distortion curves of ripple and other codecs\n"
    "  edit IN -o OUT --script E    edit an animation or stream with a JSON edit script\n"
    "\n"
    "Run 'ripple COMMAND --help' for a command's options. Formats are chosen by extension:\n"
    ".obj (one frame, or a folder / printf pattern such as frame_%04d.obj for a sequence),\n"
    ".pc2 and .mdd (positions only; connectivity from an OBJ, see --mesh).\n"
    "\n"
    "exit codes:\n"
    "  0  success\n"
    "  1  bad input: malformed, inconsistent, non-finite or over-limit data; a .rpl stream\n"
    "     the decoder does not finish cleanly (damaged, cut, bytes after its end, over\n"
    "     --max-memory); coordinates the encoder cannot code within the asked error\n"
    "  2  bad usage: unknown command or option, missing or invalid argument, an output that\n"
    "     is one of the inputs\n"
    "  3  I/O error: a file could not be read or written (a directory where a file is\n"
    "     expected), an output exists (use --force), or memory ran out\n"
    "A failed command leaves no output, and an interrupted one removes its temporary files.\n"
    "\n"
    "  --version   print the version\n"
    "  --help      this help\n";

int main(int argc, char **argv)
{
    /* Numbers in files and in output always use '.' whatever the user's locale. */
    setlocale(LC_ALL, "C");
    /* Interrupted (Ctrl-C, kill), no temporary file or half-committed output stays. */
    rpl_output_cleanup_on_signals();
    if (argc < 2) {
        fputs(usage, stderr);
        return EXIT_USAGE;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        fputs(usage, stdout);
        return EXIT_OK;
    }
    if (!strcmp(cmd, "--version") || !strcmp(cmd, "-V")) {
        printf("ripple %s\n", rpl_version_string());
        return EXIT_OK;
    }
    if (!strcmp(cmd, "info"))
        return cmd_info(argc - 1, argv + 1);
    if (!strcmp(cmd, "convert"))
        return cmd_convert(argc - 1, argv + 1);
    if (!strcmp(cmd, "eval"))
        return cmd_eval(argc - 1, argv + 1);
    if (!strcmp(cmd, "pyramid"))
        return cmd_pyramid(argc - 1, argv + 1);
    if (!strcmp(cmd, "encode"))
        return cmd_encode(argc - 1, argv + 1);
    if (!strcmp(cmd, "decode"))
        return cmd_decode(argc - 1, argv + 1);
    if (!strcmp(cmd, "rd"))
        return cmd_rd(argc - 1, argv + 1);
    if (!strcmp(cmd, "edit")) {
#ifdef RPL_HAVE_EDIT_SCRIPT
        return cli_run_program("edit", "ripple-edit", argv + 1);
#else
        fprintf(stderr, "ripple edit: not built in (needs jansson and libpng: install "
                        "libjansson-dev and libpng-dev, then meson setup --reconfigure)\n");
        return EXIT_USAGE;
#endif
    }
    fprintf(stderr, "ripple: unknown command '%s'\n\n", cmd);
    fputs(usage, stderr);
    return EXIT_USAGE;
}
