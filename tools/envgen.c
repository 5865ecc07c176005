/* envgen — the built-in environments (orientation grid, analytic sky with
 * a sun, elevation gradient, direction-encoded test map) written in any
 * projection and layout.
 *
 * A scene is a function of direction; the library's engine samples it
 * like any other source, supersampled so that thin lines and the sun are
 * antialiased.
 */
#include "cli.h"

#include <stdio.h>
#include <string.h>

static const int shared[] = {OPT_SIZE, OPT_FILTER, OPT_SUPERSAMPLE, OPT_TO,
                             OPT_OUT_LAYOUT, OPT_OUT_FACE_ORDER, OPT_OUT_FACE_ROTATION,
                             OPT_ROTATE, OPT_TYPE, OPT_COMPRESSION, OPT_FORMAT,
                             OPT_CS_OUT, OPT_THREADS, OPT_QUIET, OPT_HELP,
                             OPT_VERSION,
                             CLI_OUT_GEOMETRY, 0};

enum { OPT_SUN = OPT_TOOL_BASE, OPT_SUN_RADIUS, OPT_SUN_RADIANCE };

static const cli_option own[] = {
    {OPT_FILTER, "filter", 'f', "NAME",
     "supersample (default) or nearest (one sample at each pixel centre)"},
    {OPT_TO, "to", 0, "NAME",
     "output projection: latlong (default), equalarea, cube, angular, mirrorball"},
    {OPT_OUT_LAYOUT, "out-layout", 0, "NAME",
     "cube layout: exr (default), 6x1, 1x6, 3x2, vcross, hcross, faces"},
    {OPT_SUN, "sun", 0, "AZ,EL",
     "sky: the sun's azimuth (from north, +Z, through east, -X) and "
     "elevation in degrees (default 135,30)"},
    {OPT_SUN_RADIUS, "sun-radius", 0, "DEG", "sky: the sun's angular radius (default 0.27)"},
    {OPT_SUN_RADIANCE, "sun-radiance", 0, "L", "sky: the sun's radiance (default 20000)"},
    {0, NULL, 0, NULL, NULL},
};

static wp_scene scene;
static const char *projection = "latlong";

static bool handle(void *user, int id, const char *v)
{
    (void)user;
    double a, b;
    char tail;
    switch (id) {
    case OPT_TO:
        if (!wp_proj_find(v))
            cli_usage_error("--to: unknown projection '%s'", v);
        projection = v;
        return true;
    case OPT_SUN:
        if (sscanf(v, "%lf,%lf%c", &a, &b, &tail) != 2 || !(b >= -90 && b <= 90))
            cli_usage_error("--sun: '%s' is not AZIMUTH,ELEVATION in degrees", v);
        wp_scene_set_sun(&scene, a, b);
        return true;
    case OPT_SUN_RADIUS:
        if (sscanf(v, "%lf%c", &a, &tail) != 1 || !(a > 0 && a < 90))
            cli_usage_error("--sun-radius: '%s' is not an angle in (0, 90)", v);
        scene.sun_radius = a;
        return true;
    case OPT_SUN_RADIANCE:
        if (sscanf(v, "%lf%c", &a, &tail) != 1 || !(a >= 0 && a < 1e30))
            cli_usage_error("--sun-radiance: '%s' is not a radiance", v);
        scene.sun_radiance = (float)a;
        return true;
    }
    return false;
}

static const cli_tool tool = {
    .name = "envgen",
    .summary = "Write a built-in environment in any world projection.",
    .usage = "[options] SCENE OUTPUT",
    .details = "SCENE is one of:\n"
               "  grid        orientation chart: axis regions in colour, lines every\n"
               "              15 degrees, labels +X -X +Y -Y +Z -Z upright on their axes\n"
               "  sky         analytic daylight sky with a small, very bright sun\n"
               "  gradient    elevation colour gradient (Greene's \"cheap chrome\")\n"
               "  directions  each pixel's colour is its own direction (x, y, z)\n"
               "  detail      filtering benchmark: 0.3-degree checks on a smooth sky,\n"
               "              thin lines every 10 degrees, five small suns of radiance 100\n"
               "OUTPUT may be '-' for standard output (EXR), or contain %s for six\n"
               "face files. The default size is a 1024x512 latlong or 512 faces.\n",
    .shared = shared,
    .own = own,
    .positional = 2,
    .handle = handle,
    .aliases = cli_output_aliases,
    .default_filter = "supersample",
};

int main(int argc, char **argv)
{
    wp_scene_init(&scene, WP_SCENE_GRID);
    cli_opts o;
    cli_parse(&tool, argc, argv, &o);
    int k = wp_scene_parse(o.pos[0]);
    if (k < 0)
        cli_usage_error("unknown scene '%s' (grid, sky, gradient, directions, detail)", o.pos[0]);
    scene.kind = (wp_scene_kind)k;
    const char *outp = o.pos[1];
    cli_check_outputs(&o, outp);
    if (o.filter != WP_FILTER_SUPERSAMPLE && o.filter != WP_FILTER_NEAREST)
        cli_usage_error("--filter: a scene is sampled with supersample or nearest");

    wp_error err = {0};
    wp_color *color = NULL;
    wp_source *src = NULL;
    wp_image *outputs[6] = {0};
    int nout = 0;
    const wp_proj_class *cls = wp_proj_find(projection);
    wp_layout custom;
    const wp_layout *L = cli_out_layout(&o, &custom);
    if (!L)
        L = wp_layout_find(cli_is_template(outp) ? "faces" : "exr");
    L = cli_out_padded(&o, L, &custom);
    cli_check_out_pad(&o, cls);
    int w, h;
    wp_envmap_default_size(NULL, cls, o.size_w ? o.size_w : 512, &w, &h);
    if (o.size_h) {
        w = o.size_w;
        h = o.size_h;
    }
    wp_proj dst;
    wp_resample_options ro;
    cli_resample_options(&o, &ro);
    if (cli_color(&o, &color, &err) != WP_OK ||
        wp_source_create_fn(&src, 3, wp_scene_eval, &scene, &err) != WP_OK ||
        wp_proj_init(&dst, cls, w, h, &err) != WP_OK ||
        wp_envmap_render(src, &dst, L, NULL, &ro, outputs, &nout, &err) != WP_OK)
        cli_fail(&err);
    cli_progress_done();
    for (int i = 0; i < nout; i++) {
        outputs[i]->type = scene.kind == WP_SCENE_DIRECTIONS ? WP_TYPE_FLOAT : WP_TYPE_HALF;
        if (wp_meta_set(&outputs[i]->meta, "worldproj:scene", wp_scene_name(scene.kind),
                        &err) != WP_OK)
            cli_fail(&err);
    }
    if (cli_write(&o, color, outp, outputs, nout, &err) != WP_OK)
        cli_fail(&err);
    for (int i = 0; i < 6; i++)
        wp_image_destroy(outputs[i]);
    wp_source_destroy(src);
    wp_color_destroy(color);
    return 0;
}
