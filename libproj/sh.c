/* sh.c — real spherical harmonics, projection and irradiance (see wp_sh.h).
 *
 * The basis is evaluated without trigonometry: sin^m θ · e^{imφ} is
 * (x + iy)^m, and P_l^m / sin^m θ is a polynomial in z from the usual
 * three-term recurrence, so Y_lm = K_lm · √2 · Re or Im (x + iy)^m ·
 * P̃_l^m(z). Projection is one pass over the texel list (each texel
 * weighted by its solid angle), in double precision.
 */
#include "wp_sh.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double factorial(int n)
{
    double f = 1;
    for (int i = 2; i <= n; i++)
        f *= i;
    return f;
}

void wp_sh_basis(int order, const double d[3], double *Y)
{
    const double x = d[0], y = d[1], z = d[2];
    double re = 1, im = 0; /* (x + iy)^m */
    double pmm = 1;        /* P̃_m^m = (2m − 1)!! */
    for (int m = 0; m <= order; m++) {
        if (m > 0) {
            double r2 = re * x - im * y;
            im = re * y + im * x;
            re = r2;
            pmm *= 2 * m - 1;
        }
        double p_prev = 0, p = pmm;
        for (int l = m; l <= order; l++) {
            if (l == m + 1) {
                p_prev = p;
                p = z * (2 * m + 1) * pmm;
            } else if (l > m + 1) {
                double pn = (z * (2 * l - 1) * p - (l + m - 1) * p_prev) / (l - m);
                p_prev = p;
                p = pn;
            }
            double K = sqrt((2 * l + 1) / (4 * M_PI) * factorial(l - m) / factorial(l + m));
            if (m == 0) {
                Y[l * (l + 1)] = K * p;
            } else {
                Y[l * (l + 1) + m] = M_SQRT2 * K * p * re;
                Y[l * (l + 1) - m] = M_SQRT2 * K * p * im;
            }
        }
    }
}

double wp_sh_cosine_factor(int l)
{
    if (l == 0)
        return M_PI;
    if (l == 1)
        return 2 * M_PI / 3;
    if (l % 2)
        return 0;
    double sign = (l / 2 - 1) % 2 ? -1 : 1;
    double h = factorial(l / 2);
    return 2 * M_PI * sign / ((l + 2) * (l - 1)) * factorial(l) / (pow(2, l) * h * h);
}

wp_status wp_sh_project(const wp_texels *t, int order, wp_sh *sh, wp_error *err)
{
    if (order < 0 || order > WP_SH_MAX_ORDER)
        return wp_error_set(err, WP_ERR_USAGE, "SH order %d out of range (0 to %d)",
                            order, WP_SH_MAX_ORDER);
    if (t->channels > WP_SH_MAX_CHANNELS)
        return wp_error_set(err, WP_ERR_USAGE, "%d channels: SH takes at most %d",
                            t->channels, WP_SH_MAX_CHANNELS);
    memset(sh, 0, sizeof *sh);
    sh->order = order;
    sh->channels = t->channels;
    const int n = wp_sh_count(order), C = t->channels;
    double Y[WP_SH_MAX_COEFFS];
    for (size_t k = 0; k < t->count; k++) {
        const double d[3] = {t->dir[3 * k], t->dir[3 * k + 1], t->dir[3 * k + 2]};
        wp_sh_basis(order, d, Y);
        const float *v = t->value + k * (size_t)C;
        const double w = t->weight[k];
        for (int i = 0; i < n; i++) {
            double yw = Y[i] * w;
            for (int c = 0; c < C; c++)
                sh->c[i][c] += yw * v[c];
        }
    }
    return WP_OK;
}

