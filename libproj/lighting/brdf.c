/* brdf.c — the split-sum BRDF table (DFG) that real-time renderers pair
 * with a prefiltered cube (Karis, "Real Shading in Unreal Engine 4",
 * SIGGRAPH 2013; Lagarde & de Rousiers, "Moving Frostbite to PBR", 2014;
 * Filament's "Physically Based Rendering in Filament" §5.3), with the
 * directional albedo of the Charlie sheen lobe beside it (Estevez & Kulla,
 * "Production Friendly Microfacet Sheen BRDF", 2017; the lobe and
 * visibility glTF's KHR_materials_sheen and Khronos' glTF-IBL-Sampler
 * use).
 *
 * For a view at cos θv = μ from the normal and perceptual roughness r
 * (α = r²), the specular reflectance of the GGX microfacet BRDF under a
 * white environment, with Schlick's Fresnel F = F0 + (1 − F0)(1 − v·h)⁵,
 * is F0·A + B:
 *
 *   A = ∫ (1 − Fc) D(h) V(l, v) (n·l) dl,   B = ∫ Fc D(h) V(l, v) (n·l) dl,
 *
 * Fc = (1 − v·h)⁵, D the GGX distribution and V the height-correlated
 * Smith visibility G₂ / (4 (n·l)(n·v)) (Heitz 2014). Each is integrated by
 * importance sampling h from D(h)(n·h) over a fixed Hammersley set (so
 * the table is deterministic): a sample contributes V · 4 (v·h)(n·l)/(n·h).
 * The multiscatter form stores (B, A + B) instead, as Filament's DFG does:
 * the shader mixes the two by F0 and scales by 1 + F0 (1/(A + B) − 1) to
 * restore the energy single scattering loses.
 *
 * The sheen albedo is ∫ D_c(h) V_a(l, v) (n·l) dl with D_c = (2 + 1/α)
 * sin(θh)^(1/α) / 2π and Neubelt & Pettineo's V_a = 1 / (4 (n·l + n·v −
 * (n·l)(n·v))), integrated with l uniform over the hemisphere.
 */
#include "wp_prefilter.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define SAMPLES 4096

static double radical_inverse(uint32_t i)
{
    i = (i << 16) | (i >> 16);
    i = ((i & 0x55555555u) << 1) | ((i & 0xAAAAAAAAu) >> 1);
    i = ((i & 0x33333333u) << 2) | ((i & 0xCCCCCCCCu) >> 2);
    i = ((i & 0x0F0F0F0Fu) << 4) | ((i & 0xF0F0F0F0u) >> 4);
    i = ((i & 0x00FF00FFu) << 8) | ((i & 0xFF00FF00u) >> 8);
    return (double)i * 0x1p-32;
}

static double smith_correlated(double nv, double nl, double a2)
{
    return 0.5 / (nl * sqrt(nv * nv * (1 - a2) + a2) + nv * sqrt(nl * nl * (1 - a2) + a2));
}

/* One roughness for n values of n·v: the samples' half vectors (GGX) and
 * light directions (sheen) depend only on the roughness, so they are made
 * once for the row. */
