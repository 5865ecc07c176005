/* test_fisheye.c — the sky frame of the lens projections and the half
 * cube (DESIGN.md "Half cube", "Fisheye images"), image circle detection
 * on synthetic images of known circle, EXIF reorientation, and the
 * geometry measured against a real camera's per-pixel calibration
 * (../shared/data/skycam, via $WORLDPROJ_DATA; skipped when absent).
 */
#include "check.h"
#include "scratch.h"
#include "wp_fisheye.h"
#include "wp_io.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void expect(const wp_proj *p, double x, double y, double ex, double ey,
                   double ez, const char *what)
{
    double d[3], n = sqrt(ex * ex + ey * ey + ez * ez);
    bool ok = wp_proj_to_dir(p, 0, x, y, d, NULL);
    CHECK(ok && fabs(d[0] - ex / n) < 1e-9 && fabs(d[1] - ey / n) < 1e-9 &&
              fabs(d[2] - ez / n) < 1e-9,
          "%s %s: got (%.6f %.6f %.6f)", p->cls->name, what, d[0], d[1], d[2]);
}

static void frames(void)
{
    wp_proj p;
    wp_error err;
    /* Half cube 8×8 (N = 4): centre the zenith, top north (+Z), left east
     * (−X), right +X, bottom −Z; the outer square the horizon. */
    wp_proj_init(&p, &wp_proj_halfcube, 8, 8, &err);
    expect(&p, 4, 4, 0, 1, 0, "centre");
    expect(&p, 4, 2, 0, 1, 1, "+Y face top edge");
    expect(&p, 6, 4, 1, 1, 0, "+Y face right edge");
    expect(&p, 4, 0, 0, 0, 1, "top: north horizon");
    expect(&p, 0, 4, -1, 0, 0, "left: east horizon");
    expect(&p, 8, 4, 1, 0, 0, "right: west horizon");
    expect(&p, 4, 8, 0, 0, -1, "bottom: south horizon");
    expect(&p, 5, 1, 0.5, 0.5, 1, "north strip, right of centre, half way up");
    double d[3];
    CHECK(!wp_proj_to_dir(&p, 0, 4, -0.5, d, NULL), "half cube: nothing beyond the horizon");
    int pl;
    double x, y;
    double below[3] = {0.3, -0.1, 0.9};
    CHECK(!wp_proj_from_dir(&p, below, &pl, &x, &y, NULL), "half cube: nothing below the horizon");

    /* Every lens: the centre is the zenith; with north 0 the image's top
     * is north (+Z) and its left east (−X); north 90 puts east at the top;
     * the circle's edge is the horizon at fov 180. */
    for (const wp_proj_class *const *c = wp_proj_all(); *c; c++) {
        if (!wp_fisheye_is(*c))
            continue;
        wp_proj_init(&p, *c, 20, 10, &err);
        wp_fisheye f = {.cx = 12, .cy = 4, .radius = 3, .fov = 180};
        if (*c == &wp_proj_polynomial) {
            f.ncoef = 2;
            f.coef[0] = 3 / (M_PI / 2) * 0.8;
            f.coef[1] = 3 / (M_PI / 2 * M_PI / 2) * 0.2;
        }
        CHECK(wp_fisheye_set(&p, &f, &err) == WP_OK, "%s: set: %s", (*c)->name, err.msg);
        expect(&p, 12, 4, 0, 1, 0, "centre");
        expect(&p, 12, 1, 0, 0, 1, "top edge: north horizon");
        expect(&p, 9, 4, -1, 0, 0, "left edge: east horizon");
        expect(&p, 15, 4, 1, 0, 0, "right edge: west horizon");
        expect(&p, 12, 7, 0, 0, -1, "bottom edge: south horizon");
        CHECK(!wp_proj_to_dir(&p, 0, 12, 0.5, d, NULL), "%s: outside the circle", (*c)->name);
        f.north = 90;
        wp_fisheye_set(&p, &f, &err);
        expect(&p, 12, 1, -1, 0, 0, "north 90: top edge east");
        expect(&p, 15, 4, 0, 0, 1, "north 90: right edge north");
    }
    /* Equidistant: angle proportional to radius; a 120° field. */
    wp_proj_init(&p, &wp_proj_equidistant, 100, 100, &err);
    wp_fisheye f = {.cx = 50, .cy = 50, .radius = 40, .fov = 120};
    wp_fisheye_set(&p, &f, &err);
    expect(&p, 50, 30, 0, cos(M_PI / 6), sin(M_PI / 6), "fov 120: half radius is 30°");
    CHECK(!wp_proj_to_dir(&p, 0, 50, 9.5, d, NULL), "fov 120: beyond the circle");
    f.fov = 200;
    CHECK(wp_fisheye_set(&p, &f, &err) == WP_OK, "fov 200");
    expect(&p, 50, 10, 0, -sin(M_PI / 18), cos(M_PI / 18), "fov 200: the rim is 10° below");
    wp_proj_init(&p, &wp_proj_orthographic, 10, 10, &err);
    CHECK(wp_fisheye_set(&p, &f, &err) == WP_ERR_USAGE, "orthographic refuses 200°");
    wp_proj_init(&p, &wp_proj_polynomial, 10, 10, &err);
    wp_fisheye bad = {.cx = 5, .cy = 5, .radius = 1, .fov = 180, .ncoef = 2, .coef = {1, -1}};
    CHECK(wp_fisheye_set(&p, &bad, &err) == WP_ERR_USAGE,
          "a polynomial that turns back is refused");
}

static unsigned rng = 12345;
static double urand(void)
{
    rng = rng * 1103515245u + 12345u;
    return ((rng >> 8) & 0xffffff) / 16777216.0;
}

/* OpenCV's fisheye model and OCamCalib's, against their published
 * formulas (cv::fisheye::projectPoints' equations; OCamCalib's
 * cam2world), with unequal focal lengths, skew and affine terms, in our
 * sky frame: the camera's axis the zenith (+Y), image up north (+Z),
 * image right west (+X); pixel centres at i + ½, theirs at integers. */
