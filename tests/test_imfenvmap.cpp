// test_imfenvmap.cpp — our latitude-longitude and cube projections against
// OpenEXR's own ImfEnvmap functions, the definition DESIGN.md adopts.
//
// OpenEXR puts the first and last pixel centres on the extremes (a face
// position p in [0, N−1]); we use the area convention (s in [0, N]), so the
// same point is s = p · N / (N − 1). With that, directions, faces and
// positions must agree to rounding.
#include <ImfEnvmap.h>

#include <cmath>
#include <cstdio>

extern "C" {
#include "check.h"
#include "wp_proj.h"
}

using namespace Imf;
using Imath::Box2i;
using Imath::V2f;
using Imath::V2i;
using Imath::V3f;

static double angle(const double a[3], V3f b)
{
    /* The chord, not acos of the dot product: that loses half the digits. */
    double n = std::sqrt(double(b.x) * b.x + double(b.y) * b.y + double(b.z) * b.z);
    return std::hypot(std::hypot(a[0] - b.x / n, a[1] - b.y / n), a[2] - b.z / n);
}

static void latlong()
{
    const int W = 64, H = 32;
    Box2i dw(V2i(0, 0), V2i(W - 1, H - 1));
    wp_proj p;
    wp_error err;
    wp_proj_init(&p, &wp_proj_latlong, W, H, &err);
    double worst = 0, worst_pos = 0;
    for (int j = 0; j <= 40; j++)
        for (int i = 0; i <= 80; i++) {
            V2f pos(i * (W - 1) / 80.0f, j * (H - 1) / 40.0f);
            V3f ref = LatLongMap::direction(dw, pos);
            double d[3];
            wp_proj_to_dir(&p, 0, pos.x * W / (W - 1.0), pos.y * H / (H - 1.0), d, NULL);
            worst = std::fmax(worst, angle(d, ref));
            if (j == 0 || j == 40 || i == 0 || i == 80)
                continue; /* poles and the seam have no unique position */
            V2f rp = LatLongMap::pixelPosition(dw, ref);
            int pl;
            double x, y;
            wp_proj_from_dir(&p, d, &pl, &x, &y, NULL);
            worst_pos = std::fmax(worst_pos, std::hypot(x * (W - 1.0) / W - rp.x,
                                                        y * (H - 1.0) / H - rp.y));
        }
    CHECK(worst < 1e-5, "latlong directions differ from ImfEnvmap by %.3g rad", worst);
    CHECK(worst_pos < 1e-3, "latlong positions differ from ImfEnvmap by %.3g px", worst_pos);
}

static void cube()
{
    const int N = 16;
    Box2i dw(V2i(0, 0), V2i(N - 1, 6 * N - 1));
    wp_proj p;
    wp_error err;
    wp_proj_init(&p, &wp_proj_cube, N, N, &err);
    double worst = 0, worst_pos = 0;
    int wrong_face = 0;
    for (int f = 0; f < 6; f++) {
        /* The strip's face order: face f's data window starts N·f rows down. */
        Box2i fw = CubeMap::dataWindowForFace(CubeMapFace(f), dw);
        CHECK(fw.min.y == f * N && fw.max.y == f * N + N - 1 && fw.min.x == 0,
              "face %d of the strip at rows %d..%d", f, fw.min.y, fw.max.y);
        for (int j = 0; j <= 30; j++)
            for (int i = 0; i <= 30; i++) {
                V2f pif(i * (N - 1) / 30.0f, j * (N - 1) / 30.0f);
                /* pif is OpenEXR's abstract face coordinate; pixelPosition
                 * gives where it lies in the strip, i.e. in the face image. */
                V3f ref = CubeMap::direction(CubeMapFace(f), dw, pif);
                V2f sp = CubeMap::pixelPosition(CubeMapFace(f), dw, pif);
                double d[3];
                wp_proj_to_dir(&p, f, (sp.x - fw.min.x) * N / (N - 1.0),
                               (sp.y - fw.min.y) * N / (N - 1.0), d, NULL);
                worst = std::fmax(worst, angle(d, ref));
                if (i == 0 || i == 30 || j == 0 || j == 30)
                    continue; /* edges belong to two faces */
                CubeMapFace rf;
                V2f rp;
                CubeMap::faceAndPixelPosition(ref, dw, rf, rp);
                Box2i rw = CubeMap::dataWindowForFace(rf, dw);
                rp = CubeMap::pixelPosition(rf, dw, rp) - V2f(rw.min.x, rw.min.y);
                int pl;
                double x, y;
                wp_proj_from_dir(&p, d, &pl, &x, &y, NULL);
                if (pl != int(rf)) {
                    wrong_face++;
                    continue;
                }
                worst_pos = std::fmax(worst_pos, std::hypot(x * (N - 1.0) / N - rp.x,
                                                            y * (N - 1.0) / N - rp.y));
            }
    }
    CHECK(worst < 1e-5, "cube directions differ from ImfEnvmap by %.3g rad", worst);
    CHECK(wrong_face == 0, "%d positions on another face than ImfEnvmap's", wrong_face);
    CHECK(worst_pos < 1e-3, "cube positions differ from ImfEnvmap by %.3g px", worst_pos);
}

int main()
{
    latlong();
    cube();
    return check_finish("imfenvmap");
}
