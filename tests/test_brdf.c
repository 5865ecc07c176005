/* test_brdf.c — the split-sum BRDF table (libproj/lighting/brdf.c)
 * against a brute-force integration over the hemisphere: a midpoint grid
 * in (θh, φh) for the GGX terms (dl = 4 (v·h) dh), a grid in (θl, φl) for
 * the sheen albedo, each BRDF written out from its definition here. Also
 * the mirror limit (A = 1 − (1 − μ)⁵, B = (1 − μ)⁵), the closed form at
 * α = 1 head-on (A + B = 1 − ln 2), energy (A + B ≤ 1),
 * the table's axes and the multiscatter form.
 */
#include "wp_prefilter.h"

#include <math.h>
#include <string.h>

#include "check.h"

/* ∫ f (n·l) dl for the GGX BRDF D F G₂ / (4 (n·l)(n·v)), F0 = 0 and 1. */
static void brute_ggx(double mu, double r, double *A, double *B)
{
    const int NT = 6000, NP = 360;
    double a = r * r, a2 = a * a, v[3] = {sqrt(1 - mu * mu), 0, mu};
    double sa = 0, sb = 0;
    for (int i = 0; i < NT; i++) {
        double th = (i + 0.5) / NT * (M_PI / 2), ct = cos(th), st = sin(th);
        double q = ct * ct * (a2 - 1) + 1, D = a2 / (M_PI * q * q);
        for (int j = 0; j < NP; j++) {
            double ph = (j + 0.5) / NP * 2 * M_PI;
            double h[3] = {st * cos(ph), st * sin(ph), ct};
            double vh = v[0] * h[0] + v[2] * h[2];
            double nl = 2 * vh * h[2] - v[2];
            if (vh <= 0 || nl <= 0)
                continue;
            /* G₂: height-correlated Smith, Λ(x) = (√(1 + α² tan² x) − 1)/2 */
            double lv = (sqrt(1 + a2 * (1 - mu * mu) / (mu * mu)) - 1) / 2;
            double ll = (sqrt(1 + a2 * (1 - nl * nl) / (nl * nl)) - 1) / 2;
            double G = 1 / (1 + lv + ll);
            double f = D * G / (4 * nl * mu);
            double dl = 4 * vh * st * (M_PI / 2 / NT) * (2 * M_PI / NP);
            double fc = pow(1 - vh, 5);
            sa += (1 - fc) * f * nl * dl;
            sb += fc * f * nl * dl;
        }
    }
    *A = sa;
    *B = sb;
}

static double brute_sheen(double mu, double r)
{
    const int NT = 2000, NP = 720;
    double a = r * r, v[3] = {sqrt(1 - mu * mu), 0, mu}, s = 0;
    for (int i = 0; i < NT; i++) {
        double th = (i + 0.5) / NT * (M_PI / 2), ct = cos(th), st = sin(th);
        for (int j = 0; j < NP; j++) {
            double ph = (j + 0.5) / NP * 2 * M_PI;
            double l[3] = {st * cos(ph), st * sin(ph), ct};
            double h[3] = {l[0] + v[0], l[1], l[2] + v[2]};
            double nh = h[2] / sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
            double D = (2 + 1 / a) * pow(sqrt(fmax(0, 1 - nh * nh)), 1 / a) / (2 * M_PI);
            double V = 1 / (4 * (ct + mu - ct * mu));
            s += D * V * ct * st * (M_PI / 2 / NT) * (2 * M_PI / NP);
        }
    }
    return s;
}

int main(void)
{
    const double mus[] = {0.05, 0.3, 0.7, 1.0}, rs[] = {0.15, 0.4, 0.7, 1.0};
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double d[3], A, B;
            wp_brdf_dfg(mus[i], rs[j], d);
            brute_ggx(mus[i], rs[j], &A, &B);
            char what[64];
            snprintf(what, sizeof what, "A at mu %.2f r %.2f", mus[i], rs[j]);
            CHECK_NEAR(d[0], A, 4e-3, what);
            snprintf(what, sizeof what, "B at mu %.2f r %.2f", mus[i], rs[j]);
            CHECK_NEAR(d[1], B, 2e-3, what);
            CHECK(d[0] + d[1] <= 1 + 1e-6, "A + B = %g above 1", d[0] + d[1]);
            snprintf(what, sizeof what, "sheen at mu %.2f r %.2f", mus[i], rs[j]);
            CHECK_NEAR(d[2], brute_sheen(mus[i], rs[j]), 4e-3, what);
        }
    /* The mirror: one reflected direction, G = 1, v·h = μ. */
    for (int i = 0; i < 4; i++) {
        double d[3], fc = pow(1 - mus[i], 5);
        wp_brdf_dfg(mus[i], 0, d);
        CHECK_NEAR(d[0], 1 - fc, 1e-9, "mirror A");
        CHECK_NEAR(d[1], fc, 1e-9, "mirror B");
    }
    /* At α = 1, D = 1/π and G₂ = 2μ(n·l)/(μ + n·l): head-on, A + B =
     * ∫ (n·l)/(2π(1 + n·l)) dl = 1 − ln 2. */
    {
        double d[3];
        wp_brdf_dfg(1, 1, d);
        CHECK_NEAR(d[0] + d[1], 1 - log(2), 2e-3, "A + B at r = 1, head-on");
    }
    /* The table: its texel (i, j) is the function at ((i+½)/n, (j+½)/n). */
    wp_error err = {0};
    wp_image *lut = NULL, *ms = NULL;
    CHECK(wp_brdf_lut(&lut, 16, WP_BRDF_SPLIT, &err) == WP_OK, "lut: %s", err.msg);
    CHECK(wp_brdf_lut(&ms, 16, WP_BRDF_MULTISCATTER, &err) == WP_OK, "lut: %s", err.msg);
    if (lut && ms) {
        const int at[][2] = {{0, 0}, {15, 0}, {0, 15}, {3, 11}};
        for (int k = 0; k < 4; k++) {
            double d[3];
            int x = at[k][0], y = at[k][1];
            wp_brdf_dfg((x + 0.5) / 16, (y + 0.5) / 16, d);
            const float *p = wp_image_pixel(lut, x, y), *q = wp_image_pixel(ms, x, y);
            CHECK_NEAR(p[0], d[0], 1e-6, "table A");
            CHECK_NEAR(p[1], d[1], 1e-6, "table B");
            CHECK_NEAR(p[2], d[2], 1e-6, "table sheen");
            CHECK_NEAR(q[0], d[1], 1e-6, "multiscatter R = B");
            CHECK_NEAR(q[1], d[0] + d[1], 1e-6, "multiscatter G = A + B");
        }
        /* Smooth and head-on reflects almost everything; rough and grazing little. */
        CHECK(wp_image_pixel(lut, 15, 0)[0] > 0.95f, "smooth, head-on: A %g",
              wp_image_pixel(lut, 15, 0)[0]);
        CHECK(wp_image_pixel(lut, 15, 15)[0] < 0.5f, "rough, head-on: A %g",
              wp_image_pixel(lut, 15, 15)[0]);
        CHECK(wp_meta_get(&lut->meta, "worldproj:brdf-axes") != NULL, "axes metadata");
    }
    wp_image_destroy(lut);
    wp_image_destroy(ms);
    return check_finish("brdf");
}
