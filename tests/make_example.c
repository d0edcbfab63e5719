/* Writes the README's example animation: a waving 64 x 64 grid (4225 vertices, 8192
 * triangles, 120 frames) as DIR/wave.pc2 + DIR/wave.obj, and DIR/wave-q10.pc2, the same
 * animation snapped to a 10-bit grid over its bounding box: a stand-in for a lossy decode,
 * so that `ripple eval` has something to measure until the codec lands.
 * usage: make_example DIR */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "synth.h"

static int save(const rpl_anim *a, const char *dir, const char *name, int with_mesh)
{
    char path[4096];
    rpl_diag d;
    rpl_diag_clear(&d);
    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    wo.force = 1;
    wo.frame_rate = a->frame_rate;
    snprintf(path, sizeof path, "%s/%s.pc2", dir, name);
    int st = rpl_anim_save(a, path, &wo, &d);
    if (st >= 0 && with_mesh) {
        snprintf(path, sizeof path, "%s/%s.obj", dir, name);
        st = rpl_obj_write_mesh(path, &a->mesh, a->frames, 1, &d);
    }
    if (st < 0)
        fprintf(stderr, "make_example: %s\n", d.message[0] ? d.message : rpl_strerror(st));
    return st;
}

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
    int st = save(&a, argv[1], "wave", 1);
    if (st >= 0) {
        size_t n = 3 * (size_t)a.mesh.nverts * a.nframes;
        float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (size_t i = 0; i < n; i++) {
            lo[i % 3] = fminf(lo[i % 3], a.frames[i]);
            hi[i % 3] = fmaxf(hi[i % 3], a.frames[i]);
        }
        for (size_t i = 0; i < n; i++) {
            double ext = (double)hi[i % 3] - lo[i % 3];
            double step = ext > 0 ? ext / 1023.0 : 1.0;
            a.frames[i] = (float)(lo[i % 3] + step * floor(((double)a.frames[i] - lo[i % 3]) / step + 0.5));
        }
        /* the quantised copy shares the mesh: ripple finds it through --mesh */
        st = save(&a, argv[1], "wave-q10", 0);
    }
    rpl_anim_free(&a);
    return st < 0 ? 1 : 0;
}
