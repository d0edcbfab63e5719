/* Synthetic animations for the tests and the README's example: small, deterministic, with
 * known topology. Each fills a (zeroed first) with malloc'd arrays that rpl_anim_free()
 * releases, and returns RPL_OK or RPL_ERR_NOMEM / RPL_ERR_INVALID_ARG. */
#ifndef RPL_TESTS_SYNTH_H
#define RPL_TESTS_SYNTH_H

#include <ripple/io.h>

/** A waving square grid of nx * ny quads (each split into two triangles) on [0,1]^2:
 * (nx+1)(ny+1) vertices, one boundary loop, Euler characteristic 1, one component.
 * A travelling wave moves z; texture coordinates are the (x, y) of the rest grid. */
int synth_grid(rpl_anim *a, unsigned nx, unsigned ny, unsigned nframes);

/** A closed UV sphere of radius ~1 with nlat >= 2 bands and nlon >= 3 segments:
 * 2 + (nlat-1)*nlon vertices, 2*nlon*(nlat-1) triangles, no boundary, Euler characteristic 2.
 * Its radius breathes and bulges over time. */
int synth_sphere(rpl_anim *a, unsigned nlat, unsigned nlon, unsigned nframes);

/** The UV sphere of synth_sphere() morphing, over the frames, into an elongated, bumpy shape
 * whose vertices crowd towards the north pole: strong tangential stretch, the case a
 * hierarchy built on frame 0 fits badly (paper Figure 3). */
int synth_morph(rpl_anim *a, unsigned nlat, unsigned nlon, unsigned nframes);

/** A grid and a sphere side by side in one mesh (two components, Euler 1 + 2 = 3, one
 * boundary loop), grid vertices first. */
int synth_two_components(rpl_anim *a, unsigned n, unsigned nframes);

/** The sphere of synth_sphere() (vertices first) travelling a curve and turning, carrying
 * nriders small closed tetrahedra (4 vertices each, one component each, after the sphere's
 * vertices) that sit just outside sphere vertices spread over it and follow them, each
 * wobbling a little: a mesh of many pieces that move with the body, as a character's
 * feathers or eyes do. nriders <= the sphere's vertices - 2. */
int synth_riders(rpl_anim *a, unsigned nlat, unsigned nlon, unsigned nriders, unsigned nframes);

/** ntris separate small triangles (3 vertices each, vertex 3 k + c corner c of triangle k,
 * one component each) on a jittered grid filling a cube, the whole cloud swirling and each
 * triangle spinning a little: debris, the mesh of many tiny pieces whose coarsest level
 * cannot be decimated (codec v6's worst case for band 0's virtual neighbours). */
int synth_debris(rpl_anim *a, unsigned ntris, unsigned nframes);

#endif
