/* Other codecs in `ripple rd`, on the same axes as ripple: command templates run through
 * /bin/sh, in the convention of the peer harness's --codec hook (../shared/bench/README.md),
 * with ripple's file formats: the input is handed over as a PC2 point cache with an OBJ
 * holding its triangles, and the decoder writes a PC2 with the input's vertex order.
 *
 * Placeholders (substituted shell-quoted; any other {NAME} is a usage error):
 *   encode: {in} (= {in_pc2}) the input as PC2, {mesh} (= {in_mesh}) its OBJ, {out} the
 *           bitstream to write, {setting} (= {rate}) the setting, {nverts}, {nframes},
 *           {orig} the input as the user named it
 *   decode: {in} the bitstream, {out} (= {out_pc2}) the PC2 to write, and {mesh},
 *           {setting}, {nverts}, {nframes}, {orig} as above
 * The size is the bitstream file's (or the sum of the files of a folder the encoder made);
 * encode and decode are timed as process wall time. The commands' standard output goes to
 * ripple's standard error (so that --json stays clean).
 *
 * Each command runs in a process group of its own, so that what it starts can be stopped
 * with it: when it outlives the codec's timeout (--codec-timeout) the whole group is
 * killed and the point is a failure; when ripple itself gets a fatal signal while a command
 * runs (rd_signals_install()), the group is killed and the work folder removed before
 * ripple ends as the signal says. */
#ifndef RPL_CLI_RD_CODEC_H
#define RPL_CLI_RD_CODEC_H

#include <stdint.h>

#include <ripple/ripple.h>

typedef struct rd_codec {
    char name[64];
    char *encode; /* malloc'd templates */
    char *decode;
    double timeout; /* seconds each command may run, 0: no limit */
} rd_codec;

/** Parses --codec NAME=CMD (value): CMD holding a '{' is the encode template (its decode
 * template comes from --codec-decode), else the short form `CMD encode {in} {out} --bpvf
 * {setting}` / `CMD decode {in} {out}`. Returns 0, or -1 after a usage error naming the
 * option. */
int rd_codec_parse(rd_codec *c, const char *value);

/** --codec-decode NAME=TEMPLATE for the codec of that name among n. 0 or -1 (usage error). */
int rd_codec_parse_decode(rd_codec *c, int n, const char *value);

/** Checks that every codec has both templates and that they use known placeholders only:
 * 0, or -1 after a usage error. */
int rd_codec_check(const rd_codec *c, int n);

void rd_codec_free(rd_codec *c, int n);

/** One run's files: a private temporary folder holding the input as PC2 + OBJ. */
typedef struct rd_workdir {
    char *dir, *in_pc2, *in_obj, *out, *out_pc2;
} rd_workdir;

/** Makes the fatal signals (SIGHUP, SIGINT, SIGQUIT, SIGTERM) kill the running command's
 * process group and remove the open work folder's files, then go on to the handler that was
 * installed before (rpl_output_cleanup_on_signals()'s, which ends the process as the signal
 * would). Signals the process ignores stay ignored. Call once, after
 * rpl_output_cleanup_on_signals(), before any thread is created. */
void rd_signals_install(void);

/** Creates the folder and writes a into it. RPL_OK or an error with d filled. At most one
 * work folder is open at a time (the signal handler knows it). */
int rd_workdir_open(rd_workdir *w, const rpl_anim *a, rpl_diag *d);

/** Removes every file of the folder and the folder; the signal handler forgets it. */
void rd_workdir_close(rd_workdir *w);

/** What one external point measured. */
typedef struct rd_ext_point {
    uint64_t bytes;
    double enc_s, dec_s;
    rpl_metrics_result m;
} rd_ext_point;

/** Encodes a at setting with codec c, decodes, and measures the decoded PC2 against a.
 * orig: the input's name for {orig}. RPL_OK; RPL_ERR_FORMAT when a command fails, outlives
 * c->timeout or writes nothing (d names the codec, the setting and the command),
 * RPL_ERR_MISMATCH when the
 * decoded animation does not match a's counts; the reader's and metrics' errors. */
int rd_codec_run(const rd_codec *c, const char *setting, const rpl_anim *a, const char *orig,
                 const rd_workdir *w, const rpl_limits *limits, rd_ext_point *p, rpl_diag *d);

#endif
