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
 * That first circle (often a halo's, or the frame's) is only a start. The
 * image circle is the outermost ring sharp edges draw round most of the
 * rays (find_ring): the outermost, since a lens that sees past the
 * horizon (the skycam's, about 194°: its 90° circle, r ≈ 825, has no edge
 * at all; its image circle, r ≈ 888, has a soft one, some 20 px wide)
 * shows a skyline, a rail or a roof as sharp rings inside it. Where the
 * scan's centre misled that search (buildings dark as the surround over a
 * side), it starts from the circle most rays' sharp edges agree on
 * (RANSAC over triples of candidates, edges along 1440 rays at four
 * scales). The candidates within 1.5 px of the ring (or, for a soft ring
 * few are that close to, within 1.5 + s/2 px) are refitted, dropping
 * those beyond 3 robust σ, and give the coverage and confidence.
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

/* Edge candidates along rays from circle c: every sharp fall of
 * brightness outward, found from outside in, at three scales. */
typedef struct cand {
    pt p;
    float w;   /* its fall against the ray's strongest at its scale, 0 … 1 */
    int ray;
    int scale; /* 1, 2 or 4: the edge's width, in units of 4 px */
} cand;

enum { RAYS = 1440, PER_RAY = 6, SCALES = 4 };

/* On each ray through [0.6, 1.15]·radius (plus margins), a candidate at
 * scale s (1, 2, 4) is a local maximum of the outward fall measured over
 * ±s px, at least `floor` and 5 % of the ray's strongest at that scale,
 * that is sharp for its scale: over ±4s px it falls at least 60 % of what
 * it falls over ±16s px, so a glow, a halo or a vignetted sky's slope is
 * not one, while an image circle's own edge, softened by the lens over
 * some 20 px (the skycam photograph's), is one at scale 2 or 4. Located
 * to a fraction of a step by a parabola through the peak. *inframe counts
 * the rays whose point on c lies in the frame. */
static size_t candidates(const float *L, int w, int h, const double c[3], float floor,
                         cand *out, int *inframe)
{
    enum { MAXS = 8192, NEAR = 8, FAR = 32, SMAX = 8 };
    const double step = 0.5;
    double r0 = c[2] * 1.15 + 4 + FAR * SMAX * step, r1 = fmax(c[2] * 0.6 - FAR * SMAX * step, 0);
    int ns = (int)((r0 - r1) / step) + 1;
    if (ns > MAXS)
        ns = MAXS;
    float *prof = malloc(2 * MAXS * sizeof *prof), *grad = prof + MAXS;
    double *cum = malloc(MAXS * sizeof *cum);
    int *gone = malloc(MAXS * sizeof *gone);
    size_t n = 0;
    *inframe = 0;
    if (!prof || !gone || !cum) {
        free(prof);
        free(gone);
        free(cum);
        return 0;
    }
    for (int k = 0; k < RAYS; k++) {
        double a = 2 * M_PI * k / RAYS, ux = cos(a), uy = sin(a);
        double ex = c[0] + c[2] * ux, ey = c[1] + c[2] * uy;
        if (ex >= 2 && ey >= 2 && ex <= w - 2 && ey <= h - 2)
            ++*inframe;
        for (int i = 0; i < ns; i++) {
            double rr = r0 - i * step;
            prof[i] = bilinear(L, w, h, c[0] + rr * ux, c[1] + rr * uy);
        }
        /* cum[i]: the sum of prof[0 … i−1] in the frame, gone[i] the
         * count of those past it (NaN). */
        cum[0] = 0;
        gone[0] = 0;
        for (int i = 0; i + 1 < ns; i++) {
            bool in = isfinite(prof[i]);
            cum[i + 1] = cum[i] + (in ? prof[i] : 0);
            gone[i + 1] = gone[i] + !in;
        }
        for (int s = 1; s <= SMAX; s *= 2) {
            int half = 2 * s, near = NEAR * s, far = FAR * s;
            float best = 0;
            for (int i = 0; i < ns; i++)
                grad[i] = 0;
            for (int i = far; i < ns - far; i++) {
                /* brightness rising inward = falling outward: the mean of
                 * the `half` samples inward less that of those outward,
                 * twice (a step of height H gives 2H at every scale) */
                float g = (float)(2 * ((cum[i + half + 1] - cum[i + 1]) - (cum[i] - cum[i - half])) /
                                  half);
                grad[i] = gone[i + half + 1] == gone[i - half] && isfinite(g) ? g : 0;
                best = fmaxf(best, grad[i]);
            }
            if (!(best > floor))
                continue;
            int got = 0;
            for (int i = far + 1; i < ns - far - 1 && got < PER_RAY; i++) {
                if (!(grad[i] >= 0.05f * best && grad[i] >= floor && grad[i] >= grad[i - 1] &&
                      grad[i] > grad[i + 1]))
                    continue;
                float nearf = prof[i + near] - prof[i - near],
                      farf = prof[i + near] - prof[i - far];
                if (!isfinite(nearf) || !(nearf >= 0.6f * farf))
                    continue;
                double y0 = grad[i - 1], y1 = grad[i], y2 = grad[i + 1];
                double den = y0 - 2 * y1 + y2, off = den < 0 ? 0.5 * (y0 - y2) / den : 0;
                double rr = r0 - (i + off) * step;
                out[n++] = (cand){{c[0] + rr * ux, c[1] + rr * uy}, grad[i] / best, k, s};
                got++;
            }
        }
    }
    free(prof);
    free(gone);
    free(cum);
    return n;
}

