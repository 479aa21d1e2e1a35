/* A synthetic turntable sequence for the network pipeline (CDKS §4.3, §5 settings). */
#include "network/internal.h"
#include "common/rng.h"
#include "common/vec.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

void trn_ring_scene_options_init(trn_ring_scene_options *o)
{
    if (!o)
        return;
    o->radius = 4.0;
    o->height = 0.3;
    o->focal = 800.0;
    o->width = 720.0;
    o->height_px = 576.0;
    o->noise = 0.5;
    o->min_length = 4;
    o->outliers = 0.0;
    o->max_length = 8;
    o->closed = 1;
}

static void ring_camera(const trn_ring_scene_options *o, size_t v, size_t m, double P[12])
{
    const double a = 6.283185307179586 * (double)v / (double)m;
    const double C[3] = {o->radius * cos(a), o->height * sin(3.0 * a), o->radius * sin(a)};
    double z[3] = {-C[0], -C[1], -C[2]}, x[3], y[3];
    trn_normalize(z, 3, z);
    const double up[3] = {0.0, 1.0, 0.0};
    trn_cross3(up, z, x);
    trn_normalize(x, 3, x);
    trn_cross3(z, x, y);
    const double *R[3] = {x, y, z};
    const double K[3][3] = {{o->focal, 0, 0.5 * o->width}, {0, o->focal, 0.5 * o->height_px}, {0, 0, 1}};
    double Rt[12];
    for (int r = 0; r < 3; ++r) {
        memcpy(Rt + 4 * r, R[r], 3 * sizeof(double));
        Rt[4 * r + 3] = -trn_dot3(R[r], C);
    }
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            P[4 * r + c] = K[r][0] * Rt[c] + K[r][1] * Rt[4 + c] + K[r][2] * Rt[8 + c];
}

trn_status trn_network_ring_scene(const trn_ring_scene_options *options, uint64_t seed, size_t m,
                                  size_t n, double *P, double *X, double *tracks)
{
    if (!tracks)
        return TRN_ERR_NULL_POINTER;
    trn_ring_scene_options o;
    if (options)
        o = *options;
    else
        trn_ring_scene_options_init(&o);
    if (m < 3 || n == 0 || !(o.radius > 1.5) || !isfinite(o.radius) || !(o.focal > 0.0) || !isfinite(o.focal) ||
        !(o.width > 0.0) || !(o.height_px > 0.0) || !isfinite(o.width) || !isfinite(o.height_px) ||
        !(o.noise >= 0.0) || !isfinite(o.noise) || !isfinite(o.height) || o.min_length < 2 ||
        o.max_length < o.min_length || (o.closed != 0 && o.closed != 1) || !(o.outliers >= 0.0) ||
        !(o.outliers < 1.0))
        return TRN_ERR_INVALID_ARGUMENT;
    if (n > SIZE_MAX / (2 * m * sizeof(double)) || m > 1000000)
        return TRN_ERR_RANGE;
    trn_rng rng;
    trn_rng_seed(&rng, seed);
    double Pc[12];
    for (size_t i = 0; i < 2 * n * m; ++i)
        tracks[i] = NAN;
    for (size_t t = 0; t < n; ++t) {
        double e[4];
        do
            trn_rng_normal_vector(&rng, e, 3);
        while (trn_norm(e, 3) < 1e-3);
        /* uniform in the ball: the direction of a normal vector, radius u^(1/3) */
        const double r = cbrt(trn_rng_uniform(&rng)) / trn_norm(e, 3);
        for (int i = 0; i < 3; ++i)
            e[i] *= r;
        e[3] = 1.0;
        if (X)
            memcpy(X + 4 * t, e, sizeof e);
        const int span = o.max_length - o.min_length + 1;
        int len = o.min_length + (int)(trn_rng_uniform(&rng) * span);
        if (len > (int)m)
            len = (int)m;
        const size_t start = (size_t)(trn_rng_uniform(&rng) * (double)m) % m;
        for (int k = 0; k < len; ++k) {
            const size_t v0 = start + (size_t)k;
            if (!o.closed && v0 >= m)
                break;
            const size_t v = v0 % m;
            ring_camera(&o, v, m, Pc);
            const double z = trn_dot4(Pc + 8, e);
            double *q = tracks + 2 * (t * m + v);
            q[0] = trn_dot4(Pc, e) / z + o.noise * trn_rng_normal(&rng);
            q[1] = trn_dot4(Pc + 4, e) / z + o.noise * trn_rng_normal(&rng);
            if (o.outliers > 0.0 && trn_rng_uniform(&rng) < o.outliers) { /* a wrong match */
                q[0] = o.width * trn_rng_uniform(&rng);
                q[1] = o.height_px * trn_rng_uniform(&rng);
            }
        }
    }
    if (P)
        for (size_t v = 0; v < m; ++v)
            ring_camera(&o, v, m, P + 12 * v);
    return TRN_OK;
}
