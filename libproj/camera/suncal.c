/* suncal.c — a sky camera calibrated from the sun (see wp_sun_find and
 * wp_sun_calibrate in wp_fisheye.h).
 *
 * Finding the sun: within the image circle, the pixels at 98 % or more of
 * the brightest one; when they form one compact blob (their spread under
 * 3 % of the radius: not an overcast sky or a bright cloud edge) its
 * centroid is the sun, else there is none.
 *
 * The fit: each frame gives the sun's pixel and its true direction
 * (wp_sun_position). The camera is the polynomial lens (centre, north,
 * c1 … cn) turned by its tilt as the tools correct it: the world
 * direction d is seen at the lens's pixel of R·d, R the rotation of
 * --rotate 0,PITCH,ROLL (wp_rotation_from_ypr). Levenberg–Marquardt on
 * the pixel residuals, the Jacobian by central differences (5 + n
 * unknowns, a few hundred observations at most), from the given lens.
 * One day's sun is one arc on the sky: it fixes the lens along the
 * zenith angles it crosses, and the fit is only as good beyond them as
 * the starting lens; frames from different seasons widen the range.
 */
#include "camera/solve.h"
#include "wp_fisheye.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

wp_status wp_sun_find(const wp_image *img, const wp_circle *c, double *x, double *y,
                      wp_error *err)
{
    int w = img->width, h = img->height, nc = img->channels;
    float top = -INFINITY;
    double r2 = c->radius * c->radius;
    for (int pass = 0; pass < 2; pass++) {
        double sx = 0, sy = 0, sxx = 0, syy = 0, n = 0;
        for (int j = 0; j < h; j++)
            for (int i = 0; i < w; i++) {
                double dx = i + 0.5 - c->cx, dy = j + 0.5 - c->cy;
                if (dx * dx + dy * dy > r2)
                    continue;
                const float *p = wp_image_pixel(img, i, j);
                float v = 0;
                for (int k = 0; k < nc && k < 3; k++)
                    if (k != img->alpha)
                        v += p[k];
                if (pass == 0) {
                    top = fmaxf(top, v);
                } else if (v >= 0.98f * top) {
                    sx += i + 0.5, sy += j + 0.5, n++;
                    sxx += (i + 0.5) * (i + 0.5), syy += (j + 0.5) * (j + 0.5);
                }
            }
        if (pass == 0)
            continue;
        double mx = sx / n, my = sy / n;
        double spread = sqrt(fmax(0, sxx / n - mx * mx + syy / n - my * my));
        if (!(n > 0) || !(top > 0) || spread > 0.03 * c->radius)
            return wp_error_set(err, WP_ERR_DATA,
                                "no sun: the brightest part of the sky is not one small "
                                "disc (spread %.1f px)", spread);
        *x = mx;
        *y = my;
    }
    return WP_OK;
}

static void sun_dir(double zen, double az, double d[3])
{
    double z = zen * M_PI / 180, a = az * M_PI / 180;
    d[0] = -sin(z) * sin(a);
    d[1] = cos(z);
    d[2] = sin(z) * cos(a);
}

enum { FIXED = 5 }; /* cx, cy, north, pitch, roll; then c1 … cn */

/* The lens of parameter vector v, its field `fov` or, where the
 * polynomial stops growing before, less. */
static bool bind(const double *v, int n, double fov, int w, int h, wp_proj *p,
                 double R[3][3])
{
    wp_fisheye f = {.cx = v[0], .cy = v[1], .radius = 1, .north = v[2], .ncoef = n};
    memcpy(f.coef, v + FIXED, (size_t)n * sizeof *v);
    wp_error e;
    for (f.fov = fov; f.fov > 20; f.fov -= 10)
        if (wp_proj_init(p, &wp_proj_polynomial, w, h, &e) == WP_OK &&
            wp_fisheye_set(p, &f, &e) == WP_OK)
            break;
    if (f.fov <= 20)
        return false;
    wp_rotation_from_ypr(R, 0, v[3], v[4]);
    return true;
}

/* Pixel residuals (2 per observation); false when a sun falls outside. */
static bool residuals(const wp_sun_obs *o, int m, const double *v, int n, int w, int h,
                      double *r)
{
    wp_proj p;
    double R[3][3];
    if (!bind(v, n, 200, w, h, &p, R))
        return false;
    for (int i = 0; i < m; i++) {
        double d[3], c[3], x, y;
        int pl;
        sun_dir(o[i].zenith, o[i].azimuth, d);
        for (int k = 0; k < 3; k++)
            c[k] = R[k][0] * d[0] + R[k][1] * d[1] + R[k][2] * d[2];
        if (!wp_proj_from_dir(&p, c, &pl, &x, &y, NULL))
            return false;
        r[2 * i] = x - o[i].x;
        r[2 * i + 1] = y - o[i].y;
    }
    return true;
}

