/* The vector kernels of kernels.h, written once for v4d (4 doubles) and included by
 * kernels_vec.c once per instruction set, with
 *   KFN(name)  the instance's name for `name`,
 *   KTARGET    its function attribute (empty, or target("avx2")),
 *   KSQRT(v)   the lane-wise square root of v,
 *   KGATHER(p0, p1, p2, p3, X, Y, Z)  X, Y, Z = the first three doubles of p0 .. p3, by lane,
 *   KSCATTER(p0, p1, p2, p3, X, Y, Z) the reverse (writing 4 doubles: x, y, z, 0),
 *   KMASK(ok)  bit l set when lane l of the comparison mask ok is true,
 *   KSIGMA     1 to include σ's kernels (the sweeps, start rows, sweep base, cluster copy),
 * and KINLINE (always inline: bodies instantiated with constant arguments, and no call per
 * vector operation in -O0 builds).
 * Every lane computes what the C reference computes for one result, operation by operation
 * (kernels.h); the comments name the reference each kernel follows. */

static KINLINE KTARGET v4d KFN(ld)(const double *p)
{
    v4d v;
    memcpy(&v, p, sizeof v);
    return v;
}

static KINLINE KTARGET void KFN(st)(double *p, v4d v)
{
    memcpy(p, &v, sizeof v);
}

static KINLINE KTARGET v4d KFN(splat)(double a)
{
    v4d v = {a, a, a, a};
    return v;
}

#if KSIGMA
/* sweep.c: rpl_sweep_run(). A lane's row sum is one v4d (x, y, z, 0): each coordinate's
 * products added in row order, starting from the fixed part or +0. Without branches on the
 * lanes: an unused lane (RPL_SWEEP_NONE; lane 0 never is) reads and writes lane 0's vertex
 * (s->voff),
 * every lane's old position is read before any is written, and lane 0 is written last, so
 * its own value is the one that stays (the unused lane's sum, of weight-0 entries, is
 * dropped as in the reference). */
static KINLINE KTARGET void KFN(sweep_groups)(const rpl_sweep_plan *s, double step, double *x,
                                             const double *base, const int RELAX,
                                             const int BASE)
{
    const uint32_t *vo = s->voff, *nb = s->nbr;
    const double *w = s->w;
    const v4d om = KFN(splat)(1.0 - step), sp = KFN(splat)(step), zero = KFN(splat)(0.0);
    const uint32_t *gs = s->gstart, *const gend = s->gstart + s->ngroups;
    for (; gs < gend; gs++, vo += 4) {
        const uint32_t nr = gs[1] - gs[0];
        const size_t v0 = vo[0], v1 = vo[1], v2 = vo[2], v3 = vo[3]; /* (unused: lane 0's) */
        v4d a = zero, b = zero, c = zero, d = zero;
        if (BASE) {
            a = KFN(ld)(base + v0);
            b = KFN(ld)(base + v1);
            c = KFN(ld)(base + v2);
            d = KFN(ld)(base + v3);
        }
        /* four, then two, then one entry row per step: each sum still takes its products in
         * row order (a lane's sum is one chain; the steps only save loop counting) */
#define SWEEP_ROW_(k)                                                                         \
    do {                                                                                      \
        a += KFN(splat)(w[4 * (k)]) * KFN(ld)(x + nb[4 * (k)]);                               \
        b += KFN(splat)(w[4 * (k) + 1]) * KFN(ld)(x + nb[4 * (k) + 1]);                       \
        c += KFN(splat)(w[4 * (k) + 2]) * KFN(ld)(x + nb[4 * (k) + 2]);                       \
        d += KFN(splat)(w[4 * (k) + 3]) * KFN(ld)(x + nb[4 * (k) + 3]);                       \
    } while (0)
        const uint32_t *const nbe = nb + 4 * (size_t)nr;
        for (; nb + 16 <= nbe; nb += 16, w += 16) {
            SWEEP_ROW_(0);
            SWEEP_ROW_(1);
            SWEEP_ROW_(2);
            SWEEP_ROW_(3);
        }
        if (nb + 8 <= nbe) {
            SWEEP_ROW_(0);
            SWEEP_ROW_(1);
            nb += 8;
            w += 8;
        }
        if (nb < nbe) {
            SWEEP_ROW_(0);
            nb += 4;
            w += 4;
        }
#undef SWEEP_ROW_
        double *y0 = x + v0, *y1 = x + v1, *y2 = x + v2, *y3 = x + v3;
        if (RELAX) { /* (1 - step) y + step s, as put() */
            a = om * KFN(ld)(y0) + sp * a;
            b = om * KFN(ld)(y1) + sp * b;
            c = om * KFN(ld)(y2) + sp * c;
            d = om * KFN(ld)(y3) + sp * d;
        }
        KFN(st)(y3, d);
        KFN(st)(y2, c);
        KFN(st)(y1, b);
        KFN(st)(y0, a);
    }
}

