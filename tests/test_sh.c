/* test_sh.c — spherical harmonics and the exact diffuse convolution:
 * the basis against Ramamoorthi & Hanrahan's formulas, projections of a
 * constant and of single basis functions (exact coefficients), a small
 * bright light against the cosine law, SH against the exact convolution on
 * the real HDR panoramas, and Debevec's rnl_probe against the published
 * "Eucalyptus Grove" table. */
#include "check.h"
#include "worldproj.h"

#include <string.h>

typedef struct fill {
    int kind, index, order;
    double light[3], cos_radius, radiance;
} fill;

/* A latlong image whose pixel centres hold fn(direction). */
static wp_source *make(int h, const fill *f)
{
    wp_error err = {0};
    wp_image *img = NULL;
    wp_proj p;
    wp_proj_init(&p, &wp_proj_latlong, 2 * h, h, &err);
    wp_image_create(&img, 2 * h, h, 1, &err);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < 2 * h; x++) {
            double d[3], Y[WP_SH_MAX_COEFFS];
            wp_proj_to_dir(&p, 0, x + 0.5, y + 0.5, d, NULL);
            float *v = wp_image_pixel(img, x, y);
            if (f->kind == 0) {
                v[0] = 1;
            } else if (f->kind == 1) {
                wp_sh_basis(f->order, d, Y);
                v[0] = (float)Y[f->index];
            } else {
                double c = d[0] * f->light[0] + d[1] * f->light[1] + d[2] * f->light[2];
                v[0] = c >= f->cos_radius ? (float)f->radiance : 0;
            }
        }
    wp_source *src = NULL;
    wp_image *imgs[1] = {img};
    CHECK(wp_source_create(&src, &p, imgs, &err) == WP_OK, "%s", err.msg);
    wp_image_destroy(img);
    return src;
}

static void basis_formulas(void)
{
    const double d0[3] = {0.48, -0.6, 0.64};
    const double x = d0[0], y = d0[1], z = d0[2];
    const double want[9] = {0.282095, 0.488603 * y, 0.488603 * z, 0.488603 * x,
                            1.092548 * x * y, 1.092548 * y * z,
                            0.315392 * (3 * z * z - 1), 1.092548 * x * z,
                            0.546274 * (x * x - y * y)};
    double Y[WP_SH_MAX_COEFFS];
    wp_sh_basis(2, d0, Y);
    for (int i = 0; i < 9; i++)
        CHECK_NEAR(Y[i], want[i], 2e-6, "Ramamoorthi-Hanrahan basis");
    CHECK_NEAR(wp_sh_cosine_factor(0), M_PI, 1e-12, "A0");
    CHECK_NEAR(wp_sh_cosine_factor(1), 2 * M_PI / 3, 1e-12, "A1");
    CHECK_NEAR(wp_sh_cosine_factor(2), M_PI / 4, 1e-12, "A2");
    CHECK_NEAR(wp_sh_cosine_factor(3), 0, 1e-12, "A3");
    CHECK_NEAR(wp_sh_cosine_factor(4), -M_PI / 24, 1e-12, "A4");
}

static void constant_and_basis(void)
{
    wp_error err = {0};
    fill f = {0};
    wp_source *src = make(128, &f);
    wp_texels *t = NULL;
    wp_sh sh;
    CHECK(wp_texels_create(&t, src, &err) == WP_OK, "%s", err.msg);
    double total = 0;
    for (size_t k = 0; k < t->count; k++)
        total += t->weight[k];
    CHECK_NEAR(total, 4 * M_PI, 1e-3, "texel solid angles sum to 4π");
    wp_sh_project(t, 2, &sh, &err);
    CHECK_NEAR(sh.c[0][0], sqrt(4 * M_PI), 1e-3, "constant: L00 = √(4π)");
    for (int i = 1; i < 9; i++)
        CHECK_NEAR(sh.c[i][0], 0, 5e-4, "constant: other coefficients (midpoint solid angles)");
    const double n[3] = {0.6, 0.8, 0};
    float v;
    wp_sh_diffuse(&sh, n, &v);
    CHECK_NEAR(v, 1, 1e-4, "constant radiance 1 gives diffuse value 1 (SH)");
    wp_convolve_diffuse(t, n, &v);
    CHECK_NEAR(v, 1, 1e-3, "... and exactly");
    wp_texels_destroy(t);
    wp_source_destroy(src);

    /* Order 4: each basis function projects onto itself alone. */
    double worst = 0;
    for (int i = 0; i < wp_sh_count(4); i++) {
        fill g = {.kind = 1, .index = i, .order = 4};
        src = make(128, &g);
        wp_texels_create(&t, src, &err);
        wp_sh_project(t, 4, &sh, &err);
        static wp_sh direct;
        CHECK(wp_sh_project_source(src, 4, &direct, &err) == WP_OK, "%s", err.msg);
        for (int j = 0; j < wp_sh_count(4); j++) {
            double e = fabs(sh.c[j][0] - (i == j));
            worst = e > worst ? e : worst;
            CHECK(e < 2e-3, "basis %d projects to %g at %d", i, sh.c[j][0], j);
            CHECK(fabs(direct.c[j][0] - sh.c[j][0]) < 1e-6,
                  "basis %d at %d: the source's sum %g, the texel list's %g", i, j,
                  direct.c[j][0], sh.c[j][0]);
        }
        wp_texels_destroy(t);
        wp_source_destroy(src);
    }
    printf("single basis functions (order 4, 256x128): worst coefficient error %.2g\n", worst);
}

