/* test_proj_ffmpeg.c — the projections FFmpeg's v360 shares with us,
 * against ffmpeg itself, both ways, on direction-encoded images (raw48.h)
 * with nearest-neighbour interpolation:
 *
 *   - v360 makes projection P from a panorama 4× finer than P whose
 *     pixels hold their own direction: every pixel of P that we give a
 *     direction must hold a direction that our from_dir puts at that
 *     pixel's centre;
 *   - P made by us (each pixel its to_dir direction), through v360 to a
 *     panorama: every panorama pixel must hold a direction whose position
 *     in P is that of the panorama pixel's own direction.
 *
 * Errors are in pixels of P (the larger of |Δx|, |Δy|), so a half-pixel
 * shift, a flip or a turned face cannot hide in an angular tolerance. v360
 * picks the nearest texel (at most 0.5 on each axis) and reads a
 * panorama with a drift of up to 0.74 of its pixels (test_layout_ffmpeg.c
 * measures it), which the 4× finer panorama keeps under 0.2 of P's. The
 * tolerances are those plus rounding: 0.7 pixels. Pixels within 1.5
 * pixels of where P has no direction (a disc's rim, a half map's edge)
 * are not judged: v360 and we round the rim differently. Prints the table
 * of worst errors (WP_PROJ_FFMPEG_VERBOSE=1: each new worst pixel too;
 * WP_PROJ_FFMPEG_ONLY=NAME: that projection only). Prints SKIP and exits 77 without ffmpeg's v360.
 */
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "raw48.h"
#include "wp_proj.h"

#define TOL_PX 0.7

static char dir[512];

