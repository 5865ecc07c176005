/* circle.c — finding a circular fisheye's image circle (see
 * wp_fisheye_find_circle in wp_fisheye.h).
 *
 * Three steps. The surround: brightness (the mean of the colour channels)
 * in the four corner patches gives its level (median) and noise (MAD);
 * a pixel is "lit" when it is clearly above both, by 6 noise σ and by 2 %
 * of the contrast to the image's bright pixels, and an edge needs a run of
 * three lit pixels, so speckle and JPEG ringing in the surround do not
 * count. The edges: each row from both ends and each column from both
 * ends, up to the first lit run; the edge is where the brightness crosses
 * half-way from the surround to the brightest of the next few pixels
 * inward (linear interpolation, pixel centres at i + ½), which follows a
 * blurred or vignetted rim to a fraction of a pixel. Runs that start on
 * the frame's border are the frame, not the circle, and are dropped. The
 * fit: an algebraic (Kåsa) circle, then Gauss-Newton on the geometric
 * distances, each round dropping points more than 3 robust σ (at least
 * ½ pixel) from the circle: the dark trees, the sun's flare or a bright
 * rim that moved some edges in or out are a minority the fit ignores.
 */
#include "wp_fisheye.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

static float median(float *v, size_t n)
{
    qsort(v, n, sizeof *v, cmp_float);
    return n ? v[n / 2] : 0;
}

typedef struct pt {
    double x, y;
} pt;

/* Scans n samples of a line (L[i·step]) from the start; returns the edge
 * position in sample units (the crossing), or −1. */
static double scan(const float *L, ptrdiff_t step, int n, float lit, float dark)
{
    const int run = 3, look = 8;
    for (int i = 0; i + run <= n; i++) {
        bool on = true;
        for (int k = 0; k < run && on; k++)
            on = L[(i + k) * step] > lit;
        if (!on)
            continue;
        if (i == 0)
            return -1; /* lit from the frame's border: not the circle's edge */
        float top = 0;
        for (int k = 0; k < look && i + k < n; k++)
            top = fmaxf(top, L[(i + k) * step]);
        float half = 0.5f * (dark + top);
        for (int j = i; j < n && j < i + look; j++) {
            float a = L[(j - 1) * step], b = L[j * step];
            if (a < half && b >= half)
                return (j - 1) + 0.5 + (half - a) / (b - a);
        }
        return i; /* a step at i */
    }
    return -1;
}

static bool solve3(double A[3][3], double b[3], double x[3])
{
    double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
                 A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                 A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
    if (!(fabs(det) > 1e-300))
        return false;
    for (int c = 0; c < 3; c++) {
        double M[3][3];
        memcpy(M, A, sizeof M);
        for (int r = 0; r < 3; r++)
            M[r][c] = b[r];
        x[c] = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) / det;
    }
    return true;
}

static bool fit_kasa(const pt *p, const bool *use, size_t n, double c[3])
{
    double A[3][3] = {{0}}, b[3] = {0};
    for (size_t i = 0; i < n; i++) {
        if (!use[i])
            continue;
        double v[3] = {p[i].x, p[i].y, 1}, z = -(p[i].x * p[i].x + p[i].y * p[i].y);
        for (int r = 0; r < 3; r++) {
            for (int k = 0; k < 3; k++)
                A[r][k] += v[r] * v[k];
            b[r] += v[r] * z;
        }
    }
    double s[3];
    if (!solve3(A, b, s))
        return false;
    c[0] = -s[0] / 2;
    c[1] = -s[1] / 2;
    double r2 = c[0] * c[0] + c[1] * c[1] - s[2];
    if (!(r2 > 0))
        return false;
    c[2] = sqrt(r2);
    return true;
}

static void fit_geometric(const pt *p, const bool *use, size_t n, double c[3])
{
    for (int it = 0; it < 10; it++) {
        double A[3][3] = {{0}}, b[3] = {0};
        for (size_t i = 0; i < n; i++) {
            if (!use[i])
                continue;
            double dx = p[i].x - c[0], dy = p[i].y - c[1], d = hypot(dx, dy);
            if (d == 0)
                continue;
            double g[3] = {-dx / d, -dy / d, -1}, e = d - c[2];
            for (int r = 0; r < 3; r++) {
                for (int k = 0; k < 3; k++)
                    A[r][k] += g[r] * g[k];
                b[r] -= g[r] * e;
            }
        }
        double s[3];
        if (!solve3(A, b, s))
            return;
        for (int k = 0; k < 3; k++)
            c[k] += s[k];
        if (fabs(s[0]) + fabs(s[1]) + fabs(s[2]) < 1e-6)
            return;
    }
}