/* RELAX (step != 1) and BASE (base != NULL) are constants in each instance. */
static KTARGET void KFN(sweep_run)(const rpl_sweep_plan *s, double step, double *x,
                                   const double *base)
{
    if (step != 1.0) {
        if (base)
            KFN(sweep_groups)(s, step, x, base, 1, 1);
        else
            KFN(sweep_groups)(s, step, x, base, 1, 0);
    } else {
        if (base)
            KFN(sweep_groups)(s, step, x, base, 0, 1);
        else
            KFN(sweep_groups)(s, step, x, base, 0, 0);
    }
}

/* sweep.c: rpl_sweep_base(). */
static KTARGET void KFN(sweep_base)(const rpl_sweep_plan *s, const double *x, double *base)
{
    const uint32_t *nb = s->bnbr;
    const double *w = s->bw;
    for (uint32_t i = 0; i < s->nbase; i++) {
        v4d acc = KFN(splat)(0.0);
        /* two entries per step, in row order (one chain) */
        uint32_t j = s->bstart[i];
        const uint32_t e = s->bstart[i + 1];
        for (; j + 2 <= e; j += 2) {
            acc += KFN(splat)(w[j]) * KFN(ld)(x + nb[j]);
            acc += KFN(splat)(w[j + 1]) * KFN(ld)(x + nb[j + 1]);
        }
        if (j < e)
            acc += KFN(splat)(w[j]) * KFN(ld)(x + nb[j]);
        KFN(st)(base + 4 * (size_t)s->bvert[i], acc);
    }
}

/* sweep.c: rpl_start_run(). */
static KTARGET void KFN(start_run)(const rpl_start_plan *s, double *x)
{
    const uint32_t *nb = s->nbr;
    const double *w = s->w;
    for (uint32_t i = 0; i < s->n; i++) {
        v4d acc = KFN(splat)(0.0);
        /* two entries per step, in row order (one chain) */
        uint32_t j = s->start[i];
        const uint32_t e = s->start[i + 1];
        for (; j + 2 <= e; j += 2) {
            acc += KFN(splat)(w[j]) * KFN(ld)(x + 4 * (size_t)nb[j]);
            acc += KFN(splat)(w[j + 1]) * KFN(ld)(x + 4 * (size_t)nb[j + 1]);
        }
        if (j < e)
            acc += KFN(splat)(w[j]) * KFN(ld)(x + 4 * (size_t)nb[j]);
        KFN(st)(x + 4 * (size_t)s->vert[i], acc);
    }
}

/* kernels.c: cluster_s(). */
static KTARGET void KFN(cluster)(double *fine, const double *coarse, const uint32_t *parent,
                                 const uint32_t *list, uint32_t n)
{
    if (!list) {
        for (uint32_t v = 0; v < n; v++)
            KFN(st)(fine + 4 * (size_t)v, KFN(ld)(coarse + 4 * (size_t)parent[v]));
        return;
    }
    for (uint32_t i = 0; i < n; i++) {
        const size_t v = list[i];
        KFN(st)(fine + 4 * v, KFN(ld)(coarse + 4 * (size_t)parent[v]));
    }
}

#endif

/* kernels.c: add_details_s() (rpl_frame_add_global). */
static KTARGET void KFN(add_details)(double *x, const uint32_t *odd, uint32_t n, const double *g)
{
    for (uint32_t i = 0; i < n; i++) {
        double *y = x + 4 * (size_t)odd[i];
        KFN(st)(y, KFN(ld)(y) + KFN(ld)(g + 4 * (size_t)i));
    }
}