wp_status wp_sun_calibrate(const wp_sun_obs *obs, int m, int width, int height, int degree,
                           wp_lens *lens, double *residual, wp_error *err)
{
    int n = degree, np = FIXED + n;
    if (n < 1 || n > 5 || m < (np + 1) / 2 + 1)
        return wp_error_set(err, WP_ERR_DATA,
                            "%d sun positions are too few for a lens of degree %d (at least "
                            "%d)", m, degree, (np + 1) / 2 + 1);
    double v[FIXED + 5] = {lens->f.cx, lens->f.cy, lens->f.north, lens->tilt[0], lens->tilt[1]};
    double fov = lens->f.fov > 0 ? lens->f.fov : 180;
    if (lens->f.ncoef >= 1) {
        for (int k = 0; k < n; k++)
            v[FIXED + k] = k < lens->f.ncoef ? lens->f.coef[k] : 0;
    } else {
        v[FIXED] = lens->f.radius / (lens->f.fov * M_PI / 360); /* equidistant */
    }
    double *r = malloc(sizeof *r * 2 * (size_t)m * 3), *rp = r + 2 * m, *rm = rp + 2 * m;
    double *J = malloc(sizeof *J * 2 * (size_t)m * (size_t)np);
    wp_status st = WP_OK;
    if (!r || !J) {
        st = wp_error_set(err, WP_ERR_INTERNAL, "out of memory fitting the sun");
        goto done;
    }
    if (!isfinite(v[2])) {
        /* North unknown: the best of every 5°, as a start. */
        double best = INFINITY, north = 0;
        for (int k = 0; k < 72; k++) {
            v[2] = 5.0 * k;
            double c = 0;
            if (!residuals(obs, m, v, n, width, height, r))
                continue;
            for (int i = 0; i < 2 * m; i++)
                c += r[i] * r[i];
            if (c < best)
                best = c, north = v[2];
        }
        v[2] = north;
    }
    if (!residuals(obs, m, v, n, width, height, r)) {
        st = wp_error_set(err, WP_ERR_DATA,
                          "the starting lens does not see every sun position: give the "
                          "circle and north roughly");
        goto done;
    }
    double cost = 0, lambda = 1e-3;
    for (int i = 0; i < 2 * m; i++)
        cost += r[i] * r[i];
    bool converged = false;
    for (int it = 0; it < 200 && !converged; it++) {
        /* The Jacobian by central differences. */
        for (int k = 0; k < np; k++) {
            double s = k < 2 ? 1e-3 : k < FIXED ? 1e-4 : 1e-6 * fmax(1, fabs(v[k]));
            double t = v[k];
            v[k] = t + s;
            bool a = residuals(obs, m, v, n, width, height, rp);
            v[k] = t - s;
            bool b = residuals(obs, m, v, n, width, height, rm);
            v[k] = t;
            for (int i = 0; i < 2 * m; i++)
                J[i * np + k] = a && b ? (rp[i] - rm[i]) / (2 * s) : 0;
        }
        double A[(FIXED + 5) * (FIXED + 5)], g[FIXED + 5];
        bool better = false;
        for (int tries = 0; tries < 10 && !better; tries++) {
            for (int a = 0; a < np; a++) {
                g[a] = 0;
                for (int i = 0; i < 2 * m; i++)
                    g[a] -= J[i * np + a] * r[i];
                for (int b = 0; b < np; b++) {
                    double s = 0;
                    for (int i = 0; i < 2 * m; i++)
                        s += J[i * np + a] * J[i * np + b];
                    A[a * np + b] = s;
                }
                A[a * np + a] *= 1 + lambda;
            }
            double trial[FIXED + 5];
            if (!wp__solve(np, A, g))
                break;
            for (int a = 0; a < np; a++)
                trial[a] = v[a] + g[a];
            double c2 = 0;
            if (residuals(obs, m, trial, n, width, height, rp)) {
                for (int i = 0; i < 2 * m; i++)
                    c2 += rp[i] * rp[i];
                if (c2 < cost) {
                    better = true;
                    double gain = cost - c2;
                    cost = c2;
                    memcpy(v, trial, sizeof trial);
                    memcpy(r, rp, sizeof *r * 2 * (size_t)m);
                    lambda = fmax(lambda / 10, 1e-9);
                    converged = gain < 1e-12 * (1 + cost);
                    continue;
                }
            }
            lambda *= 10;
        }
        if (!better)
            break;
    }
    wp_proj p;
    double R[3][3];
    bind(v, n, fov, width, height, &p, R);
    /* Each frame's residual: the angle between the sun's true direction
     * and the direction the fitted camera gives its pixel. */
    for (int i = 0; i < m && residual; i++) {
        double d[3], c[3], q[3];
        sun_dir(obs[i].zenith, obs[i].azimuth, d);
        if (!wp_proj_to_dir(&p, 0, obs[i].x, obs[i].y, c, NULL)) {
            residual[i] = NAN;
            continue;
        }
        for (int k = 0; k < 3; k++) /* back to the world: Rᵀ·c */
            q[k] = R[0][k] * c[0] + R[1][k] * c[1] + R[2][k] * c[2];
        double dot = q[0] * d[0] + q[1] * d[1] + q[2] * d[2];
        residual[i] = acos(fmax(-1.0, fmin(1.0, dot))) * 180 / M_PI;
    }
    wp_lens_init(lens);
    lens->cls = &wp_proj_polynomial;
    wp_fisheye_get(&p, &lens->f);
    lens->center = true;
    lens->tilt[0] = v[3];
    lens->tilt[1] = v[4];
done:
    free(r);
    free(J);
    return st;
}
