/* cube2persp — perspective frames of a distant world (backgrounds) from
 * a cube map or any world projection: one frame, or a sequence along a
 * camera path, with motion blur over the shutter interval.
 *
 * Parse into a pinhole projection (field of view, frame size) and the
 * camera's orientations; per frame, the orientation at the frame or, with
 * --shutter, those at the shutter's opening and closing; render through the
 * engine (wp_resample_motion when the camera moves while the shutter is
 * open), tag and write; frames of a sequence through seq.c.
 */
#include "cli.h"
#include "seq.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

enum { OPT_FOV = OPT_TOOL_BASE, OPT_VFOV };

typedef struct options {
    double fov, vfov;
    seq_opts seq;
} options;

static options opt;

static const cli_option own[] = {
    {OPT_SIZE, "size", 's', "W|WxH",
     "frame size; a width alone makes a 16:9 frame (default: 16:9 at the "
     "input's angular resolution in the frame's centre)"},
    {OPT_ROTATE, "rotate", 'r', "YAW,PITCH,ROLL",
     "camera orientation in degrees: yaw turns right, pitch looks up, roll "
     "tilts the camera's up direction to the right (after --path)"},
    {OPT_FOV, "fov", 0, "DEG", "horizontal field of view (default 90)"},
    {OPT_VFOV, "vfov", 0, "DEG", "vertical field of view, instead of --fov"},
    SEQ_SHUTTER_OPTIONS,
    SEQ_OPTIONS,
    SEQ_MAP_OPTIONS,
    {0, NULL, 0, NULL, NULL},
};

static bool handle(void *ctx, int id, const char *v)
{
    (void)ctx;
    switch (id) {
    case OPT_FOV: opt.fov = seq_number("fov", v, 0.01, 179); return true;
    case OPT_VFOV: opt.vfov = seq_number("vfov", v, 0.01, 179); return true;
    default: return seq_handle(&opt.seq, id, v);
    }
}

static const cli_tool tool = {
    .name = "cube2persp",
    .summary = "Render perspective frames (backgrounds) of a cube map or any world "
               "projection, with camera paths and motion blur.",
    .usage = "[options] INPUT OUTPUT",
    .details = "The camera looks along +Z with -X on its right and +Y up, turned by\n"
               "--path and --rotate. With --shutter each pixel is the average of what\n"
               "it sees while the camera turns through the shutter interval (from the\n"
               "frame's time to S frames later, or around it: --shutter-at). INPUT\n"
               "and OUTPUT may be '-'; a name with %s reads six face files, and # or\n"
               "%04d a frame number (with --frames or --path).\n",
    .shared = seq_shared,
    .own = own,
    .positional = 2,
    .handle = handle,
    .aliases = cli_input_aliases,
};

static cli_opts O;
static seq_input still;
static seq_path path;

static wp_status frame(void *ctx, int fr, const char *outp, int threads, bool progress,
                       wp_error *err)
{
    (void)ctx;
    seq_input cur = still;
    if (!cur.src)
        seq_input_load(&O, O.pos[0], fr, &wp_proj_cube, &cur);
    double hfov = opt.vfov > 0 ? 0 : (opt.fov > 0 ? opt.fov : 90);
    int w = O.size_w, h = O.size_h;
    if (!w) {
        /* The input's pixels per radian at the centre of a cube face. */
        int n, unused;
        wp_envmap_default_size(cur.src, &wp_proj_cube, 0, &n, &unused);
        double half = hfov > 0 ? tan(hfov * M_PI / 360)
                               : tan(opt.vfov * M_PI / 360) * 16 / 9;
        w = (int)lround(n * half);
        w = w < 16 ? 16 : w;
    }
    if (!h)
        h = (int)lround(w * 9.0 / 16) > 0 ? (int)lround(w * 9.0 / 16) : 1;
    wp_proj dst;
    wp_status s = wp_proj_init(&dst, &wp_proj_persp, w, h, err);
    dst.param[0] = hfov;
    dst.param[1] = opt.vfov;
    wp_resample_options ro;
    cli_resample_options(&O, &ro);
    ro.threads = threads;
    if (!progress)
        ro.progress = NULL;
    double R1[3][3];
    bool moving = seq_shutter(&opt.seq, &path, fr, (const double(*)[3])O.rotation,
                              ro.rotation, R1);
    wp_envmap_apply_pose(&cur.kind, ro.rotation); /* a GPano pose, levelled */
    wp_envmap_apply_pose(&cur.kind, R1);
    wp_image *out[6] = {0};
    int count = 0;
    if (s == WP_OK && moving) {
        s = wp_image_create_like(&out[0], cur.img[0], w, h, err);
        count = 1;
        if (s == WP_OK)
            s = wp_resample_motion(cur.src, &dst, (const double(*)[3])R1, out, &ro, err);
        if (s == WP_OK)
            s = wp_envmap_tag(out[0], &wp_proj_persp, NULL, err);
    } else if (s == WP_OK) {
        s = wp_envmap_render(cur.src, &dst, NULL, cur.img[0], &ro, out, &count, err);
    }
    if (progress)
        cli_progress_done();
    if (s == WP_OK)
        s = seq_write_maps(&O, &opt.seq, &cur.kind, cur.size, &dst, NULL, &ro, fr, err);
    /* The horizontal field, also when the vertical one was given. */
    char fov[32];
    double e[3];
    wp_proj_to_dir(&dst, 0, 0, 0.5 * h, e, NULL);
    snprintf(fov, sizeof fov, "%.6g", 2 * atan2(fabs(e[0]), e[2]) * 180 / M_PI);
    if (s == WP_OK)
        s = wp_meta_set(&out[0]->meta, "worldproj:fov", fov, err);
    return seq_frame_done(&O, s, outp, out, count, &cur, &still, err);
}

int main(int argc, char **argv)
{
    cli_parse(&tool, argc, argv, &O);
    if (opt.fov > 0 && opt.vfov > 0)
        cli_usage_error("--fov and --vfov: give one field of view");
    if (O.size_w && !O.size_h)
        O.size_h = (int)lround(O.size_w * 9.0 / 16) > 0 ? (int)lround(O.size_w * 9.0 / 16) : 1;
    cli_check_outputs(&O, O.pos[1]);
    return seq_main(&O, &opt.seq, &path, &still, frame);
}