static void calibrated_models(void)
{
    wp_error err;
    /* OpenCV: camera frame x right, y down, z forward = (+X, −Z, +Y). */
    const double fx = 300, fy = 310, k01 = 2, cxo = 400.3, cyo = 300.7;
    const double k[4] = {0.05, -0.01, 0.002, -0.0003};
    wp_proj p;
    wp_proj_init(&p, &wp_proj_opencv_fisheye, 800, 600, &err);
    wp_fisheye f = {.cx = cxo + 0.5, .cy = cyo + 0.5, .radius = 1, .fov = 180, .ncoef = 7,
                    .coef = {fx, k[0], k[1], k[2], k[3], fy, k01}};
    CHECK(wp_fisheye_set(&p, &f, &err) == WP_OK, "opencv-fisheye: %s", err.msg);
    double worst = 0, worst_back = 0;
    for (int i = 0; i < 2000; i++) {
        double th = 1.45 * urand(), ph = 2 * M_PI * urand();
        double d[3] = {sin(th) * cos(ph), cos(th), sin(th) * sin(ph)};
        double xc = d[0], yc = -d[2], zc = d[1];
        double a = xc / zc, b = yc / zc, r = hypot(a, b), t = atan(r), t2 = t * t;
        double td = t * (1 + k[0] * t2 + k[1] * t2 * t2 + k[2] * t2 * t2 * t2 +
                         k[3] * t2 * t2 * t2 * t2);
        double xp = r > 0 ? td / r * a : 0, yp = r > 0 ? td / r * b : 0;
        double u = fx * (xp + k01 / fx * yp) + cxo, v = fy * yp + cyo;
        int pl;
        double x, y, back[3];
        bool ok = wp_proj_from_dir(&p, d, &pl, &x, &y, NULL) &&
                  wp_proj_to_dir(&p, 0, x, y, back, NULL);
        CHECK(ok, "opencv-fisheye: no pixel for θ %.3f", th);
        worst = fmax(worst, hypot(x - (u + 0.5), y - (v + 0.5)));
        worst_back = fmax(worst_back, hypot(hypot(back[0] - d[0], back[1] - d[1]), back[2] - d[2]));
    }
    CHECK(worst < 1e-6 && worst_back < 1e-9,
          "opencv-fisheye against OpenCV's equations: %.2g px, back %.2g", worst, worst_back);
    printf("opencv-fisheye: against the published model %.2g px, round trip %.2g\n", worst,
           worst_back);

    /* OCamCalib: pixel (row, col) to its frame (x down, y right, z out of
     * the image) by cam2world; ours is (+X, −Y, −Z) of (y, z, x). */
    const double pol[5] = {-160.4316, 0, 2.880306e-3, -7.262963e-6, 1.416045e-8};
    const double xr = 383.625312, yc0 = 517.187075, c = 0.999614, dd = 0.000307, e = -0.000397;
    wp_proj_init(&p, &wp_proj_ocamcalib, 1024, 768, &err);
    wp_fisheye o = {.cx = yc0 + 0.5, .cy = xr + 0.5, .radius = 1, .fov = 190, .ncoef = 8,
                    .coef = {pol[0], pol[1], pol[2], pol[3], pol[4], c, dd, e}};
    CHECK(wp_fisheye_set(&p, &o, &err) == WP_OK, "ocamcalib: %s", err.msg);
    worst = worst_back = 0;
    for (int i = 0; i < 2000; i++) {
        double row = xr + 300 * (urand() - 0.5) * 1.4, col = yc0 + 300 * (urand() - 0.5) * 1.4;
        double inv = 1 / (c - dd * e);
        double xp = inv * ((row - xr) - dd * (col - yc0));
        double yp = inv * (-e * (row - xr) + c * (col - yc0));
        double r = hypot(xp, yp), zp = 0;
        for (int k2 = 4; k2 >= 0; k2--)
            zp = zp * r + pol[k2];
        double n = sqrt(xp * xp + yp * yp + zp * zp);
        double want[3] = {yp / n, -zp / n, -xp / n}, d[3], x, y;
        int pl;
        if (!wp_proj_to_dir(&p, 0, col + 0.5, row + 0.5, d, NULL)) {
            CHECK(false, "ocamcalib: no direction at (%.1f, %.1f)", row, col);
            continue;
        }
        worst = fmax(worst, hypot(hypot(d[0] - want[0], d[1] - want[1]), d[2] - want[2]));
        if (wp_proj_from_dir(&p, d, &pl, &x, &y, NULL))
            worst_back = fmax(worst_back, hypot(x - (col + 0.5), y - (row + 0.5)));
        else
            worst_back = INFINITY;
    }
    CHECK(worst < 1e-9 && worst_back < 1e-6,
          "ocamcalib against cam2world: %.2g, back %.2g px", worst, worst_back);
    printf("ocamcalib: against cam2world %.2g, round trip %.2g px\n", worst, worst_back);

    /* The Jacobians through the affine part, against finite differences. */
    const wp_proj_class *cls[2] = {&wp_proj_opencv_fisheye, &wp_proj_ocamcalib};
    const wp_fisheye *fs[2] = {&f, &o};
    for (int m = 0; m < 2; m++) {
        wp_proj_init(&p, cls[m], 1024, 768, &err);
        wp_fisheye_set(&p, fs[m], &err);
        double jw = 0;
        for (int i = 0; i < 200; i++) {
            double x = fs[m]->cx + 250 * (urand() - 0.5), y = fs[m]->cy + 250 * (urand() - 0.5);
            double d[3], J[3][2], dx[3], dy[3], h = 1e-4;
            if (!wp_proj_to_dir(&p, 0, x, y, d, J) || !wp_proj_to_dir(&p, 0, x + h, y, dx, NULL) ||
                !wp_proj_to_dir(&p, 0, x, y + h, dy, NULL))
                continue;
            for (int k2 = 0; k2 < 3; k2++)
                jw = fmax(jw, fmax(fabs((dx[k2] - d[k2]) / h - J[k2][0]),
                                   fabs((dy[k2] - d[k2]) / h - J[k2][1])));
            int pl;
            double px, py, K[2][3], e2 = 1e-6;
            wp_proj_from_dir(&p, d, &pl, &px, &py, K);
            for (int c2 = 0; c2 < 3; c2++) {
                double q[3] = {d[0], d[1], d[2]}, qx, qy;
                q[c2] += e2;
                wp_proj_from_dir(&p, q, &pl, &qx, &qy, NULL);
                jw = fmax(jw, 1e-3 * fmax(fabs((qx - px) / e2 - K[0][c2]),
                                          fabs((qy - py) / e2 - K[1][c2])));
            }
        }
        CHECK(jw < 1e-4, "%s: Jacobians against finite differences off by %.2g", cls[m]->name, jw);
    }
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    fputs(text, f);
    fclose(f);
}