/* kernels.c: to_float_s(). A float f is finite exactly when f - f is 0 (inf - inf and NaN
 * give NaN); the lanes' results are and-ed over all vertices and the first bad vertex, if
 * any, is found again one by one. */
static KTARGET uint32_t KFN(to_float)(const double *x, uint32_t n, float *out)
{
    v4s ok = {-1, -1, -1, -1};
    for (uint32_t v = 0; v < n; v++) {
        v4f f = __builtin_convertvector(KFN(ld)(x + 4 * (size_t)v), v4f);
        ok &= (f - f) == 0.0f;
        /* 16 bytes but for the last vertex: the fourth float is the next vertex's first,
         * written over in the next iteration */
        if (v + 1 < n)
            memcpy(out + 3 * (size_t)v, &f, sizeof f);
        else
            memcpy(out + 3 * (size_t)v, &f, 3 * sizeof(float));
    }
    if (ok[0] && ok[1] && ok[2])
        return n;
    for (uint32_t v = 0; v < n; v++) {
        const float *o = out + 3 * (size_t)v;
        if (!(isfinite(o[0]) && isfinite(o[1]) && isfinite(o[2])))
            return v;
    }
    return n;
}

/* frames.c: frame_one_s() for four entries e[0 .. 4) of one fan kind and ring length m
 * <= RPL_FRAME_BATCH_RING (a batch of the stencil), side by side: n, t, b by component
 * (f[0 .. 3) = n, f[3 .. 6) = t, f[6 .. 9) = b). *off walks the batch's offsets (s->boff)
 * and is left at the next batch's. Returns a mask of the lanes whose frame took a fallback
 * branch in the reference (bit l: lane l's values here are not its frame; the caller
 * computes that one with the reference). */
static KINLINE KTARGET unsigned KFN(frame4)(const rpl_frame_stencil *s, const double *xyz,
                                            const uint32_t e[4], const uint32_t **off, v4d f[9])
{
    const uint32_t m = s->start[e[0] + 1] - s->start[e[0]];
    const int interior = s->flags[e[0]] == RPL_FRAME_INTERIOR;
    const double *tw = rpl_frame_tw(s, e[0]); /* one table row per (kind, m): every lane's */
    const uint32_t *o = *off;
#define AT(i) xyz + o[4 * (i)], xyz + o[4 * (i) + 1], xyz + o[4 * (i) + 2], xyz + o[4 * (i) + 3]
#define GATHER_(...) KGATHER(__VA_ARGS__) /* (expands AT first) */
    v4d X, Y, Z;
    GATHER_(AT(0), X, Y, Z);
    /* ring differences d_i = p_i - v; l2 and t1 summed in ring order; the fan's triangle
     * normals cross(d_j, d_{j+1}) summed in j order as each d_{j+1} arrives (independent
     * sums: interleaving them changes no value) */
    v4d l2 = KFN(splat)(0.0), t1x = l2, t1y = l2, t1z = l2, nx = l2, ny = l2, nz = l2;
    v4d fx, fy, fz, px, py, pz;
    GATHER_(AT(1), fx, fy, fz);
    fx -= X;
    fy -= Y;
    fz -= Z;
    l2 += (fx * fx + fy * fy) + fz * fz;
    t1x += tw[0] * fx;
    t1y += tw[0] * fy;
    t1z += tw[0] * fz;
    px = fx;
    py = fy;
    pz = fz;
    for (uint32_t i = 1; i < m; i++) {
        v4d dx, dy, dz;
        GATHER_(AT(i + 1), dx, dy, dz);
        dx -= X;
        dy -= Y;
        dz -= Z;
        l2 += (dx * dx + dy * dy) + dz * dz;
        t1x += tw[i] * dx;
        t1y += tw[i] * dy;
        t1z += tw[i] * dz;
        nx += py * dz - pz * dy;
        ny += pz * dx - px * dz;
        nz += px * dy - py * dx;
        px = dx;
        py = dy;
        pz = dz;
    }
#undef AT
#undef GATHER_
    *off = o + 4 * (size_t)(m + 1);
    if (interior) { /* the closing triangle (v, p_{m-1}, p_0) */
        nx += py * fz - pz * fy;
        ny += pz * fx - px * fz;
        nz += px * fy - py * fx;
    }
    l2 = l2 / KFN(splat)((double)m);
    /* normal: the triangle sum, unless the reference falls back */
    const v4d en = RPL_FRAME_EPS_NORMAL * l2, nn = (nx * nx + ny * ny) + nz * nz;
    v4l ok = nn > en * en;
    v4d len = KSQRT(nn);
    nx = nx / len;
    ny = ny / len;
    nz = nz / len;
    /* tangent: t1 projected off n, unless the reference falls back; then Gram-Schmidt again */
    const v4d et = RPL_FRAME_EPS_TANGENT * RPL_FRAME_EPS_TANGENT * l2;
    v4d k = (t1x * nx + t1y * ny) + t1z * nz;
    v4d tx = t1x - k * nx, ty = t1y - k * ny, tz = t1z - k * nz;
    const v4d tt = (tx * tx + ty * ty) + tz * tz;
    ok &= tt > et;
    len = KSQRT(tt);
    tx = tx / len;
    ty = ty / len;
    tz = tz / len;
    k = (tx * nx + ty * ny) + tz * nz;
    tx = tx - k * nx;
    ty = ty - k * ny;
    tz = tz - k * nz;
    len = KSQRT((tx * tx + ty * ty) + tz * tz);
    tx = tx / len;
    ty = ty / len;
    tz = tz / len;
    f[0] = nx;
    f[1] = ny;
    f[2] = nz;
    f[3] = tx;
    f[4] = ty;
    f[5] = tz;
    f[6] = ny * tz - nz * ty; /* b = n x t */
    f[7] = nz * tx - nx * tz;
    f[8] = nx * ty - ny * tx;
    return ~KMASK(ok) & 15u;
}

