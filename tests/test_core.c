/* test_core.c — the small modules: errors and status codes, checked size
 * arithmetic, images and metadata, the built-in scenes, and the envmap
 * glue (identification from metadata, default sizes, tags, shape checks).
 */
#include "check.h"
#include "worldproj.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

static void errors(void)
{
    wp_error e = {0};
    CHECK(wp_error_set(&e, WP_ERR_DATA, "bad %d", 7) == WP_ERR_DATA, "set returns status");
    CHECK(!strcmp(e.msg, "bad 7"), "message formatted: %s", e.msg);
    wp_error_prefix(&e, "file.exr");
    CHECK(!strcmp(e.msg, "file.exr: bad 7"), "prefixed: %s", e.msg);
    wp_error_prefix(&e, "file.exr");
    CHECK(!strcmp(e.msg, "file.exr: bad 7"), "prefixed once only: %s", e.msg);
    char longname[2000];
    memset(longname, 'a', sizeof longname - 1);
    longname[sizeof longname - 1] = 0;
    wp_error_prefix(&e, longname);
    CHECK(strlen(e.msg) < WP_ERROR_MSG_SIZE, "a long prefix is cut, not overflowed");
    CHECK(wp_error_set(NULL, WP_ERR_IO, "x") == WP_ERR_IO, "NULL error is allowed");
    int codes[][2] = {{WP_OK, 0}, {WP_ERR_USAGE, 64}, {WP_ERR_DATA, 65}, {WP_ERR_NOINPUT, 66},
                      {WP_ERR_INTERNAL, 70}, {WP_ERR_CANTCREATE, 73}, {WP_ERR_IO, 74},
                      {WP_ERR_CONFIG, 78}};
    for (size_t i = 0; i < sizeof codes / sizeof codes[0]; i++)
        CHECK(wp_status_exit_code((wp_status)codes[i][0]) == codes[i][1], "exit code %d", codes[i][1]);
    size_t n;
    CHECK(wp_size_mul(&n, 1 << 20, 1 << 20) == 0 && n == (size_t)1 << 40, "mul");
    CHECK(wp_size_mul(&n, SIZE_MAX / 2, 3) != 0, "mul overflow caught");
    CHECK(wp_size_mul3(&n, SIZE_MAX / 4, 2, 3) != 0, "mul3 overflow caught");
}

static void images(void)
{
    wp_error e = {0};
    wp_image *img, *c;
    CHECK(wp_image_create(&img, 0, 4, 3, &e) == WP_ERR_DATA, "empty image refused");
    CHECK(wp_image_create(&img, 4, 4, 0, &e) == WP_ERR_DATA, "no channels refused");
    CHECK(wp_image_create(&img, 4, 4, WP_MAX_CHANNELS + 1, &e) == WP_ERR_DATA, "too many channels");
    CHECK(wp_image_create(&img, 1 << 30, 1 << 30, 64, &e) != WP_OK, "huge image refused");
    CHECK(wp_image_create(&img, 5, 3, 4, &e) == WP_OK, "create");
    CHECK(img->alpha == 3 && !strcmp(img->chname[3], "A") && !strcmp(img->chname[0], "R"),
          "RGBA names and alpha");
    CHECK(img->stride == 20 && img->data[59] == 0, "stride and zero fill");
    wp_image_pixel(img, 4, 2)[3] = 7;
    CHECK(img->data[2 * 20 + 4 * 4 + 3] == 7, "pixel addressing");
    CHECK(wp_meta_set(&img->meta, "envmap", "cube", &e) == WP_OK, "meta set");
    CHECK(wp_meta_set(&img->meta, "envmap", "latlong", &e) == WP_OK, "meta replace");
    CHECK(img->meta.count == 1 && !strcmp(wp_meta_get(&img->meta, "envmap"), "latlong"), "meta get");
    CHECK(wp_image_clone(&c, img, &e) == WP_OK && wp_image_pixel(c, 4, 2)[3] == 7 &&
              !strcmp(wp_meta_get(&c->meta, "envmap"), "latlong"),
          "clone copies pixels and metadata");
    wp_meta_remove(&img->meta, "envmap");
    CHECK(wp_meta_get(&img->meta, "envmap") == NULL, "meta remove");
    for (int i = 0; i < WP_META_MAX; i++) {
        char k[16];
        snprintf(k, sizeof k, "k%d", i);
        wp_meta_set(&img->meta, k, "v", &e);
    }
    CHECK(wp_meta_set(&img->meta, "one-more", "v", &e) == WP_ERR_DATA, "meta full");
    char big[WP_META_VALUE_SIZE + 10];
    memset(big, 'x', sizeof big - 1);
    big[sizeof big - 1] = 0;
    CHECK(wp_meta_set(&c->meta, "big", big, &e) == WP_ERR_DATA, "meta value too long");
    CHECK(wp_pixeltype_parse("half") == WP_TYPE_HALF && wp_pixeltype_parse("x") == WP_TYPE_UNKNOWN &&
              !strcmp(wp_pixeltype_name(WP_TYPE_UINT16), "uint16"),
          "pixel type names");
    wp_image_destroy(img);
    wp_image_destroy(c);
    wp_image_destroy(NULL);
    CHECK(wp_image_create(&img, 2, 1, 1, &e) == WP_OK && img->alpha == -1 && !strcmp(img->chname[0], "Y"),
          "one channel");
    wp_image_destroy(img);
}