/* Lens files: ours round trip exactly; OpenCV's FileStorage (YAML and
 * JSON) and OCamCalib's calib_results.txt become those models, centres
 * moved to pixel centres at i + ½ (OCamCalib's row and column swapped). */
static void lens_files(void)
{
    snprintf(scratch, sizeof scratch, "test_fisheye.XXXXXX");
    if (!mkdtemp(scratch)) {
        CHECK(false, "no scratch directory");
        return;
    }
    wp_error err = {0};
    wp_lens l, back;
    wp_lens_init(&l);
    l.cls = &wp_proj_polynomial;
    l.f = (wp_fisheye){.cx = 1210.0859375, .cy = 1032.52734375, .radius = 826.2, .fov = 179.99,
                       .north = 134.959, .ncoef = 3, .coef = {518.6456, 19.558, -9.4728}};
    l.center = true;
    l.tilt[0] = 1.5, l.tilt[1] = -0.25;
    wp_calib_error fit = {1000, 0.001, 0.003, 0.009};
    CHECK(wp_lens_write(&l, &fit, tpath("lens.json"), &err) == WP_OK, "%s", err.msg);
    CHECK(wp_lens_read(&back, tpath("lens.json"), &err) == WP_OK, "%s", err.msg);
    CHECK(back.cls == l.cls && back.center && !memcmp(&back.f, &l.f, sizeof l.f) &&
              back.tilt[0] == 1.5 && back.tilt[1] == -0.25,
          "our lens file round trips exactly");
    write_text(tpath("cv.yml"), "%YAML:1.0\n---\nK: !!opencv-matrix\n   rows: 3\n   cols: 3\n"
                                "   dt: d\n   data: [ 3.0e+02, 2., 4.003e+02, 0., 3.1e+02,\n"
                                "       3.007e+02, 0., 0., 1. ]\nD: !!opencv-matrix\n"
                                "   rows: 4\n   cols: 1\n   dt: d\n"
                                "   data: [ 5.0e-02, -1.0e-02, 2.0e-03, -3.0e-04 ]\n");
    write_text(tpath("cv.json"),
               "{\n    \"camera_matrix\": {\n        \"type_id\": \"opencv-matrix\",\n"
               "        \"rows\": 3, \"cols\": 3, \"dt\": \"d\",\n"
               "        \"data\": [ 300.0, 2.0, 400.3, 0.0, 310.0, 300.7, 0.0, 0.0, 1.0 ]\n"
               "    },\n    \"distortion_coefficients\": {\n        \"type_id\": "
               "\"opencv-matrix\", \"rows\": 4, \"cols\": 1, \"dt\": \"d\",\n"
               "        \"data\": [ 0.05, -0.01, 0.002, -0.0003 ]\n    }\n}\n");
    const char *cv[2] = {"cv.yml", "cv.json"};
    for (int i = 0; i < 2; i++) {
        wp_lens c;
        wp_status st = wp_lens_read(&c, tpath(cv[i]), &err);
        CHECK(st == WP_OK && c.cls == &wp_proj_opencv_fisheye && c.center &&
                  fabs(c.f.cx - 400.8) < 1e-12 && fabs(c.f.cy - 301.2) < 1e-12 &&
                  c.f.ncoef == 7 && c.f.coef[0] == 300 && c.f.coef[1] == 0.05 &&
                  c.f.coef[4] == -0.0003 && c.f.coef[5] == 310 && c.f.coef[6] == 2,
              "OpenCV FileStorage %s: %s", cv[i], st ? err.msg : "wrong values");
    }
    write_text(tpath("calib_results.txt"),
               "#polynomial coefficients for the DIRECT mapping function (ocam_model.ss in "
               "MATLAB). These are used by cam2world\n\n5 -1.604316e+02 0.000000e+00 "
               "2.880306e-03 -7.262963e-06 1.416045e-08 \n\n#polynomial coefficients for "
               "the inverse mapping function (ocam_model.invpol in MATLAB). These are used "
               "by world2cam\n\n4 233.41 144.47 -14.9 -19.2 \n\n#center: \"row\" and "
               "\"column\", starting from 0 (C convention)\n\n383.625312 517.187075\n\n"
               "#affine parameters \"c\", \"d\", \"e\"\n\n0.999614 0.000307 -0.000397\n\n"
               "#image size: \"height\" and \"width\"\n\n768 1024\n\n");
    wp_lens o;
    wp_status st = wp_lens_read(&o, tpath("calib_results.txt"), &err);
    CHECK(st == WP_OK && o.cls == &wp_proj_ocamcalib && fabs(o.f.cx - 517.687075) < 1e-9 &&
              fabs(o.f.cy - 384.125312) < 1e-9 && o.f.coef[0] == -1.604316e+02 &&
              o.f.coef[4] == 1.416045e-08 && o.f.coef[5] == 0.999614 &&
              o.f.coef[7] == -0.000397,
          "OCamCalib calib_results.txt: %s", st ? err.msg : "wrong values");
    write_text(tpath("bad.json"), "{\"model\": \"polynomial\"}");
    CHECK(wp_lens_read(&o, tpath("bad.json"), &err) == WP_ERR_DATA,
          "a polynomial without coefficients is refused");
    remove_scratch();
}

/* NREL's SPA against the paper's own example (Reda & Andreas 2004,
 * Table A5.1): 2003-10-17 12:30:30 at −7 h, ΔUT1 0, ΔT 67 s, lat 39.742476,
 * lon −105.1786, 1830.14 m, 820 mbar, 11 °C → zenith 50.11162°, azimuth
 * 194.34024°; and the sun near noon at the equator on an equinox. */
static void sun(void)
{
    wp_sun_time t = {2003, 10, 17, 12, 30, 30, -7, 0, 67};
    wp_site site = {39.742476, -105.1786, 1830.14, 820, 11};
    double z, a;
    wp_error err;
    CHECK(wp_sun_position(&t, &site, &z, &a, &err) == WP_OK, "%s", err.msg);
    printf("sun: SPA example zenith %.5f° (paper 50.11162°), azimuth %.5f° "
           "(paper 194.34024°)\n", z, a);
    CHECK(fabs(z - 50.11162) < 1e-5 && fabs(a - 194.34024) < 1e-5,
          "SPA example: zenith %.6f azimuth %.6f", z, a);
    wp_sun_time eq = {2024, 3, 20, 12, 7, 0, 0, 0, 69};
    wp_site e0 = {0, 0, 0, 1010, 10};
    wp_sun_position(&eq, &e0, &z, &a, &err);
    CHECK(z < 0.5, "equinox noon at 0°, 0°: zenith %.3f°", z);
    t.year = 7000;
    CHECK(wp_sun_position(&t, &site, &z, &a, &err) == WP_ERR_USAGE, "year 7000 refused");
}

