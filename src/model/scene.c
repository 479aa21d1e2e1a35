/* Synthetic three-view scenes (see trinocular/scene.h). */
#include "trinocular/scene.h"
#include "common/rng.h"
#include "common/vec.h"

#include <math.h>
#include <string.h>

void trn_scene_options_init(trn_scene_options *o)
{
    if (!o)
        return;
    o->collinear = 0;
    o->focal = 500.0;
    o->width = 500.0;
    o->height = 500.0;
    o->distance = 10.0;
    o->baseline = 3.0;
    o->radius = 2.0;
    o->slab = -1.0;
    o->noise = 0.0;
}

static int options_ok(const trn_scene_options *o)
{
    const double v[8] = {o->focal, o->width, o->height, o->distance, o->baseline, o->radius, o->slab, o->noise};
    if (!trn_all_finite(v, 8) || (o->collinear != 0 && o->collinear != 1))
        return 0;
    if (o->focal <= 0.0 || o->width <= 0.0 || o->height <= 0.0 || o->distance <= 0.0 || o->baseline <= 0.0 ||
        o->radius <= 0.0 || o->radius >= o->distance || o->noise < 0.0)
        return 0;
    return !(o->slab >= 0.0 && o->collinear);
}

static void random_unit3(trn_rng *rng, double v[3])
{
    double n = 0.0;
    while (n < 1e-6) {
        trn_rng_normal_vector(rng, v, 3);
        n = sqrt(trn_dot3(v, v));
    }
    for (int i = 0; i < 3; ++i)
        v[i] /= n;
}

/* Rotation whose third row (optical axis) points from C to the origin, random roll. */
static void look_at_origin(trn_rng *rng, const double C[3], double R[9])
{
    double z[3], a[3], x[3], y[3];
    const double nc = sqrt(trn_dot3(C, C));
    for (int i = 0; i < 3; ++i)
        z[i] = -C[i] / nc;
    random_unit3(rng, a);
    trn_cross3(z, a, x);
    const double nx = sqrt(trn_dot3(x, x));
    for (int i = 0; i < 3; ++i)
        x[i] /= nx;
    trn_cross3(z, x, y);
    memcpy(R, x, sizeof x);
    memcpy(R + 3, y, sizeof y);
    memcpy(R + 6, z, sizeof z);
}

trn_status trn_scene_generate(const trn_scene_options *options, uint64_t seed, size_t n, double P[36],
                              double *points, double *triplets)
{
    if (!P || !triplets)
        return TRN_ERR_NULL_POINTER;
    trn_scene_options defaults;
    trn_scene_options_init(&defaults);
    const trn_scene_options *o = options ? options : &defaults;
    if (n < 1 || !options_ok(o))
        return TRN_ERR_INVALID_ARGUMENT;
    trn_rng rng;
    trn_rng_seed(&rng, seed);

    double C[3][3], dir[3], base[3];
    random_unit3(&rng, base);
    random_unit3(&rng, dir);
    for (int j = 0; j < 3; ++j) {
        if (o->collinear) {
            static const double t[3] = {-1.0, 0.0, 1.3};
            for (int i = 0; i < 3; ++i)
                C[j][i] = o->distance * base[i] + 0.5 * o->baseline * t[j] * dir[i];
        } else {
            double v[3];
            trn_rng_normal_vector(&rng, v, 3);
            for (int i = 0; i < 3; ++i)
                v[i] = o->distance * base[i] + 0.5 * o->baseline * v[i];
            const double nv = sqrt(trn_dot3(v, v));
            for (int i = 0; i < 3; ++i)
                C[j][i] = o->distance * v[i] / nv;
        }
    }
    for (int j = 0; j < 3; ++j) {
        double R[9];
        look_at_origin(&rng, C[j], R);
        const double f = o->focal * (1.0 + 0.02 * (2.0 * trn_rng_uniform(&rng) - 1.0));
        const double cx = 0.5 * o->width * (1.0 + 0.01 * (2.0 * trn_rng_uniform(&rng) - 1.0));
        const double cy = 0.5 * o->height * (1.0 + 0.01 * (2.0 * trn_rng_uniform(&rng) - 1.0));
        const double K[9] = {f, 0.0, cx, 0.0, f, cy, 0.0, 0.0, 1.0};
        double *Pj = P + 12 * j;
        for (int r = 0; r < 3; ++r) {
            for (int k = 0; k < 3; ++k) {
                double acc = 0.0;
                for (int t = 0; t < 3; ++t)
                    acc += K[3 * r + t] * R[3 * t + k];
                Pj[4 * r + k] = acc;
            }
            Pj[4 * r + 3] = -(Pj[4 * r] * C[j][0] + Pj[4 * r + 1] * C[j][1] + Pj[4 * r + 2] * C[j][2]);
        }
    }
    /* the trifocal plane through the three centres (unit normal, offset) */
    double e1[3], e2[3], normal[3];
    for (int i = 0; i < 3; ++i) {
        e1[i] = C[1][i] - C[0][i];
        e2[i] = C[2][i] - C[0][i];
    }
    trn_cross3(e1, e2, normal);
    const double nn = sqrt(trn_dot3(normal, normal));
    for (int i = 0; i < 3; ++i)
        normal[i] /= nn;
    const double offset = trn_dot3(normal, C[0]);

    for (size_t k = 0; k < n; ++k) {
        double X[4] = {0.0, 0.0, 0.0, 1.0};
        for (;;) {
            for (int i = 0; i < 3; ++i)
                X[i] = o->radius * (2.0 * trn_rng_uniform(&rng) - 1.0);
            if (trn_dot3(X, X) > o->radius * o->radius)
                continue;
            if (o->slab >= 0.0) { /* move X to within slab of the trifocal plane */
                const double h = trn_dot3(normal, X) - offset;
                const double target = o->slab * (2.0 * trn_rng_uniform(&rng) - 1.0);
                for (int i = 0; i < 3; ++i)
                    X[i] += (target - h) * normal[i];
            }
            break;
        }
        if (points)
            memcpy(points + 4 * k, X, sizeof X);
        for (int j = 0; j < 3; ++j) {
            const double *Pj = P + 12 * j;
            double y[3];
            for (int r = 0; r < 3; ++r)
                y[r] = Pj[4 * r] * X[0] + Pj[4 * r + 1] * X[1] + Pj[4 * r + 2] * X[2] + Pj[4 * r + 3];
            triplets[6 * k + 2 * j] = y[0] / y[2] + o->noise * trn_rng_normal(&rng);
            triplets[6 * k + 2 * j + 1] = y[1] / y[2] + o->noise * trn_rng_normal(&rng);
        }
    }
    return TRN_OK;
}
