/* Editing speed (docs/editing.md, "Speed"): applying an edit set to one frame without basis
 * smoothing (the interactive case: the frame's pyramid is already built), median of REPS
 * runs; then the same frame with a pyramid built for it and with basis smoothing.
 * usage: bench_edit [ANIM] [REPS]   (no ANIM: a synthetic 100 x 100 grid, 10201 vertices) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_time.h"
#include "edit/engine.h"
#include "edit/region.h"
#include "encode/decimate.h"
#include "synth.h"

int main(int argc, char **argv)
{
    rpl_anim a;
    rpl_diag d;
    rpl_diag_clear(&d);
    const int reps = argc > 2 ? atoi(argv[2]) : 50;
    if (argc > 1 && strcmp(argv[1], "-")) {
        if (rpl_anim_load(&a, argv[1], NULL, &d)) {
            fprintf(stderr, "bench_edit: %s\n", d.message);
            return 1;
        }
    } else if (synth_grid(&a, 100, 100, 12)) {
        return 1;
    }
    const uint32_t nv = a.mesh.nverts, f = a.nframes / 2;
    rpl_hierarchy h;
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    if (rpl_decimate(&h, a.mesh.tris, a.mesh.ntris, nv, a.frames, &dp, NULL, &d)) {
        fprintf(stderr, "bench_edit: %s\n", d.message);
        return 1;
    }
    rpl_edit_block blk = {0, &h};
    rpl_edit_pyramids b, bf;
    rpl_edit_engine ed, edf;
    /* one pyramid for the sequence (interactive editing), and one per frame */
    if (rpl_edit_pyramids_init(&b, &blk, 1, 0, a.frames, nv, a.nframes, 2, NULL) ||
        rpl_edit_pyramids_init(&bf, &blk, 1, 1, a.frames, nv, a.nframes, 8, NULL) ||
        rpl_edit_engine_init(&ed, &a.mesh, a.frames, a.nframes, rpl_edit_pyramids_provider(&b)) ||
        rpl_edit_engine_init(&edf, &a.mesh, a.frames, a.nframes, rpl_edit_pyramids_provider(&bf)))
        return 1;
    uint32_t top;
    rpl_edit_engine_top_level(&ed, 0, &top, &d);
    /* the edit set: band gains on every detail level, two drags, a brush, two constraints */
    rpl_edit_set s;
    rpl_edit_set_init(&s);
    double gains[32];
    for (uint32_t k = 0; k < 32; k++)
        gains[k] = k == 0 ? 0.5 : 1.2;
    rpl_edit_band band = {top, gains, gains, {0, NULL, NULL}};
    rpl_edit_set_add_band(&s, &band);
    const double off[3] = {0, 0, 0.05};
    rpl_edit_group g;
    for (int i = 0; i < 2; i++) {
        if (rpl_edit_engine_drag(&ed, 0, nv / 3 + 97 * (uint32_t)i, i ? top : top / 2, off, &g, &d))
            return 1;
        rpl_edit_set_add_group(&s, &g);
        rpl_edit_group_free(&g);
    }
    rpl_edit_region r;
    if (rpl_edit_region_planar(&r, &ed, 0, nv / 2, 0.15, &d))
        return 1;
    double *disp = malloc(sizeof(double) * 3 * (r.n ? r.n : 1));
    for (uint32_t i = 0; i < r.n; i++)
        for (int c = 0; c < 3; c++)
            disp[3 * i + c] = 0.02 * rpl_edit_falloff_eval(RPL_FALLOFF_SMOOTH, r.st[2 * i],
                                                           r.st[2 * i + 1]) * r.normal[3 * i + c];
    rpl_edit_engine_group_from_global(&ed, 0, 1, r.vert, r.n, disp, &g);
    rpl_edit_set_add_group(&s, &g);
    rpl_edit_group_free(&g);
    for (int i = 0; i < 2; i++) {
        rpl_edit_constraint c;
        memset(&c, 0, sizeof c);
        c.vertex = i ? nv - 1 : 0;
        c.level = top;
        c.weight = 1;
        memcpy(c.target, a.frames + 3 * (size_t)c.vertex, sizeof c.target);
        rpl_edit_set_add_constraint(&s, &c);
    }
    double *out = malloc(sizeof(double) * 3 * nv);
    double *t = malloc(sizeof(double) * (size_t)reps);
    const rpl_pyramid *p;
    uint64_t id;
    b.params.wavelet_only = 0;
    rpl_edit_pyramids_provider(&b).get(&b, f, &p, &id, &d);
    rpl_edit_engine_apply(&ed, &s, f, p, id, out, &d); /* warm-up: sizes the work once */
    for (int i = 0; i < reps; i++) {
        double t0 = now_s();
        rpl_edit_engine_apply(&ed, &s, f, p, id, out, &d);
        t[i] = now_s() - t0;
    }
    const double apply_ms = 1e3 * median(t, reps);
    /* a pyramid built for the frame (basis per frame, nothing cached) */
    for (int i = 0; i < reps; i++) {
        uint32_t ff = (uint32_t)i % a.nframes, used;
        double t0 = now_s();
        rpl_edit_engine_frame(&edf, &s, ff, 0, out, &used, &d);
        t[i] = now_s() - t0;
    }
    const double build_ms = 1e3 * median(t, reps);
    /* basis smoothing over 2 frames on each side, pyramids cached as in ripple edit */
    rpl_edit_pyramids_free(&bf);
    rpl_edit_engine_free(&edf);
    rpl_edit_pyramids_init(&bf, &blk, 1, 1, a.frames, nv, a.nframes, 6, NULL);
    rpl_edit_engine_init(&edf, &a.mesh, a.frames, a.nframes, rpl_edit_pyramids_provider(&bf));
    const int nsm = (int)a.nframes;
    double *ts = malloc(sizeof(double) * a.nframes);
    double bases = 0;
    for (int i = 0; i < nsm; i++) {
        uint32_t used;
        double t0 = now_s();
        rpl_edit_engine_frame(&edf, &s, (uint32_t)i, 2, out, &used, &d);
        ts[i] = now_s() - t0;
        bases += used;
    }
    const double smooth_ms = 1e3 * median(ts, nsm);
    printf("bench_edit: %u vertices, %u levels, %u replicators in %u groups, %u constraints\n",
           nv, h.nlevels, s.groups[0].nrep + s.groups[1].nrep + s.groups[2].nrep, s.ngroups,
           s.ncons);
    printf("  apply (frame %u, its pyramid built):     median %.2f ms of %d\n", f, apply_ms, reps);
    printf("  apply with a pyramid built per frame:    median %.2f ms\n", build_ms);
    printf("  basis smoothing W=2 (cached pyramids):   median %.2f ms per frame, %.2f bases\n",
           smooth_ms, bases / nsm);
    free(ts);
    free(t);
    free(out);
    free(disp);
    rpl_edit_region_free(&r);
    rpl_edit_set_free(&s);
    rpl_edit_engine_free(&ed);
    rpl_edit_engine_free(&edf);
    rpl_edit_pyramids_free(&b);
    rpl_edit_pyramids_free(&bf);
    rpl_hierarchy_free(&h);
    rpl_anim_free(&a);
    return 0;
}