/* Self-calibration on a synthetic day: frames of a known tilted camera
 * (polynomial lens, centre, north, tilt) at Brétigny on 2025-07-06, a sun
 * every 20 minutes at SPA's positions, drawn as a small bright disc on a
 * dim sky with noise; the sun found in each, the camera fitted from a
 * rough start (frame centre, north 15° off, level, equidistant). */
static void sun_day(void)
{
    const int W = 600, H = 500;
    wp_lens truth;
    wp_lens_init(&truth);
    truth.cls = &wp_proj_polynomial;
    truth.f = (wp_fisheye){.cx = 303.4, .cy = 247.8, .radius = 1, .fov = 180,
                           .north = 134.96, .ncoef = 3, .coef = {150, 4, -3}};
    truth.tilt[0] = 1.2, truth.tilt[1] = -0.8;
    wp_proj tp;
    wp_error err = {0};
    wp_proj_init(&tp, &wp_proj_polynomial, W, H, &err);
    wp_fisheye_set(&tp, &truth.f, &err);
    double R[3][3];
    wp_rotation_from_ypr(R, 0, truth.tilt[0], truth.tilt[1]);
    wp_site site = {48.600518, 2.346795, 90, 1010, 20};
    wp_sun_obs obs[64];
    int m = 0;
    double worst_find = 0;
    wp_circle circle = {.cx = truth.f.cx, .cy = truth.f.cy, .radius = 236};
    for (int minute = 4 * 60; minute < 20 * 60 && m < 64; minute += 20) {
        wp_sun_time t = {2025, 7, 6, minute / 60, minute % 60, 0, 0, 0, 69};
        double z, a;
        wp_sun_position(&t, &site, &z, &a, &err);
        if (z > 88)
            continue;
        double d[3] = {-sin(z * M_PI / 180) * sin(a * M_PI / 180), cos(z * M_PI / 180),
                       sin(z * M_PI / 180) * cos(a * M_PI / 180)}, c[3], sx, sy;
        for (int k = 0; k < 3; k++)
            c[k] = R[k][0] * d[0] + R[k][1] * d[1] + R[k][2] * d[2];
        int pl;
        if (!wp_proj_from_dir(&tp, c, &pl, &sx, &sy, NULL))
            continue;
        wp_image *img;
        wp_image_create(&img, W, H, 3, &err);
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                double rr = hypot(x + 0.5 - circle.cx, y + 0.5 - circle.cy), v = 0;
                if (rr < circle.radius)
                    v = 0.2 + 0.02 * (urand() - 0.5);
                if (hypot(x + 0.5 - sx, y + 0.5 - sy) < 6)
                    for (int j = 0; j < 4; j++) /* the sun's disc, 3 px, antialiased */
                        for (int i = 0; i < 4; i++)
                            v += hypot(x + (i + 0.5) / 4 - sx, y + (j + 0.5) / 4 - sy) < 3
                                     ? 0.8 / 16 : 0;
                for (int k = 0; k < 3; k++)
                    wp_image_pixel(img, x, y)[k] = (float)fmin(v, 1.0);
            }
        double fx, fy;
        if (wp_sun_find(img, &circle, &fx, &fy, &err) == WP_OK) {
            worst_find = fmax(worst_find, hypot(fx - sx, fy - sy));
            obs[m++] = (wp_sun_obs){fx, fy, z, a};
        }
        wp_image_destroy(img);
    }
    CHECK(m >= 30 && worst_find < 0.5, "sun found in %d frames, worst %.2f px off", m,
          worst_find);
    wp_lens fit;
    wp_lens_init(&fit);
    fit.f = (wp_fisheye){.cx = W / 2.0, .cy = H / 2.0, .radius = 236, .fov = 180, .north = 120};
    double res[64];
    CHECK(wp_sun_calibrate(obs, m, W, H, 3, &fit, res, &err) == WP_OK, "sun fit: %s", err.msg);
    double worst = 0;
    for (int i = 0; i < m; i++)
        worst = fmax(worst, res[i]);
    printf("sun day: %d frames (sun found within %.2f px); fitted centre (%.2f, %.2f) true "
           "(%.2f, %.2f), north %.2f° (%.2f°), tilt %.2f°, %.2f° (%.2f°, %.2f°); worst frame "
           "residual %.4f°\n", m, worst_find, fit.f.cx, fit.f.cy, truth.f.cx, truth.f.cy,
           fit.f.north, truth.f.north, fit.tilt[0], fit.tilt[1], truth.tilt[0], truth.tilt[1],
           worst);
    /* The residuals are the finding's error: up to 0.3 px, 0.11° at this
     * lens's 2.6 px per degree. */
    CHECK(worst < 0.15, "sun fit: worst frame residual %.3f°", worst);
    CHECK(hypot(fit.f.cx - truth.f.cx, fit.f.cy - truth.f.cy) < 0.5 &&
              fabs(fit.f.north - truth.f.north) < 0.1 &&
              fabs(fit.tilt[0] - truth.tilt[0]) < 0.15 && fabs(fit.tilt[1] - truth.tilt[1]) < 0.15,
          "sun fit: the camera recovered");
    /* Over the sky the sun crossed (zenith 25° … 88°, all azimuths it
     * took), the fitted camera's directions against the true one's. */
    wp_proj fp;
    wp_proj_init(&fp, &wp_proj_polynomial, W, H, &err);
    wp_fisheye_set(&fp, &fit.f, &err);
    double Rf[3][3], dev = 0;
    wp_rotation_from_ypr(Rf, 0, fit.tilt[0], fit.tilt[1]);
    for (int i = 0; i < m; i++) {
        double d[3], c[3], x, y, q[3];
        int pl;
        double z = obs[i].zenith * M_PI / 180, a = obs[i].azimuth * M_PI / 180;
        d[0] = -sin(z) * sin(a), d[1] = cos(z), d[2] = sin(z) * cos(a);
        for (int k = 0; k < 3; k++)
            c[k] = R[k][0] * d[0] + R[k][1] * d[1] + R[k][2] * d[2];
        wp_proj_from_dir(&tp, c, &pl, &x, &y, NULL); /* the true pixel */
        wp_proj_to_dir(&fp, 0, x, y, c, NULL);
        for (int k = 0; k < 3; k++)
            q[k] = Rf[0][k] * c[0] + Rf[1][k] * c[1] + Rf[2][k] * c[2];
        dev = fmax(dev, acos(fmin(1.0, q[0] * d[0] + q[1] * d[1] + q[2] * d[2])) * 180 / M_PI);
    }
    CHECK(dev < 0.1, "sun fit against the true camera along the sun's path: %.3f°", dev);
}

