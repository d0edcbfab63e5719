/* Writes the README's example animation: a waving 64 x 64 grid (4225 vertices, 8192
 * triangles, 120 frames) as DIR/wave.pc2 + DIR/wave.obj (its connectivity); with `morph`, a
 * 64 x 96 sphere morphing into an elongated bumpy shape (synth_morph, 6050 vertices, 60
 * frames) as DIR/morph.pc2 + DIR/morph.obj, the benchmark of the time-varying hierarchy.
 * usage: make_example DIR [morph] */
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "synth.h"

int main(int argc, char **argv)
{
    if (argc < 2 || argc > 3 || (argc == 3 && strcmp(argv[2], "morph"))) {
        fprintf(stderr, "usage: make_example DIR [morph]\n");
        return 2;
    }
    const int morph = argc == 3;
    const char *name = morph ? "morph" : "wave";
    mkdir(argv[1], 0777);
    rpl_anim a;
    if ((morph ? synth_morph(&a, 64, 96, 60) : synth_grid(&a, 64, 64, 120)) < 0) {
        fprintf(stderr, "make_example: out of memory\n");
        return 3;
    }
    char path[4096];
    rpl_diag d;
    rpl_diag_clear(&d);
    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    wo.force = 1;
    wo.frame_rate = a.frame_rate;
    snprintf(path, sizeof path, "%s/%s.pc2", argv[1], name);
    int st = rpl_anim_save(&a, path, &wo, &d);
    if (st >= 0) {
        snprintf(path, sizeof path, "%s/%s.obj", argv[1], name);
        st = rpl_obj_write_mesh(path, &a.mesh, a.frames, 1, &d);
    }
    if (st < 0)
        fprintf(stderr, "make_example: %s\n", d.message[0] ? d.message : rpl_strerror(st));
    rpl_anim_free(&a);
    return st < 0 ? 1 : 0;
}