wp_status wp_fisheye_find_circle(const wp_image *img, double *cx, double *cy,
                                 double *radius, double *rms, wp_error *err)
{
    int w = img->width, h = img->height;
    int nc = img->channels, colour = 0;
    for (int k = 0; k < nc && colour < 3; k++)
        if (k != img->alpha)
            colour++;
    if (w < 16 || h < 16 || colour == 0)
        return wp_error_set(err, WP_ERR_DATA,
                            "a %d×%d image is too small to find an image circle", w, h);
    size_t npx = (size_t)w * (size_t)h;
    float *L = malloc(npx * sizeof *L);
    int patch = (w < h ? w : h) / 20;
    if (patch < 2)
        patch = 2;
    size_t ncorner = 4 * (size_t)patch * (size_t)patch;
    float *tmp = malloc((npx > ncorner ? npx : ncorner) * sizeof *tmp);
    pt *p = malloc(2 * ((size_t)w + (size_t)h) * sizeof *p);
    bool *use = malloc(2 * ((size_t)w + (size_t)h) * sizeof *use);
    wp_status s = WP_OK;
    if (!L || !tmp || !p || !use) {
        s = wp_error_set(err, WP_ERR_INTERNAL, "out of memory finding the image circle");
        goto done;
    }
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            const float *v = wp_image_pixel(img, x, y);
            float sum = 0;
            int used = 0;
            for (int k = 0; k < nc && used < 3; k++)
                if (k != img->alpha) {
                    sum += isfinite(v[k]) ? v[k] : 0;
                    used++;
                }
            L[(size_t)y * w + x] = sum / (float)used;
        }
    size_t m = 0;
    for (int q = 0; q < 4; q++)
        for (int y = 0; y < patch; y++)
            for (int x = 0; x < patch; x++) {
                int X = q & 1 ? w - 1 - x : x, Y = q & 2 ? h - 1 - y : y;
                tmp[m++] = L[(size_t)Y * w + X];
            }
    float dark = median(tmp, m);
    for (size_t i = 0; i < m; i++)
        tmp[i] = fabsf(tmp[i] - dark);
    float noise = 1.4826f * median(tmp, m);
    memcpy(tmp, L, npx * sizeof *tmp);
    qsort(tmp, npx, sizeof *tmp, cmp_float);
    float bright = tmp[(size_t)(0.95 * (double)(npx - 1))];
    float contrast = bright - dark;
    if (!(contrast > 10 * noise) || !(contrast > 1e-6f * (fabsf(bright) + 1e-6f))) {
        s = wp_error_set(err, WP_ERR_DATA,
                         "no image circle: the corners are not a dark surround "
                         "(give the circle with --center and --radius)");
        goto done;
    }
    float lit = dark + fmaxf(6 * noise, 0.02f * contrast);
    size_t n = 0;
    for (int y = 0; y < h; y++) {
        const float *row = L + (size_t)y * w;
        double e = scan(row, 1, w, lit, dark);
        if (e >= 0)
            p[n++] = (pt){e, y + 0.5};
        e = scan(row + w - 1, -1, w, lit, dark);
        if (e >= 0)
            p[n++] = (pt){w - e, y + 0.5};
    }
    for (int x = 0; x < w; x++) {
        double e = scan(L + x, w, h, lit, dark);
        if (e >= 0)
            p[n++] = (pt){x + 0.5, e};
        e = scan(L + (size_t)(h - 1) * w + x, -(ptrdiff_t)w, h, lit, dark);
        if (e >= 0)
            p[n++] = (pt){x + 0.5, h - e};
    }
    if (n < 20) {
        s = wp_error_set(err, WP_ERR_DATA,
                         "no image circle: only %zu edge points against the dark "
                         "surround (give the circle with --center and --radius)", n);
        goto done;
    }
    for (size_t i = 0; i < n; i++)
        use[i] = true;
    double c[3];
    if (!fit_kasa(p, use, n, c)) {
        s = wp_error_set(err, WP_ERR_DATA, "no image circle: the edges fit no circle");
        goto done;
    }
    double sd = 0;
    for (int round = 0; round < 6; round++) {
        fit_geometric(p, use, n, c);
        size_t k = 0;
        for (size_t i = 0; i < n; i++)
            tmp[k++] = fabsf((float)(hypot(p[i].x - c[0], p[i].y - c[1]) - c[2]));
        /* σ from the points in use, so outliers do not widen it. */
        k = 0;
        for (size_t i = 0; i < n; i++)
            if (use[i])
                tmp[k++] = fabsf((float)(hypot(p[i].x - c[0], p[i].y - c[1]) - c[2]));
        sd = 1.4826 * median(tmp, k);
        double cut = fmax(3 * sd, 0.5);
        size_t kept = 0;
        for (size_t i = 0; i < n; i++) {
            use[i] = fabs(hypot(p[i].x - c[0], p[i].y - c[1]) - c[2]) <= cut;
            kept += use[i];
        }
        if (kept < 20) {
            s = wp_error_set(err, WP_ERR_DATA, "no image circle: the edges fit no circle");
            goto done;
        }
    }
    double se = 0;
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        if (use[i]) {
            double e = hypot(p[i].x - c[0], p[i].y - c[1]) - c[2];
            se += e * e;
            k++;
        }
    *cx = c[0];
    *cy = c[1];
    *radius = c[2];
    if (rms)
        *rms = sqrt(se / (double)k);
done:
    free(L);
    free(tmp);
    free(p);
    free(use);
    return s;
}