/* A synthetic sky photograph: a disc of centre (cx, cy), radius r in a
 * w × h dark frame, antialiased by 4×4 supersampling, with vignetting,
 * dark trees round part of the horizon, a sun on the rim (its glare
 * reaching past the circle) and noise. */
static wp_image *synthetic(int w, int h, double cx, double cy, double r, double noise,
                           bool sun)
{
    wp_image *img;
    wp_error err;
    wp_image_create(&img, w, h, 3, &err);
    double sx = cx + r * cos(0.7), sy = cy - r * sin(0.7);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            double cover = 0, sky = 0;
            for (int j = 0; j < 4; j++)
                for (int i = 0; i < 4; i++) {
                    double px = x + (i + 0.5) / 4, py = y + (j + 0.5) / 4;
                    double rr = hypot(px - cx, py - cy) / r;
                    if (rr <= 1) {
                        cover += 1.0 / 16;
                        double v = 0.9 * (1 - 0.6 * rr * rr); /* vignetting */
                        double az = atan2(py - cy, px - cx);
                        if (rr > 0.93 && az > 1.0 && az < 2.2)
                            v = 0.04; /* trees */
                        sky += v / 16;
                    }
                }
            double glare = sun ? 3.0 * exp(-hypot(x + 0.5 - sx, y + 0.5 - sy) / (0.04 * r)) : 0;
            float *p = wp_image_pixel(img, x, y);
            for (int c = 0; c < 3; c++)
                p[c] = (float)(sky + glare + 0.01 + noise * (urand() - 0.5) * 3.46);
            (void)cover;
        }
    return img;
}

