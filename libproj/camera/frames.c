/* frames.c — dome frames, orientation interpolation and motion blur (see
 * wp_frames.h).
 *
 * Slerp goes through unit quaternions (Shoemake 1985): the rotation's
 * quaternion, the sign chosen for the shorter way round, then
 * q(t) = q0·(q0⁻¹q1)ᵗ written as the usual sin-weighted blend.
 *
 * Motion blur is a function source seen through the output projection:
 * for a camera-frame direction d the engine hands it, it finds the output
 * pixel's position and Jacobian (dst's from_dir, to_dir), the length of
 * the arc the pixel sweeps (angle of R1·R0ᵀ times the distance of R0·d
 * from its axis, in pixels), and averages EWA footprints over that arc at
 * precomputed orientations. The engine supplies the rows, threads and
 * progress; rotation is left to the function (the engine's is identity).
 */
#include "wp_frames.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void to_quat(const double R[3][3], double q[4])
{
    double tr = R[0][0] + R[1][1] + R[2][2];
    if (tr > 0) {
        double s = 2 * sqrt(tr + 1);
        q[0] = s / 4;
        q[1] = (R[2][1] - R[1][2]) / s;
        q[2] = (R[0][2] - R[2][0]) / s;
        q[3] = (R[1][0] - R[0][1]) / s;
    } else {
        int i = R[0][0] >= R[1][1] && R[0][0] >= R[2][2] ? 0 : R[1][1] >= R[2][2] ? 1 : 2;
        int j = (i + 1) % 3, k = (i + 2) % 3;
        double s = 2 * sqrt(1 + R[i][i] - R[j][j] - R[k][k]);
        q[0] = (R[k][j] - R[j][k]) / s;
        q[1 + i] = s / 4;
        q[1 + j] = (R[j][i] + R[i][j]) / s;
        q[1 + k] = (R[k][i] + R[i][k]) / s;
    }
}

static void from_quat(const double q[4], double R[3][3])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    double n = w * w + x * x + y * y + z * z, s = n > 0 ? 2 / n : 0;
    R[0][0] = 1 - s * (y * y + z * z);
    R[0][1] = s * (x * y - w * z);
    R[0][2] = s * (x * z + w * y);
    R[1][0] = s * (x * y + w * z);
    R[1][1] = 1 - s * (x * x + z * z);
    R[1][2] = s * (y * z - w * x);
    R[2][0] = s * (x * z - w * y);
    R[2][1] = s * (y * z + w * x);
    R[2][2] = 1 - s * (x * x + y * y);
}

void wp_rotation_slerp(double R[3][3], const double R0[3][3],
                       const double R1[3][3], double t)
{
    double a[4], b[4], q[4];
    to_quat(R0, a);
    to_quat(R1, b);
    double c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    if (c < 0) {
        c = -c;
        for (int i = 0; i < 4; i++)
            b[i] = -b[i];
    }
    double th = acos(fmin(c, 1.0)), wa, wb;
    if (th < 1e-9) {
        wa = 1 - t;
        wb = t;
    } else {
        wa = sin((1 - t) * th) / sin(th);
        wb = sin(t * th) / sin(th);
    }
    for (int i = 0; i < 4; i++)
        q[i] = wa * a[i] + wb * b[i];
    from_quat(q, R);
}

/* ---- dome frames ---- */

wp_status wp_dome_preset(wp_dome *d, const char *name, int width, int *height,
                         wp_error *err)
{
    memset(d, 0, sizeof *d);
    d->lens = &wp_proj_equidistant;
    d->f.fov = 180;
    if (strcmp(name, "domemaster") == 0) {
        *height = width;
        return WP_OK;
    }
    if (strcmp(name, "omnimax") == 0) {
        *height = (int)lround(width * 52.63 / 70.41);
        if (*height < 1)
            *height = 1;
        d->f.radius = 0.5 * width;
        d->f.cx = 0.5 * width;
        d->f.cy = *height - 0.5 * width;
        return WP_OK;
    }
    return wp_error_set(err, WP_ERR_USAGE, "unknown preset '%s' (domemaster, omnimax)",
                        name);
}

wp_status wp_dome_bind(const wp_dome *d, int width, int height,
                       const double view[3][3], wp_proj *out, double R[3][3],
                       wp_error *err)
{
    const wp_proj_class *lens = d->lens ? d->lens : &wp_proj_equidistant;
    if (!wp_fisheye_is(lens))
        return wp_error_set(err, WP_ERR_USAGE, "%s is not a fisheye lens", lens->name);
    if (!(fabs(d->tilt) <= 180))
        return wp_error_set(err, WP_ERR_USAGE, "a tilt of %g° is not from -180° to 180°",
                            d->tilt);
    wp_fisheye f = d->f;
    f.north = 180;
    wp_status s = wp_proj_init(out, lens, width, height, err);
    if (s == WP_OK)
        s = wp_fisheye_set(out, &f, err);
    if (s != WP_OK)
        return s;
    double t = d->tilt * M_PI / 180, c = cos(t), sn = sin(t);
    double X[3][3] = {{1, 0, 0}, {0, c, -sn}, {0, sn, c}};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            R[i][j] = view[i][0] * X[0][j] + view[i][1] * X[1][j] + view[i][2] * X[2][j];
    return WP_OK;
}

/* ---- motion blur ---- */

