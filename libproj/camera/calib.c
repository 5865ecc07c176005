/* calib.c — a fisheye's geometry taken from per-pixel calibration maps
 * (see wp_calibration_fit in wp_fisheye.h).
 *
 * The maps give, per pixel, the zenith angle θ and the azimuth A (from
 * north through east) of what the pixel sees. For a lens whose axis is
 * the zenith, θ depends only on the distance ρ from the centre and A only
 * on the image direction: so the fit is, for a trial centre, the least
 * squares polynomial ρ = c1·θ + … + cn·θⁿ over a subsample of the
 * calibrated pixels (normal equations, n ≤ 6), the centre moved by a
 * pattern search (2 px down to 1/256 px) to the smallest residual, and
 * north the circular mean of A less the image direction (counter-clockwise
 * from image up, as the lens frame has it). Degrees 1 … 6 are tried and
 * the lowest whose 95th-percentile error is within 5 % (and 0.005°) of
 * the best is kept, so a nearly equidistant lens gets few terms. The
 * error of a lens against the maps is the angle between the direction the
 * maps give a pixel's centre and the one the lens gives it.
 */
#include "camera/solve.h"
#include "wp_fisheye.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct sample {
    double x, y, th, az; /* pixel centre; radians */
} sample;

static bool calibrated(double z, double a)
{
    return isfinite(z) && isfinite(a) && z >= 0 && z <= 180 && a >= -360 && a <= 720;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

bool wp__solve(int n, double *A, double *b)
{
    for (int i = 0; i < n; i++) {
        int p = i;
        for (int k = i + 1; k < n; k++)
            if (fabs(A[k * n + i]) > fabs(A[p * n + i]))
                p = k;
        if (!(fabs(A[p * n + i]) > 1e-300))
            return false;
        for (int j = 0; j < n; j++) {
            double t = A[i * n + j];
            A[i * n + j] = A[p * n + j];
            A[p * n + j] = t;
        }
        double t = b[i];
        b[i] = b[p];
        b[p] = t;
        for (int k = i + 1; k < n; k++) {
            double f = A[k * n + i] / A[i * n + i];
            for (int j = i; j < n; j++)
                A[k * n + j] -= f * A[i * n + j];
            b[k] -= f * b[i];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        for (int j = i + 1; j < n; j++)
            b[i] -= A[i * n + j] * b[j];
        b[i] /= A[i * n + i];
    }
    return true;
}

/* The polynomial of degree n for centre (cx, cy); returns the sum of
 * squared residuals in pixels (INFINITY when singular). */
static double fit_poly(const sample *s, size_t m, double cx, double cy, int n, double c[6])
{
    double A[36] = {0}, b[6] = {0};
    for (size_t i = 0; i < m; i++) {
        double rho = hypot(s[i].x - cx, s[i].y - cy), v[6], t = s[i].th;
        for (int k = 0; k < n; k++, t *= s[i].th)
            v[k] = t;
        for (int r = 0; r < n; r++) {
            for (int k = 0; k < n; k++)
                A[r * n + k] += v[r] * v[k];
            b[r] += v[r] * rho;
        }
    }
    if (!wp__solve(n, A, b))
        return INFINITY;
    memcpy(c, b, (size_t)n * sizeof *b);
    double e = 0;
    for (size_t i = 0; i < m; i++) {
        double rho = hypot(s[i].x - cx, s[i].y - cy), g = 0;
        for (int k = n - 1; k >= 0; k--)
            g = (g + c[k]) * s[i].th;
        e += (rho - g) * (rho - g);
    }
    return e;
}

/* The two maps of one size, and the pixel step that visits about `most`
 * of their pixels; 0 (with the message) when their sizes differ. */
static int subsample(const wp_image *zen, const wp_image *azi, size_t most, wp_error *err)
{
    int w = zen->width, h = zen->height, step = 1;
    if (azi->width != w || azi->height != h) {
        wp_error_set(err, WP_ERR_DATA, "the zenith map is %d×%d but the azimuth map %d×%d",
                     w, h, azi->width, azi->height);
        return 0;
    }
    while ((size_t)(w / step) * (size_t)(h / step) > most)
        step++;
    return step;
}

wp_status wp_calibration_measure(const wp_proj *p, const wp_image *zen, const wp_image *azi,
                                 wp_calib_error *out, wp_error *err)
{
    int w = zen->width, h = zen->height, step = subsample(zen, azi, 400000, err);
    if (!step)
        return err->status;
    size_t cap = (size_t)(w / step + 1) * (size_t)(h / step + 1), n = 0;
    double *e = malloc(cap * sizeof *e);
    if (!e)
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory measuring the lens");
    for (int y = step / 2; y < h; y += step)
        for (int x = step / 2; x < w; x += step) {
            double z = wp_image_pixel(zen, x, y)[0], a = wp_image_pixel(azi, x, y)[0], d[3];
            if (!calibrated(z, a) || !wp_proj_to_dir(p, 0, x + 0.5, y + 0.5, d, NULL))
                continue;
            z *= M_PI / 180, a *= M_PI / 180;
            double t[3] = {-sin(z) * sin(a), cos(z), sin(z) * cos(a)};
            double c[3] = {d[0] - t[0], d[1] - t[1], d[2] - t[2]};
            e[n++] = 2 * asin(fmin(1.0, 0.5 * sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]))) *
                     180 / M_PI;
        }
    if (n == 0) {
        free(e);
        return wp_error_set(err, WP_ERR_DATA,
                            "no calibrated pixel of the maps is inside the lens's circle");
    }
    qsort(e, n, sizeof *e, cmp_double);
    out->pixels = n;
    out->median = e[n / 2];
    out->p95 = e[(size_t)(0.95 * (double)(n - 1))];
    out->max = e[n - 1];
    free(e);
    return WP_OK;
}