/* The exact method's reduced cube holds area means: from a cube of twice
 * its face, exactly the 2x2 box means (no blur across texels). */
static void reduced_is_area_mean(void)
{
    wp_error err = {0};
    wp_proj p;
    wp_proj_init(&p, &wp_proj_cube, 32, 32, &err);
    wp_image *f[6] = {0};
    unsigned r = 1;
    for (int i = 0; i < 6; i++) {
        wp_image_create(&f[i], 32, 32, 1, &err);
        for (int j = 0; j < 32 * 32; j++) {
            r = r * 1103515245u + 12345u;
            wp_image_pixel(f[i], j % 32, j / 32)[0] = (float)((r >> 16) % 1000) / 100.0f;
        }
    }
    wp_source *src = NULL;
    CHECK(wp_source_create(&src, &p, f, &err) == WP_OK, "%s", err.msg);
    wp_image *half[6] = {0};
    CHECK(wp_cube_area_mean(src, 16, 1, half, &err) == WP_OK, "%s", err.msg);
    double worst = 0;
    for (int i = 0; i < 6; i++)
        for (int y = 0; y < 16; y++)
            for (int x = 0; x < 16; x++) {
                double m = 0.25 * (wp_image_pixel(f[i], 2 * x, 2 * y)[0] +
                                   wp_image_pixel(f[i], 2 * x + 1, 2 * y)[0] +
                                   wp_image_pixel(f[i], 2 * x, 2 * y + 1)[0] +
                                   wp_image_pixel(f[i], 2 * x + 1, 2 * y + 1)[0]);
                worst = fmax(worst, fabs(m - wp_image_pixel(half[i], x, y)[0]));
            }
    CHECK(worst < 1e-5, "reduced cube: worst difference from the 2x2 means %g", worst);
    for (int i = 0; i < 6; i++) {
        wp_image_destroy(f[i]);
        wp_image_destroy(half[i]);
    }
    wp_source_destroy(src);
}

static void small_light(void)
{
    wp_error err = {0};
    fill f = {.kind = 2, .light = {0.48, 0.6, 0.64}, .cos_radius = cos(3 * M_PI / 180),
              .radiance = 1000};
    wp_source *src = make(512, &f);
    wp_texels *t = NULL;
    wp_sh sh;
    wp_texels_create(&t, src, &err);
    wp_sh_project(t, 2, &sh, &err);
    double omega = 2 * M_PI * (1 - f.cos_radius);
    double peak = f.radiance * omega / M_PI, worst_exact = 0, worst_sh = 0;
    for (int i = 0; i < 200; i++) {
        double z = -1 + (i + 0.5) / 100, r = sqrt(1 - z * z), a = i * 2.399963;
        double n[3] = {r * cos(a), r * sin(a), z};
        double c = n[0] * f.light[0] + n[1] * f.light[1] + n[2] * f.light[2];
        double want = peak * (c > 0 ? c : 0);
        float ve, vs;
        wp_convolve_diffuse(t, n, &ve);
        wp_sh_diffuse(&sh, n, &vs);
        worst_exact = fmax(worst_exact, fabs(ve - want) / peak);
        worst_sh = fmax(worst_sh, fabs(vs - want) / peak);
    }
    printf("3-degree light vs cosine law: exact %.4f, SH order 2 %.4f of the peak\n",
           worst_exact, worst_sh);
    CHECK(worst_exact < 0.01, "exact convolution of a small light: %g", worst_exact);
    /* Order 2 is the clamped cosine truncated: its known worst case for a
     * point light is ≈ 0.1 of the peak (at the terminator and behind). */
    CHECK(worst_sh < 0.12, "SH order 2 of a small light: %g", worst_sh);
    wp_texels_destroy(t);
    wp_source_destroy(src);
}

static wp_source *read_env(const char *path, const wp_proj_class *cls)
{
    wp_error err = {0};
    wp_image *img = NULL;
    wp_read_options ro;
    wp_read_options_init(&ro);
    if (wp_image_read(&img, path, &ro, &err) != WP_OK)
        return NULL;
    wp_envmap_kind kind;
    wp_source *src = NULL;
    wp_image *imgs[1] = {img};
    if (wp_envmap_identify(img, cls ? cls->name : NULL, NULL, &wp_proj_latlong,
                           &kind, &err) != WP_OK ||
        wp_envmap_source(&src, imgs, 1, &kind, &err) != WP_OK)
        CHECK(0, "%s: %s", path, err.msg);
    wp_image_destroy(img);
    return src;
}