/* The rays that agree with circle c: on each, the candidate nearest the
 * circle if within `tol` px (use[i] set for it), scored 0.5 + ½·its
 * sharpness; returns the score, and the count of rays in *rays. */
static double agree(const cand *q, size_t n, const double c[3], double tol, bool *use,
                    int *rays)
{
    double score = 0;
    int count = 0;
    for (size_t i = 0; i < n;) {
        size_t j = i, best = n;
        double bd = tol;
        for (; j < n && q[j].ray == q[i].ray; j++) {
            if (use)
                use[j] = false;
            double d = fabs(hypot(q[j].p.x - c[0], q[j].p.y - c[1]) - c[2]);
            if (d <= bd)
                bd = d, best = j;
        }
        if (best < n) {
            score += 0.5 + 0.5 * q[best].w;
            count++;
            if (use)
                use[best] = true;
        }
        i = j;
    }
    if (rays)
        *rays = count;
    return score;
}

/* The image's outer ring: for a centre, the fall outward at radius r that
 * 35 % of the rays reach or pass (a ring the image circle's edge draws on
 * most of the rays, where trees or buildings do not hide it, while a
 * skyline, a fence or the sun is at one radius on few). Each ray's fall is
 * measured over ±s px (s = 1, 2, 4, 8; the largest result kept) and
 * counted only where it is sharp for its scale: the fall over ±2s px at
 * least 60 % of that from r − 2s to r + 8s (so a halo's or a glow's long
 * slope counts nothing), and not the foot of a longer fall from further in
 * (r − 8s to r − 2s falling more than 60 % of it: where a halo's ramp ends
 * in the surround). */
enum { RING_RAYS = 720 };