static void scenes(void)
{
    wp_scene s;
    float v[3];
    wp_scene_init(&s, WP_SCENE_DIRECTIONS);
    double d[3] = {0, 0, 2};
    wp_scene_eval(&s, d, v);
    CHECK(v[0] == 0 && v[1] == 0 && v[2] == 1, "directions are normalised");
    for (int k = 0; k < WP_SCENE_COUNT; k++)
        CHECK(wp_scene_parse(wp_scene_name((wp_scene_kind)k)) == k, "scene name %d", k);
    CHECK(wp_scene_parse("nonesuch") == -1, "unknown scene");
    /* Sun: azimuth 90 is east, −X. */
    double sun[3];
    wp_direction_from_azel(sun, 90, 0);
    CHECK(fabs(sun[0] + 1) < 1e-12 && fabs(sun[2]) < 1e-12, "east is -X");
    wp_scene_init(&s, WP_SCENE_SKY);
    wp_scene_set_sun(&s, 90, 45);
    wp_scene_eval(&s, s.sun_dir, v);
    CHECK(v[0] == s.sun_radiance, "the sun's disc has the sun's radiance");
    double down[3] = {0, -1, 0}, up[3] = {0, 1, 0};
    float g[3], z[3];
    wp_scene_eval(&s, down, g);
    wp_scene_eval(&s, up, z);
    CHECK(g[2] < z[2] && z[2] > z[0], "ground darker than the blue zenith");
    wp_scene_init(&s, WP_SCENE_GRADIENT);
    wp_gradient_eval(&s, 0, v);
    CHECK(fabs(v[0] - 0.95f) < 1e-6, "gradient table at the horizon");
    wp_gradient_eval(&s, 3, v);
    CHECK(fabs(v[0] - 0.85f) < 1e-6, "gradient interpolates linearly");
    wp_gradient_eval(&s, 120, v);
    CHECK(fabs(v[2] - 0.65f) < 1e-6, "gradient clamps");
    /* Grid: the label of +Z has ink at its centre column of the '+'. */
    wp_scene_init(&s, WP_SCENE_GRID);
    double lab[3] = {-(-5.5 + 2.5) * 0.03, -(3.5 - 3.5) * 0.03, 1};
    wp_scene_eval(&s, lab, v);
    CHECK(v[0] == 1 && v[1] == 1, "ink of the '+' of +Z at its centre");
    double bg[3] = {0.3, 0.2, 1};
    wp_scene_eval(&s, bg, v);
    CHECK(v[2] > v[0], "+Z region is blue");
    /* Detail: a sun on the cube corner, a line on the equator, turned
     * checks alternating, and nothing above the suns' 100. */
    wp_scene_init(&s, WP_SCENE_DETAIL);
    double corner[3] = {1, 0.97, 0.94};
    wp_scene_eval(&s, corner, v);
    CHECK(v[0] == 100, "detail: a sun near the cube corner");
    double eq[3] = {sin(0.2), 0, cos(0.2)};
    wp_scene_eval(&s, eq, v);
    CHECK(v[0] == 1.5f && v[2] == 1.5f, "detail: the equator is a line");
    float a[3], b[3];
    double la = 5.1 * M_PI / 180, l0 = 3.1 * M_PI / 180, l1 = 3.4 * M_PI / 180;
    double c0[3] = {sin(l0) * cos(la), sin(la), cos(l0) * cos(la)};
    double c1[3] = {sin(l1) * cos(la), sin(la), cos(l1) * cos(la)};
    wp_scene_eval(&s, c0, a);
    wp_scene_eval(&s, c1, b);
    CHECK(fabs(fmax(a[1], b[1]) * 0.45 - fmin(a[1], b[1])) < 1e-3,
          "detail: neighbouring checks differ by 0.45 (%g %g)", a[1], b[1]);
    /* No check boundary runs along a cube edge: just either side of the
     * meridian 45° the checks mostly agree (they cross it, not follow
     * it). */
    int differ = 0, n = 0;
    for (int i = 0; i < 200; i++) {
        double lat = (-30 + 0.3 * i + 0.037) * M_PI / 180;
        double dl = fmod(fabs(lat * 180 / M_PI), 10.0);
        if (dl < 0.2 || dl > 9.8)
            continue; /* a latitude line */
        for (int side = 0; side < 2; side++) {
            double lo = (45 + (side ? 0.01 : -0.01)) * M_PI / 180;
            double p[3] = {sin(lo) * cos(lat), sin(lat), cos(lo) * cos(lat)};
            wp_scene_eval(&s, p, side ? b : a);
        }
        differ += a[1] != b[1];
        n++;
    }
    CHECK(n > 150 && differ < n / 10,
          "detail: checks cross the cube edge at 45°, not along it (%d of %d differ)", differ,
          n);
    float peak = 0;
    for (int i = 0; i < 2000; i++) {
        double t = i * 0.61803, z = 1 - 2 * (i + 0.5) / 2000, r = sqrt(1 - z * z);
        double q[3] = {r * cos(t * 2 * M_PI), z, r * sin(t * 2 * M_PI)};
        wp_scene_eval(&s, q, v);
        peak = fmaxf(peak, fmaxf(v[0], fmaxf(v[1], v[2])));
    }
    CHECK(peak <= 100, "detail: peak radiance 100");
}