static void real_panoramas(const char *data)
{
    static const char *const files[] = {
        "polyhaven/venice_sunset_1k.hdr", "polyhaven/studio_small_03_1k.hdr",
        "ict_probulator/pisa.hdr",        "ict_probulator/uffizi.hdr",
        "ict_probulator/wells.hdr",       "openexr/StageEnvLatLong.exr",
        "debevec/rnl_probe.hdr",          NULL};
    printf("SH order 2 vs the exact convolution (every texel), 32x16 normals:\n"
           "  mean |error| / mean value, max |error| / max value\n");
    for (int i = 0; files[i]; i++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", data, files[i]);
        wp_source *src = read_env(path, strstr(files[i], "rnl") ? &wp_proj_angular : NULL);
        if (!src)
            continue;
        wp_error err = {0};
        wp_texels *t = NULL;
        wp_sh sh;
        wp_texels_create(&t, src, &err);
        wp_sh_project(t, 2, &sh, &err);
        double sum_e = 0, sum_v = 0, max_e = 0, max_v = 0;
        for (int y = 0; y < 16; y++)
            for (int x = 0; x < 32; x++) {
                double lat = M_PI / 2 - (y + 0.5) * M_PI / 16;
                double lon = M_PI - (x + 0.5) * M_PI / 16;
                double n[3] = {sin(lon) * cos(lat), sin(lat), cos(lon) * cos(lat)};
                float ve[WP_MAX_CHANNELS], vs[WP_MAX_CHANNELS];
                wp_convolve_diffuse(t, n, ve);
                wp_sh_diffuse(&sh, n, vs);
                double w = cos(lat);
                for (int c = 0; c < 3 && c < t->channels; c++) {
                    double e = fabs(ve[c] - vs[c]);
                    sum_e += w * e;
                    sum_v += w * ve[c];
                    max_e = fmax(max_e, e);
                    max_v = fmax(max_v, ve[c]);
                }
            }
        double mean = sum_e / sum_v, mx = max_e / max_v;
        printf("  %-34s %6.2f%%  %6.2f%%\n", files[i], 100 * mean, 100 * mx);
        /* Outdoors order 2 is within a few percent, as the literature
         * says; a studio lit by a few large softboxes reaches 8%. */
        CHECK(mean < 0.10 && mx < 0.12, "%s: SH order 2 error %.3f mean, %.3f max",
              files[i], mean, mx);
        wp_texels_destroy(t);
        wp_source_destroy(src);
    }
}

static void eucalyptus_grove(const char *data)
{
    static const double table[9][3] = {
        {.38, .43, .45},    {.29, .36, .41},    {.04, .03, .01},
        {-.10, -.10, -.09}, {-.06, -.06, -.04}, {.01, -.01, -.05},
        {-.09, -.13, -.15}, {-.06, -.05, -.04}, {.02, .00, -.05}};
    /* Terms odd in x change sign from our frame to theirs (x = −X). */
    static const int odd_in_x[9] = {0, 0, 0, 1, 1, 0, 0, 1, 0};
    char path[4096];
    snprintf(path, sizeof path, "%s/debevec/rnl_probe.hdr", data);
    wp_source *src = read_env(path, &wp_proj_angular);
    if (!src)
        return;
    wp_error err = {0};
    wp_texels *t = NULL;
    wp_sh sh;
    wp_texels_create(&t, src, &err);
    wp_sh_project(t, 2, &sh, &err);
    double worst = 0;
    printf("rnl_probe / 10 in Ramamoorthi & Hanrahan's frame vs their table:\n");
    for (int i = 0; i < 9; i++) {
        printf("  L%d ", i);
        for (int c = 0; c < 3; c++) {
            double v = sh.c[i][c] / 10 * (odd_in_x[i] ? -1 : 1);
            worst = fmax(worst, fabs(v - table[i][c]));
            printf(" %6.3f (%5.2f)", v, table[i][c]);
        }
        printf("\n");
    }
    printf("  worst difference %.3f\n", worst);
    /* The table has two decimals; the probe's resampling and the ≈10
     * exposure scale are not stated: allow 0.025. */
    CHECK(worst <= 0.025, "rnl_probe vs the published table: %.3f", worst);
    wp_texels_destroy(t);
    wp_source_destroy(src);
}

int main(void)
{
    basis_formulas();
    constant_and_basis();
    reduced_is_area_mean();
    small_light();
    const char *data = getenv("WORLDPROJ_DATA");
    char probe[4096];
    snprintf(probe, sizeof probe, "%s/debevec/rnl_probe.hdr", data ? data : "");
    FILE *fp = data ? fopen(probe, "rb") : NULL;
    if (!fp) {
        check_skip("test images not found ($WORLDPROJ_DATA): real panoramas not checked");
    } else {
        fclose(fp);
        real_panoramas(data);
        eucalyptus_grove(data);
    }
    return check_finish("sh");
}
