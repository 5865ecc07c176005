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

/* The constants of the basis, indexed l(l+1) + |m|: K_lm (√2 K_lm for
 * m ≠ 0) and the recurrence's (2l − 1)/(l − m) and (l + m − 1)/(l − m). */
typedef struct consts {
    int order;
    double K[WP_SH_MAX_COEFFS], a[WP_SH_MAX_COEFFS], b[WP_SH_MAX_COEFFS];
} consts;

static void consts_init(consts *k, int order)
{
    k->order = order;
    for (int l = 0; l <= order; l++)
        for (int m = 0; m <= l; m++) {
            int i = l * (l + 1) + m;
            k->K[i] = (m ? M_SQRT2 : 1) *
                      sqrt((2 * l + 1) / (4 * M_PI) * factorial(l - m) / factorial(l + m));
            k->a[i] = l > m ? (2.0 * l - 1) / (l - m) : 0;
            k->b[i] = l > m ? (l + m - 1.0) / (l - m) : 0;
        }
}

static void basis(const consts *k, const double d[3], double *Y)
{
    const int order = k->order;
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
            const int i = l * (l + 1) + m;
            if (l == m + 1) {
                p_prev = p;
                p = z * (2 * m + 1) * pmm;
            } else if (l > m + 1) {
                double pn = k->a[i] * z * p - k->b[i] * p_prev;
                p_prev = p;
                p = pn;
            }
            double kp = k->K[i] * p;
            if (m == 0) {
                Y[i] = kp;
            } else {
                Y[i] = kp * re;
                Y[i - 2 * m] = kp * im;
            }
        }
    }
}