static wp_status dfg_row(double roughness, int n, const double *nvs, double (*out)[3],
                         wp_error *err)
{
    double r = roughness < 0 ? 0 : roughness > 1 ? 1 : roughness;
    double a = r * r, a2 = a * a;
    double ac = a < 1e-6 ? 1e-6 : a; /* the sheen lobe's α, kept off 0 */
    double (*h)[3] = malloc(sizeof(double[6]) * SAMPLES);
    if (!h)
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    double (*l)[3] = h + SAMPLES;
    for (uint32_t i = 0; i < SAMPLES; i++) {
        double u = (i + 0.5) / SAMPLES, w = radical_inverse(i);
        double phi = 2 * M_PI * u, cp = cos(phi), sp = sin(phi);
        /* GGX: h from D(h)(n·h) */
        double ct = sqrt((1 - w) / (1 + (a2 - 1) * w)), st = sqrt(1 - ct * ct);
        h[i][0] = st * cp, h[i][1] = st * sp, h[i][2] = ct;
        /* sheen: l uniform over the hemisphere, pdf 1/2π (the lobe lies
         * near the horizon, where cosine weighting hardly samples) */
        double lc = 1 - w, ls = sqrt(1 - lc * lc);
        l[i][0] = ls * cp, l[i][1] = ls * sp, l[i][2] = lc;
    }
    for (int k = 0; k < n; k++) {
        double nv = nvs[k] < 1e-4 ? 1e-4 : nvs[k] > 1 ? 1 : nvs[k];
        const double v[3] = {sqrt(1 - nv * nv), 0, nv};
        double A = 0, B = 0, E = 0;
        for (uint32_t i = 0; i < SAMPLES; i++) {
            double vh = v[0] * h[i][0] + v[2] * h[i][2];
            double nl = 2 * vh * h[i][2] - v[2];
            if (nl > 0 && vh > 0) {
                double g = smith_correlated(nv, nl, a2) * 4 * vh * nl / h[i][2];
                double q = 1 - vh, fc = q * q * q * q * q;
                A += (1 - fc) * g;
                B += fc * g;
            }
            double hh[3] = {l[i][0] + v[0], l[i][1], l[i][2] + v[2]};
            double nh2 = hh[2] * hh[2] / (hh[0] * hh[0] + hh[1] * hh[1] + hh[2] * hh[2]);
            double sin2 = 1 - nh2;
            double d = (2 + 1 / ac) * pow(sin2 > 0 ? sin2 : 0, 0.5 / ac) / (2 * M_PI);
            E += 2 * M_PI * d * l[i][2] / (4 * (l[i][2] + nv - l[i][2] * nv));
        }
        out[k][0] = A / SAMPLES;
        out[k][1] = B / SAMPLES;
        out[k][2] = E / SAMPLES;
    }
    free(h);
    return WP_OK;
}

void wp_brdf_dfg(double nv, double roughness, double out[3])
{
    double o[1][3] = {{0, 0, 0}};
    (void)dfg_row(roughness, 1, &nv, o, NULL);
    memcpy(out, o[0], sizeof o[0]);
}

wp_status wp_brdf_lut(wp_image **out, int size, wp_brdf_form form, wp_error *err)
{
    *out = NULL;
    if (size < 1 || size > 4096)
        return wp_error_set(err, WP_ERR_USAGE, "BRDF table size %d (1 to 4096)", size);
    wp_status s = wp_image_create(out, size, size, 3, err);
    if (s != WP_OK)
        return s;
    wp_image *img = *out;
    double *nv = malloc(sizeof(double[4]) * (size_t)size);
    double (*d)[3] = (double (*)[3])(nv + size);
    if (!nv) {
        wp_image_destroy(img);
        *out = NULL;
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    }
    for (int x = 0; x < size; x++)
        nv[x] = (x + 0.5) / size;
    for (int y = 0; y < size && s == WP_OK; y++) {
        s = dfg_row((y + 0.5) / size, size, nv, d, err);
        for (int x = 0; s == WP_OK && x < size; x++) {
            float *p = wp_image_pixel(img, x, y);
            p[0] = (float)(form == WP_BRDF_MULTISCATTER ? d[x][1] : d[x][0]);
            p[1] = (float)(form == WP_BRDF_MULTISCATTER ? d[x][0] + d[x][1] : d[x][1]);
            p[2] = (float)d[x][2];
        }
    }
    free(nv);
    if (s != WP_OK) {
        wp_image_destroy(img);
        *out = NULL;
        return s;
    }
    img->type = WP_TYPE_FLOAT;
    s = wp_meta_set(&img->meta, "worldproj:brdf",
                    form == WP_BRDF_MULTISCATTER
                        ? "multiscatter DFG: R = B, G = A + B (Filament), B = Charlie sheen albedo"
                        : "split-sum DFG: R = A (scale of F0), G = B (bias), B = Charlie sheen albedo",
                    err);
    if (s == WP_OK)
        s = wp_meta_set(&img->meta, "worldproj:brdf-axes",
                        "x: n.v = (i + 0.5) / width; y: roughness = (j + 0.5) / height, "
                        "first row smoothest; GGX alpha = roughness^2, height-correlated Smith",
                        err);
    if (s != WP_OK) {
        wp_image_destroy(img);
        *out = NULL;
    }
    return s;
}