static void circles(void)
{
    struct {
        int w, h;
        double cx, cy, r, noise;
        bool sun;
        const char *what;
    } cases[] = {
        {400, 400, 200, 200, 180, 0, false, "centred"},
        {640, 400, 290.3, 214.7, 170.2, 0, false, "off-centre, non-square"},
        {500, 420, 260.5, 200.25, 150.6, 0.01, false, "noisy"},
        {500, 420, 240.5, 215.75, 190.4, 0.01, true, "sun and glare on the rim, trees"},
        {300, 500, 150.2, 260.8, 140.1, 0.02, true, "portrait, very noisy"},
        {700, 400, 330.4, 200.0, 230.0, 0.005, true, "circle cut by the frame"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        wp_image *img = synthetic(cases[i].w, cases[i].h, cases[i].cx, cases[i].cy,
                                  cases[i].r, cases[i].noise, cases[i].sun);
        wp_circle got;
        wp_error err = {0};
        wp_status s = wp_fisheye_find_circle(img, &got, &err);
        double cx = got.cx, cy = got.cy, r = got.radius, rms = got.rms;
        double e = fmax(hypot(cx - cases[i].cx, cy - cases[i].cy), fabs(r - cases[i].r));
        CHECK(s == WP_OK && e < 0.3,
              "circle %s: found (%.2f, %.2f) r %.2f, true (%.2f, %.2f) r %.2f: %s",
              cases[i].what, cx, cy, r, cases[i].cx, cases[i].cy, cases[i].r, err.msg);
        printf("circle %-34s error %.3f px (fit rms %.3f px)\n", cases[i].what, e, rms);
        wp_image_destroy(img);
    }
    /* No dark surround: refused, not guessed. */
    wp_image *flat;
    wp_error err = {0};
    wp_image_create(&flat, 100, 80, 3, &err);
    for (int y = 0; y < 80; y++)
        for (int x = 0; x < 100; x++)
            for (int c = 0; c < 3; c++)
                wp_image_pixel(flat, x, y)[c] = (float)(0.5 + 0.01 * (urand() - 0.5));
    wp_circle got;
    CHECK(wp_fisheye_find_circle(flat, &got, &err) == WP_ERR_DATA,
          "a frame without a dark surround is refused");
    wp_image_destroy(flat);
}

/* Harder sky frames: what real all-sky cameras show at the rim. */
typedef struct sky_frame {
    int w, h;
    double cx, cy, r;
    double noise;
    double sun_az;      /* image angle of a sun on the rim (radians); NAN: none */
    bool smear;         /* a CCD's vertical smear column through the sun */
    double cut_from, cut_to, cut_depth; /* buildings: image angles, radius fraction reached */
    double vignette;    /* brightness at the rim relative to the centre */
    double tilt;        /* camera tilt (degrees): the ground fills part of the disc */
    double halo;        /* a housing's soft glow out to 1.3 r (its level) */
    const char *what;
    /* A lens that sees `beyond` degrees below the horizon (equidistant):
     * r is then the image circle's radius, the horizon inside it, with a
     * ground beyond it, a bright rail round it and dark trees along it;
     * and the circle's edge blurred by a Gaussian of `blur` px. */
    double beyond, blur;
} sky_frame;

/* Clipped at 1 as an 8-bit camera does; 2×2 supersampled. */
static wp_image *sky_render(const sky_frame *s)
{
    wp_image *img;
    wp_error err;
    wp_image_create(&img, s->w, s->h, 3, &err);
    bool sun = isfinite(s->sun_az);
    double sx = s->cx + 0.97 * s->r * cos(s->sun_az), sy = s->cy - 0.97 * s->r * sin(s->sun_az);
    double ct = cos(s->tilt * M_PI / 180), st = sin(s->tilt * M_PI / 180);
    for (int y = 0; y < s->h; y++)
        for (int x = 0; x < s->w; x++) {
            double acc = 0;
            for (int j = 0; j < 2; j++)
                for (int i = 0; i < 2; i++) {
                    double px = x + (i + 0.5) / 2, py = y + (j + 0.5) / 2;
                    double dx = px - s->cx, dy = s->cy - py, rr = hypot(dx, dy) / s->r;
                    double v = 0;
                    if (s->beyond > 0) {
                        double rh = 90 / (90 + s->beyond), a = atan2(dy, dx);
                        double k = 1 - (1 - s->vignette) * rr * rr;
                        v = rr < rh * (0.95 + 0.02 * sin(7 * a)) ? 0.8 * k  /* sky */
                            : rr < rh                            ? 0.02     /* trees */
                            : fabs(rr - 1.04 * rh) < 0.006       ? 0.7 * k  /* the rail */
                                                                 : 0.3 * k; /* ground */
                        double e = (hypot(dx, dy) - s->r) / (s->blur * sqrt(2.0));
                        v *= 0.5 * erfc(e);
                        if (s->halo > 0 && rr < 1.3)
                            v += s->halo * fmax(0, 1.3 - rr) / 0.3 * 0.5 * erfc(-e);
                    } else if (rr <= 1) {
                        double a = atan2(dy, dx), th = rr * M_PI / 2;
                        /* the camera's axis tilted towards image-down:
                         * elevation of this pixel's direction */
                        double ex = sin(th) * cos(a), ey = sin(th) * sin(a), ez = cos(th);
                        double up = ez * ct - ey * st;
                        (void)ex;
                        double k = 1 - (1 - s->vignette) * rr * rr;
                        v = up > 0 ? 0.8 * k * (0.6 + 0.4 * up) : 0.25 * k;
                        double aa = a < 0 ? a + 2 * M_PI : a;
                        if (s->cut_to > s->cut_from && aa > s->cut_from && aa < s->cut_to &&
                            rr > s->cut_depth + 0.05 * sin(9 * aa))
                            v = 0; /* as dark as the surround */
                    } else if (s->halo > 0 && rr < 1.3) {
                        v = s->halo * (1.3 - rr) / 0.3;
                    }
                    if (sun) {
                        double d = hypot(px - sx, py - sy) / s->r;
                        v += d < 0.03 ? 5 : 2.5 * exp(-(d - 0.03) / 0.05);
                        if (s->smear && fabs(px - sx) < 3)
                            v += 0.6;
                    }
                    acc += v / 4;
                }
            float *p = wp_image_pixel(img, x, y);
            for (int c = 0; c < 3; c++)
                p[c] = (float)fmin(1.0, acc + 0.01 + s->noise * (urand() - 0.5) * 3.46);
        }
    return img;
}

static void hard_circles(void)
{
    const double N = NAN;
    sky_frame cases[] = {
        {800, 640, 401.3, 322.6, 280.4, 0.005, 1.2, false, 0, 0, 0, 0.5, 0, 0,
         "sun disc on the rim, bloom past it", 0, 0},
        {800, 640, 398.7, 330.2, 281.1, 0.005, 1.9, true, 0, 0, 0, 0.5, 0, 0,
         "sun on the rim with a smear column", 0, 0},
        {800, 640, 402.5, 318.4, 279.6, 0.005, N, false, 3.6, 5.4, 0.72, 0.5, 0, 0,
         "buildings cutting 100° of the circle", 0, 0},
        {800, 640, 399.5, 321.5, 282.0, 0.005, N, false, 0, 0, 0, 0.08, 0, 0,
         "vignetting to 8% at the rim", 0, 0},
        {800, 640, 400.8, 319.9, 280.2, 0.005, 0.3, false, 0, 0, 0, 0.5, 25, 0,
         "camera tilted 25°, sun low", 0, 0},
        {800, 640, 401.1, 321.3, 278.8, 0.005, 2.4, true, 3.4, 4.6, 0.8, 0.5, 10, 0.06,
         "all of it, and a housing's halo", 0, 0},
        {800, 640, 402.2, 317.8, 290.6, 0.005, N, false, 0, 0, 0, 0.5, 0, 0.06,
         "a 194° lens: soft rim, horizon inside", 7, 2.5},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const sky_frame *c = &cases[i];
        wp_image *img = sky_render(c);
        wp_circle got;
        wp_error err = {0};
        wp_status s = wp_fisheye_find_circle(img, &got, &err);
        double e = fmax(hypot(got.cx - c->cx, got.cy - c->cy), fabs(got.radius - c->r));
        CHECK(s == WP_OK && e < 0.5 && got.confidence > 0.5,
              "circle %s: found (%.2f, %.2f) r %.2f (confidence %.2f), true (%.2f, %.2f) "
              "r %.2f: %s", c->what, got.cx, got.cy, got.radius, got.confidence, c->cx, c->cy,
              c->r, err.msg);
        printf("circle %-40s error %.3f px (rms %.3f px, confidence %.2f)\n", c->what, e,
               got.rms, got.confidence);
        wp_image_destroy(img);
    }
    /* Doubtful fits stop, naming the options, rather than report a small
     * rms for a wrong circle: three quarters of the rim hidden, and a
     * bright blob that is no image circle. */
    sky_frame hidden = {800, 640, 400, 320, 280, 0.005, N, false, 0.9, 5.6, 0.45, 0.5, 0, 0,
                        "three quarters hidden", 0, 0};
    wp_image *img = sky_render(&hidden);
    wp_circle got;
    wp_error err = {0};
    wp_status s = wp_fisheye_find_circle(img, &got, &err);
    double e = fmax(hypot(got.cx - 400, got.cy - 320), fabs(got.radius - 280));
    CHECK(s == WP_ERR_DATA ? strstr(err.msg, "--center") && strstr(err.msg, "--radius")
                           : e < 0.5,
          "three quarters hidden: either right (error %.2f px) or refused naming the "
          "options (%s)", e, err.msg);
    printf("circle three quarters hidden: %s (confidence %.2f)\n",
           s == WP_OK ? "found" : err.msg, got.confidence);
    wp_image_destroy(img);
    wp_image_create(&img, 400, 300, 3, &err);
    for (int y = 0; y < 300; y++)
        for (int x = 0; x < 400; x++) {
            double d = hypot((x - 200.0) / 1.6, y - 150.0);
            for (int k = 0; k < 3; k++)
                wp_image_pixel(img, x, y)[k] =
                    (float)(0.01 + 0.8 * exp(-d * d / 3000) + 0.005 * (urand() - 0.5));
        }
    s = wp_fisheye_find_circle(img, &got, &err);
    CHECK(s == WP_ERR_DATA && strstr(err.msg, "--center") && strstr(err.msg, "--radius"),
          "a soft elliptical glow is no image circle: status %d, %s (confidence %.2f)", s,
          err.msg, got.confidence);
    wp_image_destroy(img);
}

static void reorient(void)
{
    /* A 3×2 image with distinct values, turned by each EXIF orientation:
     * the value at display (0, 0) and the display size. */
    static const struct { int o, w, h; float tl; } cases[] = {
        {1, 3, 2, 0}, {2, 3, 2, 2}, {3, 3, 2, 5}, {4, 3, 2, 3},
        {5, 2, 3, 0}, {6, 2, 3, 3}, {7, 2, 3, 5}, {8, 2, 3, 2},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        wp_image *img;
        wp_error err;
        wp_image_create(&img, 3, 2, 1, &err);
        for (int k = 0; k < 6; k++)
            img->data[k] = (float)k;
        CHECK(wp_image_reorient(img, cases[i].o, &err) == WP_OK, "reorient %d", cases[i].o);
        CHECK(img->width == cases[i].w && img->height == cases[i].h &&
                  wp_image_pixel(img, 0, 0)[0] == cases[i].tl,
              "orientation %d: %dx%d, top left %g", cases[i].o, img->width, img->height,
              wp_image_pixel(img, 0, 0)[0]);
        wp_image_destroy(img);
    }
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static wp_image *load(const char *dir, const char *name)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/skycam/%s", dir, name);
    wp_image *img = NULL;
    wp_read_options ro;
    wp_read_options_init(&ro);
    wp_error err;
    if (wp_image_read(&img, path, &ro, &err) != WP_OK) {
        CHECK(false, "%s", err.msg);
        return NULL;
    }
    return img;
}

static void measure(const wp_proj *p, const wp_image *zen, const wp_image *azi,
                    const char *what, double max_med, double max_p95)
{
    int w = zen->width, h = zen->height;
    wp_fisheye fe;
    wp_fisheye_get(p, &fe);
    size_t cap = (size_t)(w / 2 + 1) * (size_t)(h / 2 + 1), n = 0;
    double *e = malloc(cap * sizeof *e);
    for (int y = 0; y < h; y += 2)
        for (int x = 0; x < w; x += 2) {
            double rz = zen->data[(size_t)y * zen->stride + x] * 65535.0;
            double ra = azi->data[(size_t)y * azi->stride + x] * 65535.0;
            if (rz > 65000 || ra > 65000)
                continue;
            double z = rz * 90 / 64000 * M_PI / 180, A = ra * 360 / 64000 * M_PI / 180;
            double t[3] = {-sin(z) * sin(A), cos(z), sin(z) * cos(A)}, d[3];
            if (!wp_proj_to_dir(p, 0, x + 0.5, y + 0.5, d, NULL))
                continue;
            double c[3] = {d[0] - t[0], d[1] - t[1], d[2] - t[2]};
            e[n++] = 2 * asin(fmin(1.0, 0.5 * sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]))) *
                     180 / M_PI;
        }
    qsort(e, n, sizeof *e, cmp);
    double med = n ? e[n / 2] : 99, p95 = n ? e[(size_t)(0.95 * (double)(n - 1))] : 99;
    printf("skycam: equidistant, %s (fov %.2f°, north %.2f°): error median %.3f°, "
           "95th percentile %.3f°, max %.3f° over %zu calibrated pixels\n",
           what, fe.fov, fe.north, med, p95, n ? e[n - 1] : 0, n);
    CHECK(n > 100000 && med < max_med && p95 < max_p95,
          "skycam geometry (%s): median %.3f°, p95 %.3f°", what, med, p95);
    free(e);
}