static float ring_fall(const float *L, int w, int h, double cx, double cy, double r, int s,
                       float *v)
{
    int m = 0;
    for (int k = 0; k < RING_RAYS; k++) {
        double a = 2 * M_PI * (k + 0.5) / RING_RAYS, ux = cos(a), uy = sin(a);
        float in = 0, out = 0;
        for (int t = 0; t < s; t++) {
            in += bilinear(L, w, h, cx + (r - t - 0.5) * ux, cy + (r - t - 0.5) * uy);
            out += bilinear(L, w, h, cx + (r + t + 0.5) * ux, cy + (r + t + 0.5) * uy);
        }
        float g = 2 * (in - out) / (float)s;
        float pin = bilinear(L, w, h, cx + (r - 2 * s) * ux, cy + (r - 2 * s) * uy);
        float pn = bilinear(L, w, h, cx + (r + 2 * s) * ux, cy + (r + 2 * s) * uy);
        float pf = bilinear(L, w, h, cx + (r + 8 * s) * ux, cy + (r + 8 * s) * uy);
        float pi = bilinear(L, w, h, cx + (r - 8 * s) * ux, cy + (r - 8 * s) * uy);
        if (!isfinite(g) || !isfinite(pin) || !isfinite(pn))
            continue; /* the ray leaves the frame */
        /* sharp for its scale: not falling on much further outward (a
         * halo's or a glow's slope), nor the end of a long fall from
         * further in (a halo's ramp ending in the surround) */
        if ((isfinite(pf) && !(pin - pn >= 0.6f * (pin - pf))) ||
            (isfinite(pi) && pi - pin > 0.6f * (pin - pn)))
            g = 0;
        v[m++] = g;
    }
    if (m < RING_RAYS / 8)
        return 0;
    qsort(v, (size_t)m, sizeof *v, cmp_float);
    return v[(size_t)(0.65 * (m - 1))];
}

static float ring_best(const float *L, int w, int h, const double c[3], int *scale, float *v)
{
    float best = -INFINITY;
    for (int s = 1; s <= 8; s *= 2) {
        float e = ring_fall(L, w, h, c[0], c[1], c[2], s, v);
        if (e > best)
            best = e, *scale = s;
    }
    return best;
}

/* From centre c (the scan's circle), the outermost ring (radii 0.5 … 1.2
 * of c's) whose fall is above `floor` and a local maximum, then centre and
 * radius moved (pattern search, 4 px down to 1/16 px; the centre within
 * 0.15, the radius within 0.05 radii) to the strongest ring there, *scale
 * the scale that gave it. The outermost, not the strongest: a lens that
 * sees below the horizon (the skycam's, about 194°) shows a skyline, a
 * rail or a roof's edge as sharp rings inside its image circle, whose own
 * edge is the outer, softer one. False when no ring stands out. */
static bool find_ring(const float *L, int w, int h, const double c[3], float floor,
                      double out[3], int *scale)
{
    int lo = (int)(0.5 * c[2]), hi = (int)(1.2 * c[2]) + 2, n = hi - lo + 1;
    float *e = malloc(((size_t)n + RING_RAYS) * sizeof *e), *v = e + n;
    if (!e)
        return false;
    for (int i = 0; i < n; i++) {
        int sc;
        double t[3] = {c[0], c[1], lo + i};
        e[i] = ring_best(L, w, h, t, &sc, v);
    }
    int pick = -1;
    for (int i = n - 2; i >= 1 && pick < 0; i--)
        if (e[i] > floor && e[i] >= e[i - 1] && e[i] >= e[i + 1])
            pick = i;
    if (pick < 0) {
        free(e);
        return false;
    }
    double u[3] = {c[0], c[1], lo + pick};
    int sc = 1;
    float best = ring_best(L, w, h, u, &sc, v);
    for (double step = 4; step >= 1.0 / 16; step /= 2)
        for (bool moved = true; moved;) {
            moved = false;
            for (int k = 0; k < 6; k++) {
                double t[3] = {u[0], u[1], u[2]};
                t[k / 2] += k & 1 ? -step : step;
                if (hypot(t[0] - c[0], t[1] - c[1]) > 0.15 * c[2] ||
                    fabs(t[2] - (lo + pick)) > 0.05 * t[2])
                    continue;
                int s2 = 1;
                float g = ring_best(L, w, h, t, &s2, v);
                if (g > best)
                    best = g, sc = s2, moved = true, memcpy(u, t, sizeof t);
            }
        }
    memcpy(out, u, sizeof u);
    *scale = sc;
    free(e);
    return true;
}