static double len3(const double d[3])
{
    return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

/* Whether P is continuous around (x, y) within r pixels: every point
 * there has a direction, within 2r of the pixel's angular size of the
 * centre's (not across a seam between faces or lenses, nor a rim), and
 * the pixel is not degenerate (at a pole, where its width shrinks to no
 * angle and x is not defined). */
static bool interior(const wp_proj *p, double x, double y, double r)
{
    double d[3], e[3], J[3][2];
    if (!wp_proj_to_dir(p, 0, x, y, d, J))
        return false;
    double jx = sqrt(J[0][0] * J[0][0] + J[1][0] * J[1][0] + J[2][0] * J[2][0]);
    double jy = sqrt(J[0][1] * J[0][1] + J[1][1] * J[1][1] + J[2][1] * J[2][1]);
    if (jx < 0.2 * jy || jy < 0.2 * jx)
        return false;
    for (int k = 0; k < 8; k++) {
        double a = k * M_PI / 4;
        if (!wp_proj_to_dir(p, 0, x + r * cos(a), y + r * sin(a), e, NULL))
            return false;
        double g = sqrt((d[0] - e[0]) * (d[0] - e[0]) + (d[1] - e[1]) * (d[1] - e[1]) +
                        (d[2] - e[2]) * (d[2] - e[2]));
        if (g > 2 * r * fmax(jx, jy))
            return false;
    }
    return true;
}

static int run(const char *cmd)
{
    int rc = system(cmd);
    CHECK(rc == 0, "command failed (%d): %s", rc, cmd);
    return rc;
}

static wp_image *image_of(const wp_proj *p)
{
    wp_image *img;
    wp_error err;
    if (wp_image_create(&img, p->width, p->height, 3, &err) != WP_OK)
        return NULL;
    for (int y = 0; y < p->height; y++)
        for (int x = 0; x < p->width; x++) {
            double d[3] = {-1, -1, -1};
            if (!wp_proj_to_dir(p, 0, x + 0.5, y + 0.5, d, NULL))
                d[0] = d[1] = d[2] = -1;
            for (int c = 0; c < 3; c++)
                wp_image_pixel(img, x, y)[c] = (float)d[c];
        }
    return img;
}

typedef struct pair {
    const char *ours, *v360;
    int w, h;
    const char *in_opts, *out_opts; /* v360 options when it reads / writes P */
    /* How v360 5.1 turns a position u of ours into the texel it reads (found
     * by these measurements, each model right to 0.01 pixel where it applies):
     * AREA, ours (the texel whose centre is nearest u); EDGES, with the
     * first and last pixel centres on the image's edges, as it reads
     * panoramas (the texel nearest 0.5 + u·(W − 1)/W); SHIFT, half a
     * pixel off (the texel nearest u + ½). */
    enum { AREA, EDGES, SHIFT } read;
    /* The tolerance when v360 reads P, if not TOL_PX: v360 5.1's dual
     * fisheye reader disagrees with its own writer (which we match to
     * 0.03 pixels) by up to a pixel, inward, growing from each lens's
     * centre to its rim. */
    double read_tol;
    double param[WP_PROJ_MAX_PARAMS];
    /* v360 only writes P (its perspective), or crashes reading it with
     * these parameters (5.1's pannini input with h_fov=1 is a segfault). */
    bool write_only;
} pair;

static void init(wp_proj *p, const pair *c, int w, int h)
{
    wp_error err;
    CHECK(wp_proj_init(p, wp_proj_find(c->ours), w, h, &err) == WP_OK, "%s", c->ours);
    memcpy(p->param, c->param, sizeof p->param);
}

/* The error between positions (ax, ay) and (bx, by) of P, in pixels: their
 * distance, or where P shows a direction twice (a margin's continuation,
 * the barrel's strip beyond ±180°) and the two are copies of one
 * direction, the angle between what they show in pixels at a. */
static double apart(const wp_proj *p, double ax, double ay, double bx, double by)
{
    double e = fmax(fabs(ax - bx), fabs(ay - by)), da[3], db[3], J[3][2];
    if (e <= TOL_PX || !wp_proj_to_dir(p, 0, ax, ay, da, J) ||
        !wp_proj_to_dir(p, 0, bx, by, db, NULL))
        return e;
    double step = 0, g = 0;
    for (int k = 0; k < 2; k++)
        step = fmax(step, sqrt(J[0][k] * J[0][k] + J[1][k] * J[1][k] + J[2][k] * J[2][k]));
    for (int i = 0; i < 3; i++)
        g += (da[i] - db[i]) * (da[i] - db[i]);
    return fmin(e, sqrt(g) / step);
}

/* img through v360 from projection `from` to `to` with interpolation
 * `interp` at w × h and extra options; NULL (recorded) on failure. */
static wp_image *v360(const wp_image *img, const char *from, const char *to,
                      const char *interp, int w, int h, const char *opts)
{
    char in[600], out[600], cmd[2048];
    snprintf(in, sizeof in, "%s/in.raw", dir);
    snprintf(out, sizeof out, "%s/out.raw", dir);
    CHECK(img && write_raw(in, img) == 0, "writing %s", in);
    snprintf(cmd, sizeof cmd,
             "ffmpeg -v error -y -f rawvideo -pix_fmt rgb48le -s %dx%d -i '%s' "
             "-vf v360=%s:%s:interp=%s:w=%d:h=%d%s -frames:v 1 "
             "-f rawvideo -pix_fmt rgb48le '%s'",
             img ? img->width : 0, img ? img->height : 0, in, from, to, interp, w, h,
             opts, out);
    if (run(cmd))
        return NULL;
    wp_image *r = read_raw(out, w, h);
    CHECK(r != NULL, "reading %s", out);
    return r;
}

/* v360 e → P; returns the worst error in P pixels. */
static double to_p(const pair *c)
{
    wp_proj p, e;
    init(&p, c, c->w, c->h);
    int ph = 4 * (c->h > c->w / 2 ? c->h : c->w / 2), pw = 2 * ph; /* 4× finer */
    wp_error err;
    wp_proj_init(&e, &wp_proj_latlong, pw, ph, &err);
    wp_image *pano = image_of(&e);
    wp_image *img = v360(pano, "e", c->v360, "linear", c->w, c->h, c->out_opts);
    wp_image_destroy(pano);
    if (!img)
        return 1e9;
    double worst = 0;
    for (int y = 0; y < c->h; y++)
        for (int x = 0; x < c->w; x++) {
            if (!interior(&p, x + 0.5, y + 0.5, 1.5))
                continue;
            const float *q = wp_image_pixel(img, x, y);
            double d[3] = {q[0], q[1], q[2]}, px, py, o[3], ox, oy;
            int pl;
            /* Where our own direction for the pixel lands: its centre,
             * or for a margin pixel the interior pixel it repeats; as
             * v360 reads the panorama (EDGES, above), the direction it
             * finds there is the panorama's at 0.5 + u·(W − 1)/W. */
            wp_proj_to_dir(&p, 0, x + 0.5, y + 0.5, o, NULL);
            double ux, uy;
            wp_proj_from_dir(&e, o, &pl, &ux, &uy, NULL);
            wp_proj_to_dir(&e, 0, 0.5 + ux * (pw - 1) / pw, 0.5 + uy * (ph - 1) / ph, o, NULL);
            wp_proj_from_dir(&p, o, &pl, &ox, &oy, NULL);
            if (fabs(len3(d) - 1) > 0.01 || !wp_proj_from_dir(&p, d, &pl, &px, &py, NULL)) {
                worst = fmax(worst, 1e6);
                continue;
            }
            double e = apart(&p, ox, oy, px, py);
            if (e > worst && getenv("WP_PROJ_FFMPEG_VERBOSE"))
                printf("  to %s: (%d, %d) holds a direction we put at (%.2f, %.2f)\n", c->ours, x, y, px, py);
            worst = fmax(worst, e);
        }
    wp_image_destroy(img);
    return worst;
}

/* Ours P → v360 e; returns the worst error in P pixels. */
static double from_p(const pair *c)
{
    wp_proj p, e;
    init(&p, c, c->w, c->h);
    int ph = c->h > c->w / 2 ? c->h : c->w / 2, pw = 2 * ph;
    wp_error err;
    wp_proj_init(&e, &wp_proj_latlong, pw, ph, &err);
    wp_image *mine = image_of(&p);
    wp_image *img = v360(mine, c->v360, "e", "near", pw, ph, c->in_opts);
    wp_image_destroy(mine);
    if (!img)
        return 1e9;
    double worst = 0;
    for (int y = 0; y < ph; y++)
        for (int x = 0; x < pw; x++) {
            double d[3], ex, ey;
            int pl;
            wp_proj_to_dir(&e, 0, x + 0.5, y + 0.5, d, NULL);
            if (!wp_proj_from_dir(&p, d, &pl, &ex, &ey, NULL) || !interior(&p, ex, ey, 1.5))
                continue;
            const float *q = wp_image_pixel(img, x, y);
            double g[3] = {q[0], q[1], q[2]}, gx, gy;
            if (fabs(len3(g) - 1) > 0.01 || !wp_proj_from_dir(&p, g, &pl, &gx, &gy, NULL)) {
                worst = fmax(worst, 1e6);
                continue;
            }
            if (c->read == EDGES) {
                ex = 0.5 + ex * (c->w - 1) / c->w;
                ey = 0.5 + ey * (c->h - 1) / c->h;
            } else if (c->read == SHIFT) {
                ex += 0.5;
                ey += 0.5;
            }
            double er = apart(&p, ex, ey, gx, gy);
            if (er > worst && getenv("WP_PROJ_FFMPEG_VERBOSE"))
                printf("  from %s: pano (%d, %d) is at (%.2f, %.2f), holds (%.2f, %.2f)\n", c->ours, x, y, ex, ey, gx, gy);
            worst = fmax(worst, er);
        }
    wp_image_destroy(img);
    return worst;
}

int main(void)
{
    if (system("ffmpeg -hide_banner -filters 2>/dev/null | grep -q v360") != 0) {
        printf("SKIP: ffmpeg with the v360 filter is not installed\n");
        return 77;
    }
    const char *tmp = getenv("TMPDIR");
    snprintf(dir, sizeof dir, "%s/wp-proj-ffmpeg-XXXXXX", tmp && *tmp ? tmp : ".");
    if (!mkdtemp(dir)) {
        printf("cannot create a temporary directory %s\n", dir);
        return 1;
    }
    static const pair pairs[] = {
        {"latlong", "e", 512, 256, "", "", EDGES, 0, {0}, false},
        {"eac", "eac", 384, 256, "", "", AREA, 0, {0}, false},
        {"hequirect", "hequirect", 256, 256, "", "", AREA, 0, {0}, false},
        {"dfisheye", "dfisheye", 512, 256, ":ih_fov=180:iv_fov=180", "", AREA, 1.05, {[3] = 180, [10] = 180}, false},
        {"mercator", "mercator", 256, 256, "", "", EDGES, 0, {0}, false},
        {"sinusoidal", "sinusoidal", 512, 256, "", "", EDGES, 0, {0}, false},
        {"hammer", "hammer", 512, 256, "", "", SHIFT, 0, {0}, false},
        {"sphstereo", "sg", 256, 256, ":ih_fov=300:iv_fov=300", ":h_fov=300:v_fov=300", EDGES, 0, {300}, false},
        {"barrel", "barrel", 640, 256, "", "", SHIFT, 0, {0}, false},
        {"cylindrical", "cylindrical", 512, 256, ":ih_fov=360:iv_fov=90", ":h_fov=360:v_fov=90", EDGES, 0, {0}, false},
        {"pannini", "pannini", 256, 256, "", "", EDGES, 0, {0}, false},
        {"pannini", "pannini", 256, 256, "", ":h_fov=1", EDGES, 0, {1}, true},
        {"cylindricalea", "cylindricalea", 512, 256, "", "", EDGES, 0, {0}, false},
        {"cylindricalea", "cylindricalea", 512, 256, ":ih_fov=270:iv_fov=120", ":h_fov=270:v_fov=120", EDGES, 0, {270, 120}, false},
        {"tetrahedron", "tetrahedron", 512, 256, "", "", SHIFT, 0, {0}, false},
        {"tsp", "tsp", 512, 256, "", "", SHIFT, 0, {0}, false},
        {"barrelsplit", "barrelsplit", 384, 256, "", "", SHIFT, 0, {0}, false},
        {"fisheye-v360", "fisheye", 256, 256, "", "", EDGES, 0, {0}, false},
        {"fisheye-v360", "fisheye", 384, 256, ":ih_fov=200:iv_fov=150", ":h_fov=200:v_fov=150", EDGES, 0, {200, 150}, false},
        {"equisolid-v360", "equisolid", 256, 256, "", "", EDGES, 0, {0}, false},
        {"orthographic-v360", "og", 256, 256, "", "", EDGES, 0, {0}, false},
        {"mirrorball", "ball", 256, 256, "", "", EDGES, 0, {0}, false},
        {"persp", "flat", 256, 256, ":ih_fov=90:iv_fov=90", ":h_fov=90:v_fov=90", EDGES, 0, {90}, false},
        {"octahedron-v360", "octahedron", 256, 256, "", "", EDGES, 0, {0}, false},
        {"perspective", "perspective", 256, 256, "", "", AREA, 0, {0}, true},
        {"perspective", "perspective", 256, 256, "", ":v_fov=1", AREA, 0, {1}, true},
    };
    printf("| projection | v360 | e → P (v360 writes) | P → e (v360 reads) |\n");
    printf("|---|---|---|---|\n");
    const char *only = getenv("WP_PROJ_FFMPEG_ONLY");
    for (size_t i = 0; i < sizeof pairs / sizeof pairs[0]; i++) {
        if (only && strcmp(only, pairs[i].ours) != 0)
            continue;
        double a = to_p(&pairs[i]), b = pairs[i].write_only ? 0 : from_p(&pairs[i]);
        char bs[32] = "(v360 cannot)";
        if (!pairs[i].write_only)
            snprintf(bs, sizeof bs, "%.3f px", b);
        printf("| %s | %s%s | %.3f px | %s |\n", pairs[i].ours, pairs[i].v360,
               pairs[i].out_opts, a, bs);
        CHECK(a <= TOL_PX, "%s: v360's %s is off ours by %.3f pixels", pairs[i].ours,
              pairs[i].v360, a);
        double tol = pairs[i].read_tol > 0 ? pairs[i].read_tol : TOL_PX;
        CHECK(b <= tol, "%s: v360 reads ours off by %.3f pixels", pairs[i].ours, b);
    }
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        printf("could not remove %s\n", dir);
    return check_finish("proj-ffmpeg");
}