/* What the calibration maps say of the circle: the zenith, as the
 * centroid of the pixels within 1.5° of it, and the circle of 90°, as a
 * least-squares (Kåsa) circle through the pixels within 0.2° of 90°. */
static void map_circle(const wp_image *zen, double *zx, double *zy, double *cx, double *cy,
                       double *r90)
{
    double sx = 0, sy = 0, sn = 0, A[3][4] = {{0}};
    for (int y = 0; y < zen->height; y++)
        for (int x = 0; x < zen->width; x++) {
            double z = zen->data[(size_t)y * zen->stride + x] * 65535.0 * 90 / 64000;
            double px = x + 0.5, py = y + 0.5;
            if (z < 1.5)
                sx += px, sy += py, sn++;
            if (fabs(z - 90) < 0.2) {
                double v[4] = {px, py, 1, -(px * px + py * py)};
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 4; j++)
                        A[i][j] += v[i] * v[j];
            }
        }
    *zx = sx / sn;
    *zy = sy / sn;
    for (int i = 0; i < 3; i++) /* Gauss-Jordan on the 3×3 normal equations */
        for (int k = 0; k < 3; k++)
            if (k != i) {
                double f = A[k][i] / A[i][i];
                for (int j = 0; j < 4; j++)
                    A[k][j] -= f * A[i][j];
            }
    double D = A[0][3] / A[0][0], E = A[1][3] / A[1][1], F = A[2][3] / A[2][2];
    *cx = -D / 2;
    *cy = -E / 2;
    *r90 = sqrt(D * D / 4 + E * E / 4 - F);
}

/* The geometry against the camera's calibration: zenith and azimuth of
 * every calibrated pixel (raw 65535 = outside) against the direction our
 * equidistant lens gives it, with the circle found in the photograph, a
 * 180° field, and the best north. */