static void envmap(void)
{
    wp_error e = {0};
    wp_image *img;
    wp_envmap_kind k;
    wp_image_create(&img, 8, 48, 3, &e);
    /* Uniform: nothing tells the layouts of its proportions apart, so it is
     * refused with each candidate's options, never guessed. */
    CHECK(wp_envmap_identify(img, NULL, NULL, &wp_proj_cube, &k, &e) == WP_ERR_DATA &&
              strstr(e.msg, "--in-layout exr"),
          "uniform 1:6 image refused with the candidates: %s", e.msg);
    wp_meta_set(&img->meta, "envmap", "cube", &e);
    CHECK(wp_envmap_identify(img, NULL, NULL, &wp_proj_cube, &k, &e) == WP_OK &&
              k.cls == &wp_proj_cube && !strcmp(k.layout.name, "exr"),
          "1:6 cube by its envmap attribute: %s", e.msg);
    wp_meta_set(&img->meta, "envmap", "latlong", &e);
    CHECK(wp_envmap_identify(img, NULL, NULL, &wp_proj_cube, &k, &e) == WP_OK &&
              k.cls == &wp_proj_latlong,
          "envmap attribute wins over the fallback");
    wp_source *src;
    CHECK(wp_envmap_source(&src, &img, 1, &k, &e) == WP_ERR_DATA && strstr(e.msg, "8×48"),
          "latlong of 1:6 refused with its size: %s", e.msg);
    CHECK(wp_envmap_identify(img, "nonesuch", NULL, &wp_proj_cube, &k, &e) == WP_ERR_USAGE,
          "unknown projection named by the user");
    wp_meta_set(&img->meta, "worldproj:projection", "angular", &e);
    CHECK(wp_envmap_identify(img, NULL, NULL, &wp_proj_cube, &k, &e) == WP_OK &&
              k.cls == &wp_proj_angular,
          "worldproj:projection names the projection");
    wp_image_destroy(img);

    /* Default sizes keep the angular resolution. */
    wp_image_create(&img, 400, 200, 3, &e);
    CHECK(wp_envmap_identify(img, NULL, NULL, &wp_proj_latlong, &k, &e) == WP_OK, "latlong");
    CHECK(wp_envmap_source(&src, &img, 1, &k, &e) == WP_OK, "source");
    int w, h;
    wp_envmap_default_size(src, &wp_proj_cube, 0, &w, &h);
    CHECK(w == 100 && h == 100, "faces of a quarter of the width: %d×%d", w, h);
    wp_envmap_default_size(src, &wp_proj_latlong, 0, &w, &h);
    CHECK(w == 400 && h == 200, "latlong keeps its size: %d×%d", w, h);
    wp_envmap_default_size(src, &wp_proj_latlong, 64, &w, &h);
    CHECK(w == 128 && h == 64, "explicit size is the height");
    /* Render to a cube in vcross and check the tags. */
    wp_proj dst;
    wp_proj_init(&dst, &wp_proj_cube, 16, 16, &e);
    wp_resample_options o;
    wp_resample_options_init(&o);
    wp_image *out[6] = {0};
    int n;
    CHECK(wp_envmap_render(src, &dst, wp_layout_find("vcross"), img, &o, out, &n, &e) == WP_OK &&
              n == 1 && out[0]->width == 48 && out[0]->height == 64,
          "render to vcross: %s", e.msg);
    CHECK(n == 1 && !strcmp(wp_meta_get(&out[0]->meta, "worldproj:layout"), "vcross") &&
              wp_meta_get(&out[0]->meta, "envmap") == NULL,
          "vcross tagged, no envmap attribute");
    wp_image_destroy(out[0]);
    CHECK(wp_envmap_render(src, &dst, wp_layout_find("faces"), img, &o, out, &n, &e) == WP_OK &&
              n == 6,
          "render to six faces");
    for (int i = 0; i < n; i++)
        wp_image_destroy(out[i]);
    wp_source_destroy(src);
    wp_image_destroy(img);
}

int main(void)
{
    errors();
    images();
    scenes();
    envmap();
    return check_finish("core");
}
