/* motionblur.c — motion blur (wp_resample_motion) against brute force:
 * the average of many instantaneous EWA frames over the shutter.
 *
 *   motionblur [WIDTH [FRAMES]]     (default 320 and 512)
 *
 * A 512-pixel cube of envgen's grid scene (thin lines, sharp labels: the
 * hardest case for a sum of footprints) seen by a 90° 16:9 camera that
 * pans, rolls, or does both while the shutter is open. For each motion it
 * prints the RMSE and largest difference between the blurred frame and
 * the average of FRAMES instantaneous frames at the orientations of times
 * (k + ½)/FRAMES, the same for the unblurred frame (how much blur there
 * is to get right), and the wall time of each (noisy on a shared
 * machine; `valgrind --tool=callgrind` gives instruction counts).
 */
#include "bench.h"
#include "worldproj.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static void stats(const wp_image *a, const wp_image *b, double *rmse, double *mx)
{
    double se = 0;
    *mx = 0;
    size_t n = a->stride * (size_t)a->height;
    for (size_t i = 0; i < n; i++) {
        double d = a->data[i] - b->data[i];
        se += d * d;
        *mx = fmax(*mx, fabs(d));
    }
    *rmse = sqrt(se / n);
}

int main(int argc, char **argv)
{
    int w = argc > 1 ? atoi(argv[1]) : 320, frames = argc > 2 ? atoi(argv[2]) : 512;
    int h = w * 9 / 16;
    wp_error err = {0};
    wp_scene scene;
    wp_scene_init(&scene, WP_SCENE_GRID);
    wp_source *fn, *src;
    wp_proj cube, cam;
    wp_image *faces[6];
    wp_source_create_fn(&fn, 3, wp_scene_eval, &scene, &err);
    wp_proj_init(&cube, &wp_proj_cube, 512, 512, &err);
    for (int f = 0; f < 6; f++)
        wp_image_create(&faces[f], 512, 512, 3, &err);
    wp_resample_options ro;
    wp_resample_options_init(&ro);
    ro.filter = WP_FILTER_SUPERSAMPLE;
    wp_resample(fn, &cube, faces, &ro, &err);
    if (wp_source_create(&src, &cube, faces, &err) != WP_OK ||
        wp_source_build_pyramid(src, &err) != WP_OK) {
        fprintf(stderr, "motionblur: %s\n", err.msg);
        return 1;
    }
    wp_proj_init(&cam, &wp_proj_persp, w, h, &err);
    cam.param[0] = 90;
    struct { const char *name; double y0, p0, r0, y1, p1, r1; } motion[] = {
        {"pan 8 deg", 10, 5, 0, 18, 5, 0},
        {"roll 20 deg", 0, 20, 0, 0, 20, 20},
        {"pan 6, tilt 3, roll 12 deg", 30, -10, 0, 36, -7, 12},
    };
    wp_image *blur, *one, *avg, *still;
    wp_image_create(&blur, w, h, 3, &err);
    wp_image_create(&one, w, h, 3, &err);
    wp_image_create(&avg, w, h, 3, &err);
    wp_image_create(&still, w, h, 3, &err);
    printf("camera %dx%d, 90 deg; 512 px cube of the grid scene; brute force %d frames\n", w,
           h, frames);
    printf("| motion | blur vs brute RMSE | max | unblurred vs brute RMSE | blur s | one frame s | brute s |\n");
    printf("|---|---|---|---|---|---|---|\n");
    for (size_t m = 0; m < sizeof motion / sizeof motion[0]; m++) {
        double R0[3][3], R1[3][3];
        wp_rotation_from_ypr(R0, motion[m].y0, motion[m].p0, motion[m].r0);
        wp_rotation_from_ypr(R1, motion[m].y1, motion[m].p1, motion[m].r1);
        wp_resample_options_init(&ro);
        ro.filter = WP_FILTER_EWA;
        memcpy(ro.rotation, R0, sizeof R0);
        double t0 = bench_now();
        wp_resample(src, &cam, &still, &ro, &err);
        double t1 = bench_now();
        wp_resample_motion(src, &cam, (const double(*)[3])R1, &blur, &ro, &err);
        double t2 = bench_now();
        memset(avg->data, 0, sizeof(float) * avg->stride * (size_t)h);
        for (int k = 0; k < frames; k++) {
            wp_rotation_slerp(ro.rotation, (const double(*)[3])R0, (const double(*)[3])R1,
                              (k + 0.5) / frames);
            wp_resample(src, &cam, &one, &ro, &err);
            for (size_t i = 0; i < avg->stride * (size_t)h; i++)
                avg->data[i] += one->data[i] / frames;
        }
        double t3 = bench_now(), e, mx, u, umx;
        stats(blur, avg, &e, &mx);
        stats(still, avg, &u, &umx);
        printf("| %s | %.5f | %.4f | %.4f | %.2f | %.2f | %.2f |\n", motion[m].name, e, mx, u,
               t2 - t1, t1 - t0, t3 - t2);
    }
    wp_image_destroy(blur);
    wp_image_destroy(one);
    wp_image_destroy(avg);
    wp_image_destroy(still);
    for (int f = 0; f < 6; f++)
        wp_image_destroy(faces[f]);
    wp_source_destroy(src);
    wp_source_destroy(fn);
    return 0;
}