static void eval(const wp_sh *sh, const double d[3], bool irradiance, float *out)
{
    double Y[WP_SH_MAX_COEFFS], acc[WP_SH_MAX_CHANNELS] = {0};
    wp_sh_basis(sh->order, d, Y);
    for (int l = 0; l <= sh->order; l++) {
        double A = irradiance ? wp_sh_cosine_factor(l) / M_PI : 1;
        if (A == 0)
            continue;
        for (int m = -l; m <= l; m++) {
            int i = l * (l + 1) + m;
            for (int c = 0; c < sh->channels; c++)
                acc[c] += A * sh->c[i][c] * Y[i];
        }
    }
    for (int c = 0; c < sh->channels; c++)
        out[c] = (float)acc[c];
}

void wp_sh_diffuse(const wp_sh *sh, const double n[3], float *out)
{
    eval(sh, n, true, out);
}

void wp_sh_radiance(const wp_sh *sh, const double dir[3], float *out)
{
    eval(sh, dir, false, out);
}

static void diffuse_fn(const void *user, const double d[3], float *out)
{
    wp_sh_diffuse(user, d, out);
}

wp_status wp_sh_diffuse_source(wp_source **out, const wp_sh *sh, wp_error *err)
{
    return wp_source_create_fn(out, sh->channels, diffuse_fn, sh, err);
}

/* A growing string. */
typedef struct buf {
    char *s;
    size_t len, cap;
    bool failed;
} buf;

static void put(buf *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void put(buf *b, const char *fmt, ...)
{
    if (b->failed)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(b->s ? b->s + b->len : NULL, b->s ? b->cap - b->len : 0, fmt, ap);
        va_end(ap);
        if (n < 0) {
            b->failed = true;
            return;
        }
        if (b->s && b->len + (size_t)n < b->cap) {
            b->len += (size_t)n;
            return;
        }
        size_t cap = (b->cap ? b->cap * 2 : 4096) + (size_t)n;
        char *s = realloc(b->s, cap);
        if (!s) {
            b->failed = true;
            return;
        }
        b->s = s;
        b->cap = cap;
    }
}

static void put_table(buf *b, const wp_sh *sh, bool irradiance)
{
    put(b, "[\n");
    for (int l = 0; l <= sh->order; l++)
        for (int m = -l; m <= l; m++) {
            int i = l * (l + 1) + m;
            double A = irradiance ? wp_sh_cosine_factor(l) : 1;
            put(b, "    [");
            for (int c = 0; c < sh->channels; c++)
                put(b, "%s%.9g", c ? ", " : "", A * sh->c[i][c]);
            put(b, "]%s\n", i + 1 < wp_sh_count(sh->order) ? "," : "");
        }
    put(b, "  ]");
}

wp_status wp_sh_to_json(const wp_sh *sh, const char *const *names, char **out,
                        wp_error *err)
{
    buf b = {0};
    put(&b, "{\n  \"order\": %d,\n  \"quantity\": \"radiance\",\n", sh->order);
    put(&b, "  \"basis\": \"real spherical harmonics, orthonormal over the sphere, "
            "no Condon-Shortley phase; index l(l+1)+m\",\n");
    put(&b, "  \"frame\": \"worldproj (OpenEXR ImfEnvmap): +Y up, +Z the front "
            "(latlong centre), +X a quarter of the width from the left edge; "
            "Ramamoorthi-Hanrahan probe frame is (x, y, z) = (-X, Y, Z)\",\n");
    put(&b, "  \"channels\": [");
    for (int c = 0; c < sh->channels; c++) {
        const char *nm = names ? names[c] : NULL;
        char def[16];
        if (!nm || strpbrk(nm, "\"\\")) {
            snprintf(def, sizeof def, "C%d", c);
            nm = def;
        }
        put(&b, "%s\"%s\"", c ? ", " : "", nm);
    }
    put(&b, "],\n  \"coefficients\": ");
    put_table(&b, sh, false);
    put(&b, ",\n  \"cosine_factors\": [");
    for (int l = 0; l <= sh->order; l++)
        put(&b, "%s%.9g", l ? ", " : "", wp_sh_cosine_factor(l));
    put(&b, "],\n  \"irradiance\": ");
    put_table(&b, sh, true);
    put(&b, "\n}\n");
    if (b.failed) {
        free(b.s);
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    }
    *out = b.s;
    return WP_OK;
}