/* Orientation tables for n = 1, 2, 4, … WP_BLUR_MAX_SAMPLES samples:
 * level l holds n = 2^l rotations at times (k + ½)/n, from offset n − 1. */
#define LEVELS 9
#define TABLE (2 * WP_BLUR_MAX_SAMPLES - 1)

typedef struct blur {
    const wp_source *src;
    const wp_proj *dst;
    wp_filter filter;
    double axis[3], angle; /* of R1·R0ᵀ */
    double (*rot)[3][3];   /* TABLE rotations */
} blur;

static void mat_vec(double R[3][3], const double v[3], double o[3])
{
    for (int i = 0; i < 3; i++)
        o[i] = R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2];
}

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double norm(const double a[3])
{
    return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

static void blur_eval(const void *user, const double dir[3], float *out)
{
    const blur *b = user;
    int ch = b->src->channels, pl;
    double x, y, d[3], J[3][2];
    if (!wp_proj_from_dir(b->dst, dir, &pl, &x, &y, NULL) ||
        !wp_proj_to_dir(b->dst, pl, x, y, d, J)) {
        memset(out, 0, sizeof(float) * (size_t)ch);
        return;
    }
    /* The arc's length in pixels: the sweep angle times the distance from
     * the rotation's axis, over the pixel's angular size. */
    double w0[3], c[3], ju[3] = {J[0][0], J[1][0], J[2][0]}, jv[3] = {J[0][1], J[1][1], J[2][1]};
    mat_vec(b->rot[0], d, w0);
    cross(b->axis, w0, c);
    double arc = b->angle * norm(c);
    double jc[3];
    cross(ju, jv, jc);
    double px = sqrt(norm(jc));
    int level = 0;
    while (level < LEVELS - 1 && arc > 0.5 * px * (1 << level))
        level++;
    int n = 1 << level;
    double(*R)[3][3] = b->rot + (n - 1);
    float acc[WP_MAX_CHANNELS] = {0}, v[WP_MAX_CHANNELS];
    for (int k = 0; k < n; k++) {
        double q[3], du[3], dv[3];
        mat_vec(R[k], d, q);
        mat_vec(R[k], ju, du);
        mat_vec(R[k], jv, dv);
        wp_source_sample_footprint(b->src, b->filter, q, du, dv, v);
        for (int i = 0; i < ch; i++)
            acc[i] += v[i];
    }
    for (int i = 0; i < ch; i++)
        out[i] = acc[i] / (float)n;
}

wp_status wp_resample_motion(const wp_source *src, const wp_proj *dst,
                             const double R1[3][3], wp_image *const out[],
                             const wp_resample_options *opt, wp_error *err)
{
    if (opt->filter == WP_FILTER_EWA && src->planes && !src->pyramid)
        return wp_error_set(err, WP_ERR_USAGE,
                            "the ewa filter needs the input's mip pyramid "
                            "(wp_source_build_pyramid)");
    blur b = {.src = src, .dst = dst, .filter = opt->filter};
    b.rot = malloc(sizeof(double[3][3]) * TABLE);
    if (!b.rot)
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    const double(*R0)[3] = opt->rotation;
    for (int l = 0; l < LEVELS; l++) {
        int n = 1 << l;
        for (int k = 0; k < n; k++)
            wp_rotation_slerp(b.rot[n - 1 + k], R0, R1, (k + 0.5) / n);
    }
    /* Q = R1·R0ᵀ: its axis and angle. */
    double Q[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            Q[i][j] = R1[i][0] * R0[j][0] + R1[i][1] * R0[j][1] + R1[i][2] * R0[j][2];
    double ax[3] = {Q[2][1] - Q[1][2], Q[0][2] - Q[2][0], Q[1][0] - Q[0][1]};
    double s = norm(ax), cth = 0.5 * (Q[0][0] + Q[1][1] + Q[2][2] - 1);
    b.angle = atan2(0.5 * s, fmax(-1.0, fmin(1.0, cth)));
    if (s > 1e-12)
        for (int i = 0; i < 3; i++)
            b.axis[i] = ax[i] / s;
    else if (b.angle > 1) {
        /* A half turn: the axis from the symmetric part. */
        int i = Q[0][0] >= Q[1][1] && Q[0][0] >= Q[2][2] ? 0 : Q[1][1] >= Q[2][2] ? 1 : 2;
        for (int j = 0; j < 3; j++)
            b.axis[j] = Q[j][i] + (i == j);
        double l = norm(b.axis);
        for (int j = 0; j < 3; j++)
            b.axis[j] /= l;
    }
    if (b.angle < 1e-9) {
        /* A still camera (to rounding: a nanoradian is far below a
         * pixel): exactly the unblurred frame, the engine's own, its bent
         * pixels refined as without a shutter (blur_eval takes one
         * footprint a sample). */
        free(b.rot);
        return wp_resample(src, dst, out, opt, err);
    }
    wp_source *fs = NULL;
    wp_status st = wp_source_create_fn(&fs, src->channels, blur_eval, &b, err);
    if (st == WP_OK) {
        wp_resample_options o = *opt;
        o.filter = WP_FILTER_EWA;
        wp_rotation_identity(o.rotation);
        st = wp_resample(fs, dst, out, &o, err);
    }
    wp_source_destroy(fs);
    free(b.rot);
    return st;
}