static void skycam(void)
{
    const char *dir = getenv("WORLDPROJ_DATA");
    char buf[4096];
    if (!dir) {
        const char *src = getenv("WORLDPROJ_SOURCE");
        snprintf(buf, sizeof buf, "%s/../shared/data", src ? src : ".");
        dir = buf;
    }
    char probe[4200];
    snprintf(probe, sizeof probe, "%s/skycam/zenith_visible.jp2", dir);
    FILE *f = fopen(probe, "rb");
    if (!f) {
        check_skip("skycam: the shared test images are not there ($WORLDPROJ_DATA)");
        return;
    }
    fclose(f);
    wp_image *photo = load(dir, "image_20250706152130.jpg");
    wp_image *zen = load(dir, "zenith_visible.jp2"), *azi = load(dir, "azimuth_visible.jp2");
    if (!photo || !zen || !azi)
        return;
    double zx, zy, mx, my, mr;
    map_circle(zen, &zx, &zy, &mx, &my, &mr);
    printf("skycam maps: zenith at (%.2f, %.2f); 90° on the circle (%.2f, %.2f) r %.2f\n", zx,
           zy, mx, my, mr);
    /* The photograph's rim is soft and busy (its lens sees some 7° below
     * the horizon: the image circle, r ≈ 888 px, has a soft edge, the 90°
     * circle none; trees darker than the housing's halo over a third of
     * it): the circle is either found close to the maps' zenith or refused
     * as doubtful, naming the options; never a confident wrong circle. */
    wp_circle got;
    wp_error err = {0};
    wp_status cs = wp_fisheye_find_circle(photo, &got, &err);
    double off = hypot(got.cx - zx, got.cy - zy);
    printf("skycam: image circle centre (%.2f, %.2f) radius %.2f px (rms %.2f px, confidence "
           "%.2f): %.2f px from the maps' zenith, %s\n", got.cx, got.cy, got.radius, got.rms,
           got.confidence, off, cs == WP_OK ? "accepted" : "refused");
    CHECK(cs == WP_OK ? off < 3 : cs == WP_ERR_DATA && strstr(err.msg, "--center") != NULL,
          "skycam circle (%.2f, %.2f) r %.2f against the maps' zenith (%.2f, %.2f) and 90° "
          "radius %.2f: %s", got.cx, got.cy, got.radius, zx, zy, mr, err.msg);
    /* The lens measured below from the maps' own centre and 90° circle. */
    double cx = zx, cy = zy, r = mr;
    int w = zen->width, h = zen->height;
    /* The best north: the circular mean of true − ours (at north 0). */
    wp_proj p;
    wp_proj_init(&p, &wp_proj_equidistant, w, h, &err);
    wp_fisheye fe = {.cx = cx, .cy = cy, .radius = r, .fov = 180};
    wp_fisheye_set(&p, &fe, &err);
    double sc = 0, ss = 0;
    for (int y = 0; y < h; y += 8)
        for (int x = 0; x < w; x += 8) {
            double rz = zen->data[(size_t)y * zen->stride + x] * 65535.0;
            double ra = azi->data[(size_t)y * azi->stride + x] * 65535.0;
            double d[3];
            if (rz > 65000 || ra > 65000 || rz * 90 / 64000 < 10 ||
                !wp_proj_to_dir(&p, 0, x + 0.5, y + 0.5, d, NULL))
                continue;
            double ours = atan2(-d[0], d[2]), truth = ra * 360 / 64000 * M_PI / 180;
            sc += cos(truth - ours);
            ss += sin(truth - ours);
        }
    fe.north = atan2(ss, sc) * 180 / M_PI;
    if (fe.north < 0)
        fe.north += 360;
    wp_fisheye_set(&p, &fe, &err);
    CHECK(fabs(fe.north - 135) < 5, "skycam north %.1f, MANIFEST says ≈135", fe.north);
    measure(&p, zen, azi, "maps' centre and 90° radius", 0.3, 0.6);
    /* The best equidistant lens for this camera: the scale (degrees per
     * pixel of radius) fitted to the calibration, ρ = k·θ by least
     * squares, with the found centre; the field at the circle follows. */
    double sxy = 0, sxx = 0;
    for (int y = 0; y < h; y += 4)
        for (int x = 0; x < w; x += 4) {
            double rz = zen->data[(size_t)y * zen->stride + x] * 65535.0;
            if (rz > 65000)
                continue;
            double th = rz * 90 / 64000, rho = hypot(x + 0.5 - cx, y + 0.5 - cy);
            sxy += rho * th;
            sxx += th * th;
        }
    double k = sxy / sxx;
    fe.fov = 2 * r / k;
    wp_fisheye_set(&p, &fe, &err);
    printf("skycam: fitted scale %.3f px/deg, so the circle's field is %.2f°\n", k, fe.fov);
    /* The photograph's image circle is not the 90° circle: the lens sees
     * below the horizon, and its field follows from the scale. */
    printf("skycam: the image circle found (r %.1f px) is %.1f px outside the maps' 90° "
           "circle: a field of about %.0f° at this scale\n", got.radius, got.radius - mr,
           2 * got.radius / k);
    CHECK(fabs(k - 9.2) < 0.2, "skycam scale %.3f px/deg, MANIFEST says ≈9.2", k);
    measure(&p, zen, azi, "maps' centre, fitted scale", 0.3, 0.6);

    /* The lens fitted to the maps (wp_calibration_fit): the target
     * is 0.1° at the 95th percentile. The maps as degrees first. */
    wp_calib_error fit, again;
    wp_fisheye lf;
    CHECK(wp_calibration_scale(zen, 90.0 / 64000, &err) == WP_OK &&
              wp_calibration_scale(azi, 360.0 / 64000, &err) == WP_OK,
          "maps scaled: %s", err.msg);
    CHECK(wp_calibration_fit(zen, azi, &lf, &fit, &err) == WP_OK, "calibration fit: %s",
          err.msg);
    printf("skycam: lens fitted to the maps: centre (%.2f, %.2f), north %.2f°, fov %.2f°, "
           "degree %d: error median %.4f°, p95 %.4f°, max %.4f° over %zu pixels\n", lf.cx,
           lf.cy, lf.north, lf.fov, lf.ncoef, fit.median, fit.p95, fit.max, fit.pixels);
    CHECK(fit.p95 <= 0.1 && hypot(lf.cx - zx, lf.cy - zy) < 1,
          "fitted lens: p95 %.3f° (target 0.1°), centre %.2f px from the maps' zenith", fit.p95,
          hypot(lf.cx - zx, lf.cy - zy));
    wp_proj lp;
    wp_proj_init(&lp, &wp_proj_polynomial, w, h, &err);
    wp_fisheye_set(&lp, &lf, &err);
    CHECK(wp_calibration_measure(&lp, zen, azi, &again, &err) == WP_OK &&
              fabs(again.p95 - fit.p95) < 0.01,
          "the fitted lens measured again: p95 %.4f° against the fit's %.4f°", again.p95,
          fit.p95);
    wp_image_destroy(photo);
    wp_image_destroy(zen);
    wp_image_destroy(azi);
}

int main(void)
{
    frames();
    circles();
    hard_circles();
    calibrated_models();
    lens_files();
    sun();
    sun_day();
    reorient();
    skycam();
    return check_finish("fisheye");
}