void wp_sh_basis(int order, const double d[3], double *Y)
{
    consts k;
    consts_init(&k, order);
    basis(&k, d, Y);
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

static wp_status check(int order, int channels, wp_sh *sh, wp_error *err)
{
    if (order < 0 || order > WP_SH_MAX_ORDER)
        return wp_error_set(err, WP_ERR_USAGE, "SH order %d out of range (0 to %d)",
                            order, WP_SH_MAX_ORDER);
    if (channels > WP_SH_MAX_CHANNELS)
        return wp_error_set(err, WP_ERR_USAGE, "%d channels: SH takes at most %d",
                            channels, WP_SH_MAX_CHANNELS);
    memset(sh, 0, sizeof *sh);
    sh->order = order;
    sh->channels = channels;
    return WP_OK;
}

/* acc[c][i] += Y_i(d) · w · v[c] (channel-major, so that the loop over
 * coefficients vectorises). */
static void accumulate(const consts *k, const double d[3], double w, const float *v, int C,
                       double (*acc)[WP_SH_MAX_COEFFS])
{
    double Y[WP_SH_MAX_COEFFS];
    basis(k, d, Y);
    const int n = wp_sh_count(k->order);
    for (int c = 0; c < C; c++) {
        const double wv = w * v[c];
        for (int i = 0; i < n; i++)
            acc[c][i] += Y[i] * wv;
    }
}

static void add_transposed(wp_sh *sh, double (*acc)[WP_SH_MAX_COEFFS])
{
    for (int i = 0; i < wp_sh_count(sh->order); i++)
        for (int c = 0; c < sh->channels; c++)
            sh->c[i][c] += acc[c][i];
}

wp_status wp_sh_project(const wp_texels *t, int order, wp_sh *sh, wp_error *err)
{
    wp_status s = check(order, t->channels, sh, err);
    if (s != WP_OK)
        return s;
    consts k;
    consts_init(&k, order);
    double acc[WP_SH_MAX_CHANNELS][WP_SH_MAX_COEFFS] = {{0}};
    for (size_t q = 0; q < t->count; q++) {
        const double d[3] = {t->dir[3 * q], t->dir[3 * q + 1], t->dir[3 * q + 2]};
        accumulate(&k, d, t->weight[q], t->value + q * (size_t)t->channels, t->channels, acc);
    }
    add_transposed(sh, acc);
    return WP_OK;
}

wp_status wp_sh_project_source(const wp_source *src, int order, wp_sh *sh, wp_error *err)
{
    if (src->planes == 0)
        return wp_error_set(err, WP_ERR_USAGE, "SH projection needs an image source");
    wp_status s = check(order, src->channels, sh, err);
    if (s != WP_OK)
        return s;
    const wp_proj *proj = &src->proj;
    const int W = proj->width, C = src->channels;
    consts k;
    consts_init(&k, order);
    double *dir = malloc(sizeof(double) * 4 * (size_t)W);
    if (!dir)
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    double *om = dir + 3 * (size_t)W;
    for (int p = 0; p < src->planes; p++)
        for (int y = 0; y < proj->height; y++) {
            /* Per-row partial sums keep the double sums' rounding small. */
            double row[WP_SH_MAX_CHANNELS][WP_SH_MAX_COEFFS] = {{0}};
            wp_texel_row(proj, p, y, dir, om);
            const float *v = src->plane[p].origin + (size_t)y * src->plane[p].stride;
            for (int x = 0; x < W; x++)
                if (om[x] > 0)
                    accumulate(&k, dir + 3 * x, om[x], v + (size_t)x * C, C, row);
            add_transposed(sh, row);
        }
    free(dir);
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

/* The basis constants of l ≤ 2 (Y_lm = K · the polynomial of
 * wp_sh_to_engine's order). */
static const double K2[9] = {0.28209479177387814, 0.4886025119029199, 0.4886025119029199,
                             0.4886025119029199,  1.0925484305920792, 1.0925484305920792,
                             0.31539156525252005, 1.0925484305920792, 0.5462742152960396};
static const char *const lm_name[9] = {"L00",  "L1-1", "L10", "L11", "L2-2",
                                       "L2-1", "L20",  "L21", "L22"};

int wp_sh_format_parse(const char *name)
{
    static const char *const names[] = {"filament", "three", "c", "glsl"};
    for (int i = 0; i < 4; i++)
        if (!strcmp(name, names[i]))
            return i;
    return -1;
}

/* Coefficient i, channel c of three (one channel spread). */
static double rgb(const wp_sh *sh, int i, int c)
{
    return sh->c[i][sh->channels >= 3 ? c : 0];
}

wp_status wp_sh_to_engine(const wp_sh *sh, wp_sh_format format, char **out, wp_error *err)
{
    *out = NULL;
    if (sh->order < 2)
        return wp_error_set(err, WP_ERR_USAGE,
                            "engine SH formats hold nine coefficients: --order 2 or more");
    buf b = {0};
    double pre[9][3];
    for (int i = 0; i < 9; i++) {
        int l = i == 0 ? 0 : i < 4 ? 1 : 2;
        for (int c = 0; c < 3; c++)
            pre[i][c] = wp_sh_cosine_factor(l) / M_PI * K2[i] * rgb(sh, i, c);
    }
    switch (format) {
    case WP_SH_FILAMENT:
        for (int i = 0; i < 9; i++) {
            /* the GL frame's x is −X: terms odd in x change sign */
            double s = (i == 3 || i == 4 || i == 7) ? -1 : 1;
            put(&b, "(%.15f, %.15f, %.15f); // %s, irradiance, pre-scaled base\n", s * pre[i][0],
                s * pre[i][1], s * pre[i][2], lm_name[i]);
        }
        break;
    case WP_SH_THREE:
        put(&b, "{\n  \"metadata\": {\"version\": 4.6, \"type\": \"Object\", "
                "\"generator\": \"worldproj diffusemap\"},\n");
        put(&b, "  \"object\": {\n    \"uuid\": \"2b6e3c2a-8f1d-4c3e-9a57-0d1f2e3a4b5c\",\n"
                "    \"type\": \"LightProbe\",\n    \"layers\": 1,\n"
                "    \"matrix\": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1],\n"
                "    \"intensity\": 1,\n    \"sh\": [");
        for (int i = 0; i < 9; i++)
            for (int c = 0; c < 3; c++)
                put(&b, "%s%.9g", i || c ? ", " : "", rgb(sh, i, c));
        put(&b, "],\n    \"userData\": {\"worldproj\": \"radiance coefficients L_lm, "
                "orthonormal real SH (three.js SphericalHarmonics3), cosine lobe not "
                "folded in; frame: three.js world = worldproj (+Y up, +Z front)\"}\n  }\n}\n");
        break;
    case WP_SH_C:
    case WP_SH_GLSL: {
        bool c = format == WP_SH_C;
        put(&b, "/* Diffuse illumination from worldproj diffusemap, nine RGB triples:\n"
                " * D(n) = E(n)/pi = sh[0] + sh[1] n.y + sh[2] n.z + sh[3] n.x\n"
                " *      + sh[4] n.x n.y + sh[5] n.y n.z + sh[6] (3 n.z^2 - 1)\n"
                " *      + sh[7] n.x n.z + sh[8] (n.x^2 - n.y^2)\n"
                " * for a unit normal n in worldproj's frame (+Y up, +Z front, +X a\n"
                " * quarter of a panorama's width from its left edge). Pre-scaled: each\n"
                " * is (A_l/pi) K_lm L_lm, the cosine lobe (A_l) and the orthonormal\n"
                " * basis constants (K_lm) folded in, as Filament's cmgen does. */\n");
        put(&b, c ? "static const float worldproj_sh[9][3] = {\n"
                  : "const vec3 worldproj_sh[9] = vec3[9](\n");
        for (int i = 0; i < 9; i++)
            put(&b, c ? "    {%.9gf, %.9gf, %.9gf}%s /* %s */\n" : "    vec3(%.9g, %.9g, %.9g)%s // %s\n",
                pre[i][0], pre[i][1], pre[i][2], i < 8 ? "," : "", lm_name[i]);
        put(&b, c ? "};\n" : ");\n");
        break;
    }
    }
    if (b.failed) {
        free(b.s);
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    }
    *out = b.s;
    return WP_OK;
}