wp_status wp_calibration_fit(const wp_image *zen, const wp_image *azi, wp_fisheye *f,
                             wp_calib_error *fit, wp_error *err)
{
    int w = zen->width, h = zen->height, step = subsample(zen, azi, 60000, err);
    if (!step)
        return err->status;
    size_t cap = (size_t)(w / step + 1) * (size_t)(h / step + 1), m = 0;
    sample *s = malloc(cap * sizeof *s);
    if (!s)
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory fitting the lens");
    double sx = 0, sy = 0, sn = 0, zmin = INFINITY, zx = 0, zy = 0, thmax = 0;
    for (int y = step / 2; y < h; y += step)
        for (int x = step / 2; x < w; x += step) {
            double z = wp_image_pixel(zen, x, y)[0], a = wp_image_pixel(azi, x, y)[0];
            if (!calibrated(z, a))
                continue;
            s[m++] = (sample){x + 0.5, y + 0.5, z * M_PI / 180, a * M_PI / 180};
            thmax = fmax(thmax, z);
            if (z < 2)
                sx += x + 0.5, sy += y + 0.5, sn++;
            if (z < zmin)
                zmin = z, zx = x + 0.5, zy = y + 0.5;
        }
    wp_status st = WP_OK;
    if (m < 100) {
        st = wp_error_set(err, WP_ERR_DATA,
                          "the calibration maps have only %zu calibrated pixels", m);
        goto done;
    }
    double best_p95 = INFINITY;
    wp_fisheye best = {0};
    wp_calib_error best_fit = {0};
    for (int n = 1; n <= 6; n++) {
        double cx = sn > 0 ? sx / sn : zx, cy = sn > 0 ? sy / sn : zy, c[6];
        double e = fit_poly(s, m, cx, cy, n, c);
        for (double d = 2; d >= 1.0 / 256; d /= 2)
            for (bool moved = true; moved;) {
                moved = false;
                for (int k = 0; k < 4; k++) {
                    double tx = cx + (k == 0 ? d : k == 1 ? -d : 0);
                    double ty = cy + (k == 2 ? d : k == 3 ? -d : 0), tc[6];
                    double te = fit_poly(s, m, tx, ty, n, tc);
                    if (te < e)
                        e = te, cx = tx, cy = ty, moved = true;
                }
            }
        fit_poly(s, m, cx, cy, n, c);
        /* North: the azimuth less the image direction, counter-clockwise
         * from image up (east is left of north). */
        double sc = 0, ss = 0;
        for (size_t i = 0; i < m; i++) {
            if (s[i].th < 5 * M_PI / 180)
                continue;
            double psi = atan2(-(s[i].x - cx), cy - s[i].y);
            sc += cos(s[i].az - psi);
            ss += sin(s[i].az - psi);
        }
        wp_fisheye t = {.cx = cx, .cy = cy, .radius = 1, .ncoef = n};
        t.north = atan2(ss, sc) * 180 / M_PI;
        if (t.north < 0)
            t.north += 360;
        t.fov = fmin(360, 2 * thmax);
        memcpy(t.coef, c, (size_t)n * sizeof *c);
        wp_proj p;
        wp_calib_error te;
        wp_error e2;
        if (wp_proj_init(&p, &wp_proj_polynomial, w, h, &e2) != WP_OK ||
            wp_fisheye_set(&p, &t, &e2) != WP_OK ||
            wp_calibration_measure(&p, zen, azi, &te, &e2) != WP_OK)
            continue; /* a polynomial that turns back: not a lens */
        if (te.p95 < best_p95 * 0.95 - 0.005) {
            best_p95 = te.p95;
            best = t;
            best_fit = te;
        }
    }
    if (!isfinite(best_p95)) {
        st = wp_error_set(err, WP_ERR_DATA, "no lens polynomial fits the calibration maps");
        goto done;
    }
    *f = best;
    *fit = best_fit;
done:
    free(s);
    return st;
}

wp_status wp_calibration_scale(wp_image *map, double scale, wp_error *err)
{
    bool integer = map->type == WP_TYPE_UINT8 || map->type == WP_TYPE_UINT16;
    if (integer && !(scale > 0))
        return wp_error_set(err, WP_ERR_USAGE,
                            "an integer calibration map needs a scale (degrees per unit)");
    double top = map->type == WP_TYPE_UINT8 ? 255 : 65535;
    for (int y = 0; y < map->height; y++)
        for (int x = 0; x < map->width; x++) {
            float *v = wp_image_pixel(map, x, y);
            if (!integer) {
                if (scale > 0)
                    v[0] = (float)(v[0] * scale);
                continue;
            }
            double raw = floor(v[0] * top + 0.5);
            v[0] = raw >= top ? NAN : (float)(raw * scale);
        }
    return WP_OK;
}
