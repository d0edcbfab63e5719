/* Writes the README's example animation: a waving 64 x 64 grid (4225 vertices, 8192
 * triangles, 120 frames) as DIR/wave.pc2 + DIR/wave.obj (its connectivity).
 * usage: make_example DIR */
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "synth.h"

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: make_example DIR\n");
        return 2;
    }
    mkdir(argv[1], 0777);
    rpl_anim a;
    if (synth_grid(&a, 64, 64, 120) < 0) {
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
    snprintf(path, sizeof path, "%s/wave.pc2", argv[1]);
    int st = rpl_anim_save(&a, path, &wo, &d);
    if (st >= 0) {
        snprintf(path, sizeof path, "%s/wave.obj", argv[1]);
        st = rpl_obj_write_mesh(path, &a.mesh, a.frames, 1, &d);
    }
    if (st < 0)
        fprintf(stderr, "make_example: %s\n", d.message[0] ? d.message : rpl_strerror(st));
    rpl_anim_free(&a);
    return st < 0 ? 1 : 0;
}