/* The widest run of rays, in degrees, with no agreeing candidate. */
static double widest_gap(const cand *q, size_t n, const bool *use)
{
    bool seen[RAYS] = {false};
    for (size_t i = 0; i < n; i++)
        if (use[i])
            seen[q[i].ray] = true;
    int first = -1, gap = 0, run = 0;
    for (int k = 0; k < 2 * RAYS; k++) {
        if (seen[k % RAYS]) {
            if (first < 0)
                first = k;
            run = 0;
        } else if (first >= 0 && ++run > gap) {
            gap = run;
        }
    }
    return first < 0 ? 360 : (gap > RAYS ? RAYS : gap) * 360.0 / RAYS;
}

wp_status wp_fisheye_find_circle(const wp_image *img, wp_circle *out, wp_error *err)
{
    *out = (wp_circle){0};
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
    size_t npts = 2 * ((size_t)w + (size_t)h), ncand = (size_t)RAYS * PER_RAY * SCALES;
    pt *p = malloc((npts > RAYS ? npts : RAYS) * sizeof *p);
    bool *use = malloc((npts > ncand ? npts : ncand) * sizeof *use);
    cand *q = malloc(ncand * sizeof *q);
    wp_status s = WP_OK;
    if (!L || !tmp || !p || !use || !q) {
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
    /* Then the image's outer ring (find_ring) from the scan's centre; where
     * the scan was misled (buildings dark as the surround over a side),
     * from the circle most rays' sharp edges agree on (RANSAC over triples
     * of candidates on different rays, deterministic sampling); the
     * candidates on the ring then place it to a fraction of a pixel. */
    int inframe = 0;
    n = candidates(L, w, h, c, fmaxf(8 * noise, 0.01f * contrast), q, &inframe);
    double cb[3] = {c[0], c[1], c[2]}, best = -1;
    int ring_scale = 1;
    unsigned seed = 2463534242u;
    for (int it = 0; n >= 3 && it < 1500; it++) {
        size_t ix[3];
        for (int k = 0; k < 3; k++) {
            seed ^= seed << 13, seed ^= seed >> 17, seed ^= seed << 5;
            ix[k] = seed % n;
        }
        if (q[ix[0]].ray == q[ix[1]].ray || q[ix[1]].ray == q[ix[2]].ray ||
            q[ix[0]].ray == q[ix[2]].ray)
            continue;
        double ax = q[ix[0]].p.x, ay = q[ix[0]].p.y, bx = q[ix[1]].p.x, by = q[ix[1]].p.y;
        double qx = q[ix[2]].p.x, qy = q[ix[2]].p.y;
        double d = 2 * (ax * (by - qy) + bx * (qy - ay) + qx * (ay - by));
        if (fabs(d) < 1e-9)
            continue;
        double a2 = ax * ax + ay * ay, b2 = bx * bx + by * by, q2 = qx * qx + qy * qy;
        double u[3] = {(a2 * (by - qy) + b2 * (qy - ay) + q2 * (ay - by)) / d,
                       (a2 * (qx - bx) + b2 * (ax - qx) + q2 * (bx - ax)) / d, 0};
        u[2] = hypot(ax - u[0], ay - u[1]);
        if (!(u[2] > 0.6 * c[2] && u[2] < 1.2 * c[2]) ||
            hypot(u[0] - c[0], u[1] - c[1]) > 0.2 * c[2])
            continue;
        double sc = agree(q, n, u, 1.5, NULL, NULL);
        if (sc > best)
            best = sc, memcpy(cb, u, sizeof cb);
    }
    {
        float floor = 0.02f * contrast;
        double ring[3];
        if (find_ring(L, w, h, c, floor, ring, &ring_scale) ||
            (best > 0 && find_ring(L, w, h, cb, floor, ring, &ring_scale))) {
            memcpy(cb, ring, sizeof cb);
            best = 1;
            n = candidates(L, w, h, cb, fmaxf(8 * noise, 0.01f * contrast), q, &inframe);
        }
    }
    int rays = 0;
    sd = 0.5;
    for (int round = 0; round < 5 && best > 0; round++) {
        double tol = round == 0 ? 1.5 : fmax(3 * sd, 0.75);
        agree(q, n, cb, tol, use, &rays);
        /* a soft ring (found at a large scale) may lie a few px off its
         * candidates: once, a wider net */
        if (round == 0 && ring_scale > 1 && rays < inframe / 4)
            agree(q, n, cb, 1.5 + 0.5 * ring_scale, use, &rays);
        if (rays < 20)
            break;
        double keep[3] = {cb[0], cb[1], cb[2]};
        pt *qp = p; /* the agreeing points, in the scan's buffer */
        size_t k = 0;
        for (size_t i = 0; i < n && k < RAYS; i++)
            if (use[i])
                qp[k++] = q[i].p;
        bool all[RAYS];
        for (size_t i = 0; i < k; i++)
            all[i] = true;
        fit_geometric(qp, all, k, cb);
        if (!(cb[2] > 0))
            memcpy(cb, keep, sizeof cb);
        for (size_t i = 0; i < k; i++)
            tmp[i] = fabsf((float)(hypot(qp[i].x - cb[0], qp[i].y - cb[1]) - cb[2]));
        sd = fmax(1.4826 * median(tmp, k), 0.05);
    }
    if (best > 0) {
        agree(q, n, cb, fmax(3 * sd, 0.75), use, &rays);
        memcpy(c, cb, sizeof cb);
    } else {
        rays = 0;
        for (size_t i = 0; i < n; i++)
            use[i] = false;
    }
    double se = 0;
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        if (use[i]) {
            double e = hypot(q[i].p.x - c[0], q[i].p.y - c[1]) - c[2];
            se += e * e;
            k++;
        }
    out->cx = c[0];
    out->cy = c[1];
    out->radius = c[2];
    out->rms = k ? sqrt(se / (double)k) : 0;
    /* Honesty: the share of the visible rim that shows a sharp edge on
     * the circle; scattered edges (a soft or ragged boundary, not a lens's
     * circle) and one short arc (which fixes the radius badly) lower it. */
    double gap = k ? widest_gap(q, n, use) : 360;
    out->coverage = inframe ? fmin(1.0, (double)rays / inframe) : 0;
    double rms_ok = fmax(0.5, 0.0015 * c[2]);
    out->confidence = out->coverage * (out->rms <= rms_ok ? 1 : rms_ok / out->rms) *
                      (gap <= 180 ? 1 : fmax(0, (300 - gap) / 120));
    if (!(out->confidence >= WP_CIRCLE_MIN_CONFIDENCE))
        s = wp_error_set(err, WP_ERR_DATA,
                         "the image circle is doubtful: centre (%.1f, %.1f) radius %.1f px "
                         "has a sharp edge on %.0f %% of its rim (largest gap %.0f°, rms "
                         "%.2f px; confidence %.2f): give it with --center and --radius",
                         c[0], c[1], c[2], 100 * out->coverage, gap, out->rms,
                         out->confidence);
done:
    free(L);
    free(tmp);
    free(p);
    free(use);
    free(q);
    return s;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median_of(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void wp_circle_median(const wp_circle *c, int n, wp_circle *out)
{
    *out = (wp_circle){0, 0, 0, 0, 1, 1};
    double *v = n > 0 ? malloc(sizeof *v * (size_t)n) : NULL;
    if (!v)
        return;
    for (int k = 0; k < 3; k++) {
        for (int i = 0; i < n; i++)
            v[i] = k == 0 ? c[i].cx : k == 1 ? c[i].cy : c[i].radius;
        double m = median_of(v, n);
        *(k == 0 ? &out->cx : k == 1 ? &out->cy : &out->radius) = m;
    }
    free(v);
}

double wp_circle_distance(const wp_circle *a, const wp_circle *b)
{
    return fmax(hypot(a->cx - b->cx, a->cy - b->cy), fabs(a->radius - b->radius));
}

double wp_circle_tolerance(const wp_circle *c)
{
    return fmax(2, 0.005 * c->radius);
}