/* The frames of batch e (four entries) into o[l] (9 doubles each): frame4()'s lanes, the
 * reference's where a lane took a fallback branch. */
static KINLINE KTARGET void KFN(batch_frames)(const rpl_frame_stencil *s, const double *xyz,
                                              const uint32_t e[4], const uint32_t **off,
                                              double *const o[4])
{
    v4d f[9];
    unsigned bad = KFN(frame4)(s, xyz, e, off, f);
    for (int l = 0; l < 4; l++) {
        if (bad & (1u << l)) {
            rpl_frame_of(s, xyz, e[l], o[l]);
            continue;
        }
        for (int c = 0; c < 9; c++)
            o[l][c] = f[c][l];
    }
}

/* frames.c: rpl_frames_compute(). */
static KTARGET void KFN(frames_compute)(const rpl_frame_stencil *s, const double *xyz,
                                        double *frames)
{
    const uint32_t *off = s->boff;
    for (uint32_t g = 0; g < s->nbatch; g++) {
        const uint32_t *e = s->order + 4 * (size_t)g;
        double *const o[4] = {frames + 9 * (size_t)e[0], frames + 9 * (size_t)e[1],
                              frames + 9 * (size_t)e[2], frames + 9 * (size_t)e[3]};
        KFN(batch_frames)(s, xyz, e, &off, o);
    }
    for (uint32_t t = 0; t < s->ntail; t++) {
        const uint32_t *e = s->tail + 4 * (size_t)t;
        double *const o[4] = {frames + 9 * (size_t)e[0], frames + 9 * (size_t)e[1],
                              frames + 9 * (size_t)e[2], frames + 9 * (size_t)e[3]};
        KFN(batch_frames)(s, xyz, e, &off, o);
    }
    for (uint32_t i = s->nbatched; i < s->nverts; i++)
        rpl_frame_of(s, xyz, s->order[i], frames + 9 * (size_t)s->order[i]);
}

/* frames.c: rpl_frames_chunk(). */
static KTARGET void KFN(frames_chunk)(const rpl_frame_stencil *s, const double *xyz,
                                      uint32_t from, uint32_t count, const uint32_t **off,
                                      double *frames)
{
    uint32_t j = 0;
    for (; j < count && from + j < 4 * s->nbatch; j += 4) {
        double *const o[4] = {frames + 9 * (size_t)j, frames + 9 * (size_t)(j + 1),
                              frames + 9 * (size_t)(j + 2), frames + 9 * (size_t)(j + 3)};
        KFN(batch_frames)(s, xyz, s->order + from + j, off, o);
    }
    for (; j < count; j++)
        rpl_frame_of(s, xyz, s->order[from + j], frames + 9 * (size_t)j);
}

