/* circle.c — finding a circular fisheye's image circle (see
 * wp_fisheye_find_circle in wp_fisheye.h).
 *
 * Three steps, on brightness encoded perceptually (an image in linear
 * light, by its colour space's name, is raised to the power 1/2.2), so
 * that a photograph gives the same circle linearised or not. The surround: brightness (the mean of the colour channels)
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
 * That circle is then refined along 1440 rays from its centre: on each, the
 * outermost place where brightness falls outward at least half as steeply
 * as anywhere on the ray, since a lens housing or a dome's reflection may
 * glow softly round the image circle (the skycam photograph has such a
 * halo out to 1.3 radii) while the circle's own edge is sharp; the same
 * circle with the most of those points within 1.5 px (RANSAC over
 * triples) is refitted on them.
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

static float bilinear(const float *L, int w, int h, double x, double y)
{
    double fx = x - 0.5, fy = y - 0.5;
    int x0 = (int)floor(fx), y0 = (int)floor(fy);
    if (x0 < 0 || y0 < 0 || x0 + 1 >= w || y0 + 1 >= h)
        return NAN;
    double tx = fx - x0, ty = fy - y0;
    const float *q = L + (size_t)y0 * w + x0;
    return (float)((1 - tx) * (1 - ty) * q[0] + tx * (1 - ty) * q[1] +
                   (1 - tx) * ty * q[w] + tx * ty * q[w + 1]);
}

/* Along rays from circle c, from outside in, the first strong fall of
 * brightness (at least half the ray's strongest), located to a fraction
 * of a step by a parabola through the peak. Rays that leave the frame
 * before the circle are skipped. */
static size_t refine_points(const float *L, int w, int h, const double c[3], pt *out,
                            size_t max)
{
    enum { RAYS = 1440, MAXS = 4096 };
    const double step = 0.5;
    double r0 = c[2] * 1.1 + 4, r1 = c[2] * 0.6;
    int ns = (int)((r0 - r1) / step) + 1;
    if (ns > MAXS)
        ns = MAXS;
    float prof[MAXS], grad[MAXS];
    size_t n = 0;
    for (int k = 0; k < RAYS && n < max; k++) {
        double a = 2 * M_PI * k / RAYS, ux = cos(a), uy = sin(a);
        bool ok = true;
        for (int i = 0; i < ns && ok; i++) {
            double rr = r0 - i * step;
            prof[i] = bilinear(L, w, h, c[0] + rr * ux, c[1] + rr * uy);
            ok = isfinite(prof[i]);
        }
        if (!ok)
            continue;
        float best = 0;
        for (int i = 2; i < ns - 2; i++) {
            /* brightness rising inward = falling outward */
            grad[i] = (prof[i + 1] + prof[i + 2]) - (prof[i - 1] + prof[i - 2]);
            best = fmaxf(best, grad[i]);
        }
        if (!(best > 0))
            continue;
        for (int i = 3; i < ns - 3; i++)
            if (grad[i] >= 0.5f * best && grad[i] >= grad[i - 1] && grad[i] >= grad[i + 1]) {
                double y0 = grad[i - 1], y1 = grad[i], y2 = grad[i + 1];
                double den = y0 - 2 * y1 + y2, off = den < 0 ? 0.5 * (y0 - y2) / den : 0;
                double rr = r0 - (i + off) * step;
                out[n++] = (pt){c[0] + rr * ux, c[1] + rr * uy};
                break;
            }
    }
    return n;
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
    size_t npts = 2 * ((size_t)w + (size_t)h) + 1440;
    pt *p = malloc(npts * sizeof *p);
    bool *use = malloc(npts * sizeof *use);
    wp_status s = WP_OK;
    if (!L || !tmp || !p || !use) {
        s = wp_error_set(err, WP_ERR_INTERNAL, "out of memory finding the image circle");
        goto done;
    }
    bool encode = false;
    for (const char *c = img->colorspace; *c && !encode; c++)
        encode = (c[0] == 'l' || c[0] == 'L') && (c[1] == 'i' || c[1] == 'I') &&
                 (c[2] == 'n' || c[2] == 'N');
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
            float v0 = sum / (float)used;
            /* Edges are judged on a perceptual scale, whatever the image
             * is held in: linear light is encoded with a 1/2.2 power. */
            L[(size_t)y * w + x] = encode ? powf(fmaxf(v0, 0.0f), 1 / 2.2f) : v0;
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
    /* Refine: the sharpest fall of brightness along rays from that circle
     * (a lens housing or a dome's reflection can glow round the image
     * circle, softly; the circle's own edge is sharp). */
    n = refine_points(L, w, h, c, p, npts);
    if (n >= 40) {
        /* RANSAC: the circle through three points that most others lie
         * within 1.5 px of (deterministic sampling), then the robust fit
         * on its inliers. */
        unsigned seed = 2463534242u;
        size_t best = 0;
        double cb[3] = {c[0], c[1], c[2]};
        for (int it = 0; it < 600; it++) {
            size_t ix[3];
            for (int q = 0; q < 3; q++) {
                seed ^= seed << 13, seed ^= seed >> 17, seed ^= seed << 5;
                ix[q] = seed % n;
            }
            double ax = p[ix[0]].x, ay = p[ix[0]].y, bx = p[ix[1]].x, by = p[ix[1]].y;
            double qx = p[ix[2]].x, qy = p[ix[2]].y;
            double d = 2 * (ax * (by - qy) + bx * (qy - ay) + qx * (ay - by));
            if (fabs(d) < 1e-9)
                continue;
            double a2 = ax * ax + ay * ay, b2 = bx * bx + by * by, q2 = qx * qx + qy * qy;
            double ux = (a2 * (by - qy) + b2 * (qy - ay) + q2 * (ay - by)) / d;
            double uy = (a2 * (qx - bx) + b2 * (ax - qx) + q2 * (bx - ax)) / d;
            double ur = hypot(ax - ux, ay - uy);
            if (!(ur > 0.5 * c[2] && ur < 1.5 * c[2]))
                continue;
            size_t in = 0;
            for (size_t i = 0; i < n; i++)
                in += fabs(hypot(p[i].x - ux, p[i].y - uy) - ur) < 1.5;
            if (in > best) {
                best = in;
                cb[0] = ux, cb[1] = uy, cb[2] = ur;
            }
        }
        if (best >= 20) {
            for (int round = 0; round < 4; round++) {
                double cut = round == 0 ? 1.5 : fmax(3 * sd, 0.5);
                size_t kept = 0;
                for (size_t i = 0; i < n; i++) {
                    use[i] = fabs(hypot(p[i].x - cb[0], p[i].y - cb[1]) - cb[2]) <= cut;
                    kept += use[i];
                }
                if (kept < 20)
                    break;
                fit_geometric(p, use, n, cb);
                size_t kk = 0;
                for (size_t i = 0; i < n; i++)
                    if (use[i])
                        tmp[kk++] = fabsf((float)(hypot(p[i].x - cb[0], p[i].y - cb[1]) - cb[2]));
                sd = 1.4826 * median(tmp, kk);
            }
            memcpy(c, cb, sizeof cb);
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