/* frames.c: rpl_frames_details() (rpl_frame_local_to_global of the dequantised detail). */
static KTARGET void KFN(frames_details)(const rpl_frame_stencil *s, const double *xyz,
                                        const int32_t *q, double sn, double st,
                                        const double *scale, int tangent, double *g)
{
    const uint32_t *off = s->boff;
    const int tscale = scale && tangent;
    for (uint32_t b = 0; b < s->nbatch + s->ntail; b++) {
        /* the batches, then the tail batches (a repeated lane writes its entry again) */
        const uint32_t *e = b < s->nbatch ? s->order + 4 * (size_t)b
                                          : s->tail + 4 * (size_t)(b - s->nbatch);
        v4d f[9];
        unsigned bad = KFN(frame4)(s, xyz, e, &off, f);
        const int32_t *q0 = q + 3 * (size_t)e[0], *q1 = q + 3 * (size_t)e[1],
                      *q2 = q + 3 * (size_t)e[2], *q3 = q + 3 * (size_t)e[3];
        /* the lanes' steps: the level's, or rpl_shape_steps()' products (the same doubles) */
        v4d sn4 = {sn, sn, sn, sn}, st4 = {st, st, st, st};
        if (scale)
            sn4 = (v4d){sn * scale[e[0]], sn * scale[e[1]], sn * scale[e[2]], sn * scale[e[3]]};
        if (tscale)
            st4 = (v4d){st * scale[e[0]], st * scale[e[1]], st * scale[e[2]], st * scale[e[3]]};
        const v4d dn = (v4d){(double)q0[0], (double)q1[0], (double)q2[0], (double)q3[0]} * sn4;
        const v4d dt = (v4d){(double)q0[1], (double)q1[1], (double)q2[1], (double)q3[1]} * st4;
        const v4d db = (v4d){(double)q0[2], (double)q1[2], (double)q2[2], (double)q3[2]} * st4;
        const v4d gx = (dn * f[0] + dt * f[3]) + db * f[6];
        const v4d gy = (dn * f[1] + dt * f[4]) + db * f[7];
        const v4d gz = (dn * f[2] + dt * f[5]) + db * f[8];
        KSCATTER(g + 4 * (size_t)e[0], g + 4 * (size_t)e[1], g + 4 * (size_t)e[2],
                 g + 4 * (size_t)e[3], gx, gy, gz);
        for (int l = 0; bad && l < 4; l++)
            if (bad & (1u << l)) {
                const int32_t *ql = q + 3 * (size_t)e[l];
                double en, et;
                rpl_shape_steps_at(sn, st, scale, e[l], tangent, &en, &et);
                double fr[9], d[3] = {(double)ql[0] * en, (double)ql[1] * et, (double)ql[2] * et};
                rpl_frame_of(s, xyz, e[l], fr);
                rpl_frame_local_to_global(fr, d, g + 4 * (size_t)e[l]);
            }
    }
    for (uint32_t i = s->nbatched; i < s->nverts; i++) {
        const uint32_t e = s->order[i];
        const int32_t *qe = q + 3 * (size_t)e;
        double en, et;
        rpl_shape_steps_at(sn, st, scale, e, tangent, &en, &et);
        double fr[9], d[3] = {(double)qe[0] * en, (double)qe[1] * et, (double)qe[2] * et};
        double *ge = g + 4 * (size_t)e;
        rpl_frame_of(s, xyz, e, fr);
        rpl_frame_local_to_global(fr, d, ge);
        ge[3] = 0.0;
    }
}

static void KFN(set)(rpl_kernels *k)
{
#if KSIGMA
    k->sweep_run = KFN(sweep_run);
    k->sweep_base = KFN(sweep_base);
    k->start_run = KFN(start_run);
    k->cluster = KFN(cluster);
#endif
    k->add_details = KFN(add_details);
    k->to_float = KFN(to_float);
    k->frames_compute = KFN(frames_compute);
    k->frames_chunk = KFN(frames_chunk);
    k->frames_details = KFN(frames_details);
}
