/* test_proj.c — properties every projection must have, and the fixed
 * conventions of DESIGN.md pinned by known directions.
 *
 * For each projection: pixel → direction → pixel returns to the start;
 * directions are unit length; both Jacobians agree with finite
 * differences; the solid angle of all valid pixels sums to what the class
 * says it covers (solid_angle: 4π when 0, 2π for the half cube and a 180°
 * fisheye), counting each direction once (at the pixel from_dir gives);
 * the batch forms (to_dir_row, from_dir_row) agree with the scalar ones,
 * beyond the planes' edges too; a layout of pieces tiles its pixels by
 * its pieces (pieces()). The fast arctangent the row forms use is
 * checked against libm's atan2 over every octant and the signed zeros.
 */
#include "check.h"
#include "core/fastmath.h"
#include "wp_proj.h"

#include <math.h>
#include <string.h>

static double urand(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return ((*s >> 8) & 0xffffff) / 16777216.0;
}

static double len3(const double d[3])
{
    return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

/* The pad of the cube's cells (param[0], v360's in_pad / out_pad) for
 * the property tests: 0, then again padded. */
static double cube_pad;

static void init(wp_proj *p, const wp_proj_class *cls)
{
    int w, h;
    cls->default_size(64, &w, &h);
    wp_error err;
    wp_proj_init(p, cls, w, h, &err);
    if (cls == &wp_proj_cube)
        p->param[0] = cube_pad;
}

static void round_trip(const wp_proj_class *cls)
{
    wp_proj p;
    init(&p, cls);
    unsigned seed = 1;
    int bad = 0, tried = 0;
    double worst = 0;
    for (int i = 0; i < 20000; i++) {
        int pl = (int)(urand(&seed) * cls->planes);
        double x = urand(&seed) * p.width, y = urand(&seed) * p.height;
        double d[3];
        if (!wp_proj_to_dir(&p, pl, x, y, d, NULL))
            continue;
        tried++;
        CHECK_NEAR(len3(d), 1.0, 1e-12, cls->name);
        int pl2;
        double x2, y2;
        if (!wp_proj_from_dir(&p, d, &pl2, &x2, &y2, NULL)) {
            bad++;
            continue;
        }
        double e = pl2 == pl ? hypot(x2 - x, y2 - y) : 1e9;
        /* A position on a face edge may come back on the neighbour. */
        if (e > 1e-7) {
            double d2[3];
            wp_proj_to_dir(&p, pl2, x2, y2, d2, NULL);
            double ang = 2 * asin(fmin(1.0, 0.5 * sqrt((d[0] - d2[0]) * (d[0] - d2[0]) +
                                                       (d[1] - d2[1]) * (d[1] - d2[1]) +
                                                       (d[2] - d2[2]) * (d[2] - d2[2]))));
            if (ang > 1e-9)
                bad++;
        }
        if (pl2 == pl && e > worst)
            worst = e;
    }
    CHECK(tried > 10000, "%s: only %d valid samples", cls->name, tried);
    CHECK(bad == 0, "%s: %d of %d round trips failed (worst %.3g px)", cls->name,
          bad, tried, worst);
}

static void jacobians(const wp_proj_class *cls)
{
    wp_proj p;
    init(&p, cls);
    unsigned seed = 7;
    double worst_to = 0, worst_from = 0;
    for (int i = 0; i < 3000; i++) {
        int pl = (int)(urand(&seed) * cls->planes);
        /* Stay away from edges, poles and the rim, where the mappings
         * bend or have singularities. */
        double x = (0.05 + 0.9 * urand(&seed)) * p.width;
        double y = (0.05 + 0.9 * urand(&seed)) * p.height;
        double d[3], J[3][2], dp[3], dm[3];
        if (!wp_proj_to_dir(&p, pl, x, y, d, J))
            continue;
        const double h = 1e-5;
        bool ok = true;
        for (int k = 0; k < 2 && ok; k++) {
            double xp = x + (k == 0 ? h : 0), yp = y + (k == 1 ? h : 0);
            double xm = x - (k == 0 ? h : 0), ym = y - (k == 1 ? h : 0);
            if (!wp_proj_to_dir(&p, pl, xp, yp, dp, NULL) ||
                !wp_proj_to_dir(&p, pl, xm, ym, dm, NULL)) {
                ok = false;
                break;
            }
            for (int c = 0; c < 3; c++) {
                double fd = (dp[c] - dm[c]) / (2 * h);
                double e = fabs(fd - J[c][k]) / (1e-3 + fabs(fd));
                if (e > worst_to)
                    worst_to = e;
            }
        }
        if (!ok)
            continue;
        int pl2;
        double x2, y2, K[2][3];
        /* Scale the direction: from_dir must accept any length. */
        double s[3] = {2.5 * d[0], 2.5 * d[1], 2.5 * d[2]};
        if (!wp_proj_from_dir(&p, s, &pl2, &x2, &y2, K) || pl2 != pl)
            continue;
        for (int c = 0; c < 3; c++) {
            double a[3] = {s[0], s[1], s[2]}, b[3] = {s[0], s[1], s[2]};
            a[c] += h;
            b[c] -= h;
            int q;
            double xa, ya, xb, yb;
            wp_proj_from_dir(&p, a, &q, &xa, &ya, NULL);
            wp_proj_from_dir(&p, b, &q, &xb, &yb, NULL);
            double fx = (xa - xb) / (2 * h), fy = (ya - yb) / (2 * h);
            double ex = fabs(fx - K[0][c]) / (1e-3 + fabs(fx));
            double ey = fabs(fy - K[1][c]) / (1e-3 + fabs(fy));
            if (ex > worst_from)
                worst_from = ex;
            if (ey > worst_from)
                worst_from = ey;
        }
    }
    CHECK(worst_to < 1e-4, "%s: to_dir Jacobian off by %.3g (relative)", cls->name, worst_to);
    CHECK(worst_from < 1e-4, "%s: from_dir Jacobian off by %.3g (relative)", cls->name,
          worst_from);
}

static void solid_angle(const wp_proj_class *cls)
{
    wp_proj p;
    int w, h;
    cls->default_size(256, &w, &h);
    wp_error err;
    wp_proj_init(&p, cls, w, h, &err);
    const int sub = 4;
    double total = 0;
    for (int pl = 0; pl < cls->planes; pl++)
        for (int y = 0; y < h * sub; y++)
            for (int x = 0; x < w * sub; x++) {
                double d[3], J[3][2];
                double px = (x + 0.5) / sub, py = (y + 0.5) / sub, qx, qy;
                int qp;
                if (!wp_proj_to_dir(&p, pl, px, py, d, J))
                    continue;
                /* Pixels repeating a direction owned elsewhere (the half
                 * cube's corners) are not coverage. */
                if (!wp_proj_from_dir(&p, d, &qp, &qx, &qy, NULL) || qp != pl ||
                    hypot(qx - px, qy - py) > 1e-6)
                    continue;
                double c[3] = {J[1][0] * J[2][1] - J[2][0] * J[1][1],
                               J[2][0] * J[0][1] - J[0][0] * J[2][1],
                               J[0][0] * J[1][1] - J[1][0] * J[0][1]};
                total += len3(c) / (sub * sub);
            }
    /* The mirror ball's area element grows without bound at the rim, and
     * the angular map's disc edge is cut by the pixel grid. */
    double want = cls->solid_angle > 0 ? cls->solid_angle : 4 * M_PI;
    /* The orthographic fisheye's area element, like the mirror ball's,
     * grows without bound at its rim. */
    double tol = cls == &wp_proj_mirrorball || cls == &wp_proj_orthographic ? 0.05 : (cls->planes == 6 || cls->border != WP_BORDER_CLAMP) ? 1e-4 : 0.01;
    CHECK(fabs(total / want - 1) < tol, "%s: total solid angle %.6f × 4π (expected %.6f)",
          cls->name, total / (4 * M_PI), want / (4 * M_PI));
}

static void expect_dir(const wp_proj_class *cls, int w, int h, int plane,
                       double x, double y, double ex, double ey, double ez,
                       const char *what)
{
    wp_proj p;
    wp_error err;
    wp_proj_init(&p, cls, w, h, &err);
    double d[3];
    bool ok = wp_proj_to_dir(&p, plane, x, y, d, NULL);
    double n = sqrt(ex * ex + ey * ey + ez * ez);
    CHECK(ok && fabs(d[0] - ex / n) < 1e-9 && fabs(d[1] - ey / n) < 1e-9 &&
              fabs(d[2] - ez / n) < 1e-9,
          "%s %s: got (%.6f %.6f %.6f)", cls->name, what, d[0], d[1], d[2]);
}

static void conventions(void)
{
    /* Latitude-longitude: centre +Z, a quarter in +X, left edge −Z
     * (longitude +π), top +Y. */
    expect_dir(&wp_proj_latlong, 8, 4, 0, 4, 2, 0, 0, 1, "centre");
    expect_dir(&wp_proj_latlong, 8, 4, 0, 2, 2, 1, 0, 0, "quarter width");
    expect_dir(&wp_proj_latlong, 8, 4, 0, 6, 2, -1, 0, 0, "three quarters");
    expect_dir(&wp_proj_latlong, 8, 4, 0, 0, 2, 0, 0, -1, "left edge");
    expect_dir(&wp_proj_latlong, 8, 4, 0, 4, 0, 0, 1, 0, "top");
    expect_dir(&wp_proj_equalarea, 8, 4, 0, 4, 1, 0, 0.5, sqrt(0.75), "sin lat ½");
    /* Cube: the corners of ImfEnvmap.h's diagram (vertex bits x, y, z). */
    static const int corners[6][4] = {{3, 7, 1, 5}, {6, 2, 4, 0}, {6, 7, 2, 3},
                                      {0, 1, 4, 5}, {7, 6, 5, 4}, {2, 3, 0, 1}};
    for (int f = 0; f < 6; f++)
        for (int k = 0; k < 4; k++) {
            int v = corners[f][k];
            char what[32];
            snprintf(what, sizeof what, "face %d corner %d", f, k);
            expect_dir(&wp_proj_cube, 4, 4, f, (k & 1) ? 4 : 0, (k & 2) ? 4 : 0,
                       (v & 1) ? 1 : -1, (v & 2) ? 1 : -1, (v & 4) ? 1 : -1, what);
        }
    /* Angular map and mirror ball: centre front, right half-way −X (angular)
     * or at r = sin 45° (mirror ball), top edge toward the back. */
    expect_dir(&wp_proj_angular, 8, 8, 0, 4, 4, 0, 0, 1, "centre");
    expect_dir(&wp_proj_angular, 8, 8, 0, 6, 4, -1, 0, 0, "right half-way");
    expect_dir(&wp_proj_angular, 8, 8, 0, 4, 2, 0, 1, 0, "up half-way");
    expect_dir(&wp_proj_mirrorball, 8, 8, 0, 4, 4, 0, 0, 1, "centre");
    expect_dir(&wp_proj_mirrorball, 8, 8, 0, 4 + 4 * sqrt(0.5), 4, -1, 0, 0,
               "right at sin 45°");
    /* Perspective: looks along +Z, right −X, up +Y; a square 90° view is
     * the cube's +Z face, corner for corner. */
    expect_dir(&wp_proj_persp, 8, 6, 0, 4, 3, 0, 0, 1, "centre");
    expect_dir(&wp_proj_persp, 8, 6, 0, 8, 3, -1, 0, 1, "right edge at 45°");
    expect_dir(&wp_proj_persp, 8, 6, 0, 4, 0, 0, 0.75, 1, "top edge");
    for (int k = 0; k < 4; k++) {
        double c[3];
        wp_proj q;
        wp_error e2;
        wp_proj_init(&q, &wp_proj_cube, 4, 4, &e2);
        wp_proj_to_dir(&q, WP_FACE_PZ, (k & 1) ? 4 : 0, (k & 2) ? 4 : 0, c, NULL);
        expect_dir(&wp_proj_persp, 4, 4, 0, (k & 1) ? 4 : 0, (k & 2) ? 4 : 0, c[0], c[1],
                   c[2], "corner of the +Z face");
    }
    wp_proj p;
    wp_error err;
    double d[3];
    wp_proj_init(&p, &wp_proj_persp, 8, 6, &err);
    p.param[0] = 0;
    p.param[1] = 90; /* vertical field only: the top edge is at 45° */
    CHECK(wp_proj_to_dir(&p, 0, 4, 0, d, NULL) && fabs(d[1] - d[2]) < 1e-12,
          "persp: vertical field of view");
    CHECK(!wp_proj_from_dir(&p, (double[3]){0, 0, -1}, &(int){0}, &d[0], &d[1], NULL),
          "persp: nothing behind the camera");
    wp_proj_init(&p, &wp_proj_angular, 8, 8, &err);
    CHECK(!wp_proj_to_dir(&p, 0, 0.2, 0.2, d, NULL), "angular: corner outside the disc");
}

/* v360's cylindricalea at its default fields is Hall's map (equalarea);
 * its octahedron is the octahedral map turned to face the front; a
 * Pannini view with d → 0 is the pinhole camera's square 90° view. */
static void v360_relatives(void)
{
    static const struct {
        const wp_proj_class *a, *b;
        double pa;
    } pairs[] = {
        {&wp_proj_cylindricalea, &wp_proj_equalarea, 0},
        {&wp_proj_pannini, &wp_proj_persp, 1e-12},
    };
    for (size_t k = 0; k < sizeof pairs / sizeof pairs[0]; k++) {
        wp_proj a, b;
        wp_error err;
        wp_proj_init(&a, pairs[k].a, 64, pairs[k].a == &wp_proj_pannini ? 64 : 32, &err);
        wp_proj_init(&b, pairs[k].b, a.width, a.height, &err);
        a.param[0] = pairs[k].pa;
        double worst = 0;
        for (int y = 0; y < a.height; y++)
            for (int x = 0; x < a.width; x++) {
                double da[3], db[3];
                CHECK(wp_proj_to_dir(&a, 0, x + 0.5, y + 0.5, da, NULL) &&
                          wp_proj_to_dir(&b, 0, x + 0.5, y + 0.5, db, NULL),
                      "%s at (%d, %d)", pairs[k].a->name, x, y);
                for (int c = 0; c < 3; c++)
                    worst = fmax(worst, fabs(da[c] - db[c]));
            }
        CHECK(worst < 1e-9, "%s differs from %s by %g", pairs[k].a->name, pairs[k].b->name,
              worst);
    }
    /* The octahedron's centre is the front, its top +Y, its left +X. */
    expect_dir(&wp_proj_octahedron_v360, 8, 8, 0, 4, 4, 0, 0, 1, "centre");
    expect_dir(&wp_proj_octahedron_v360, 8, 8, 0, 4, 0, 0, 1, 0, "top");
    expect_dir(&wp_proj_octahedron_v360, 8, 8, 0, 0, 4, 1, 0, 0, "left");
}

static void rotations(void)
{
    double R[3][3];
    struct { double y, p, r, in[3], out[3]; } cases[] = {
        {90, 0, 0, {0, 0, 1}, {-1, 0, 0}},  /* yaw right: front shows −X */
        {0, 90, 0, {0, 0, 1}, {0, 1, 0}},   /* pitch up: front shows +Y */
        {0, 0, 90, {0, 1, 0}, {-1, 0, 0}},  /* roll right: up shows −X */
        {90, 90, 0, {0, 0, 1}, {0, 1, 0}},
        {0, 0, 0, {0.3, 0.4, 0.5}, {0.3, 0.4, 0.5}},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        wp_rotation_from_ypr(R, cases[i].y, cases[i].p, cases[i].r);
        double o[3];
        for (int k = 0; k < 3; k++)
            o[k] = R[k][0] * cases[i].in[0] + R[k][1] * cases[i].in[1] +
                   R[k][2] * cases[i].in[2];
        CHECK(fabs(o[0] - cases[i].out[0]) < 1e-12 && fabs(o[1] - cases[i].out[1]) < 1e-12 &&
                  fabs(o[2] - cases[i].out[2]) < 1e-12,
              "rotation case %zu: got (%g %g %g)", i, o[0], o[1], o[2]);
    }
    wp_rotation_from_ypr(R, 0, 0, 0);
    CHECK(wp_rotation_is_identity((const double(*)[3])R), "zero rotation is the identity");
    /* wp_rotation_to_ypr gives back angles that make the same matrix,
     * the very angles inside their ranges, straight up and down too. */
    const double ypr[][3] = {{10, 20, 30},  {-170, 5, 100}, {123, -80, -179}, {0, 90, 0},
                             {45, 90, 30},  {-60, -90, 10}, {179.5, 0.1, 0},  {0, 0, 180},
                             {270, 45, 0}, {30, 100, 0}};
    for (size_t i = 0; i < sizeof ypr / sizeof ypr[0]; i++) {
        double A[3][3], B[3][3], a[3], err = 0;
        wp_rotation_from_ypr(A, ypr[i][0], ypr[i][1], ypr[i][2]);
        wp_rotation_to_ypr((const double(*)[3])A, a);
        wp_rotation_from_ypr(B, a[0], a[1], a[2]);
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                err = fmax(err, fabs(A[r][c] - B[r][c]));
        CHECK(err < 1e-12 && a[0] > -180 && a[0] <= 180 && fabs(a[1]) <= 90 && a[2] > -180 &&
                  a[2] <= 180,
              "to_ypr(%g, %g, %g) = (%g, %g, %g), matrix off by %g", ypr[i][0], ypr[i][1],
              ypr[i][2], a[0], a[1], a[2], err);
        if (fabs(ypr[i][1]) < 90 && ypr[i][0] > -180 && ypr[i][0] <= 180 && ypr[i][2] > -180 &&
            ypr[i][2] <= 180)
            CHECK(fabs(a[0] - ypr[i][0]) + fabs(a[1] - ypr[i][1]) + fabs(a[2] - ypr[i][2]) < 1e-9,
                  "to_ypr(%g, %g, %g) = (%g, %g, %g)", ypr[i][0], ypr[i][1], ypr[i][2], a[0],
                  a[1], a[2]);
    }
}

/* Rows of positions (with a step that is not a whole pixel, from beyond
 * the left edge to beyond the right), and the directions of a sphere's
 * worth of random vectors of any length, through both forms. */
static void rows(const wp_proj_class *cls)
{
    wp_proj p;
    init(&p, cls);
    enum { N = 300 };
    double dx[N], dy[N], dz[N], x[N], y[N];
    int pl[N];
    unsigned char ok[N];
    static double Jt[2][3][N], Jf[2][3][N];
    const wp_jac_row jt = {{{Jt[0][0], Jt[0][1], Jt[0][2]}, {Jt[1][0], Jt[1][1], Jt[1][2]}}};
    const wp_jac_row jf = {{{Jf[0][0], Jf[0][1], Jf[0][2]}, {Jf[1][0], Jf[1][1], Jf[1][2]}}};
    double worst_d = 0, worst_x = 0, worst_j = 0;
    int mismatched = 0;
    for (int plane = 0; plane < cls->planes; plane++)
        for (double yy = -2.25; yy < p.height + 2; yy += p.height / 7.0) {
            double x0 = -3.1, step = (p.width + 6.0) / N;
            wp_proj_to_dir_row(&p, plane, x0, step, yy, N, dx, dy, dz, ok, &jt);
            for (int i = 0; i < N; i++) {
                double d[3], J[3][2];
                bool v = wp_proj_to_dir(&p, plane, x0 + i * step, yy, d, J);
                if (v != (ok[i] != 0)) {
                    mismatched++;
                    continue;
                }
                if (v) {
                    double e = fmax(fabs(d[0] - dx[i]), fmax(fabs(d[1] - dy[i]), fabs(d[2] - dz[i])));
                    worst_d = fmax(worst_d, e);
                    for (int r = 0; r < 3; r++)
                        for (int k = 0; k < 2; k++)
                            worst_j = fmax(worst_j, fabs(J[r][k] - Jt[k][r][i]) /
                                                        (1e-3 + fabs(J[r][k])));
                }
            }
        }
    unsigned seed = 7;
    for (int i = 0; i < N; i++) {
        double s = 0.01 + 3 * urand(&seed);
        dx[i] = s * (2 * urand(&seed) - 1);
        dy[i] = s * (2 * urand(&seed) - 1);
        dz[i] = s * (2 * urand(&seed) - 1);
    }
    dx[0] = dz[0] = 0, dy[0] = 1;  /* the poles */
    dx[1] = dz[1] = 0, dy[1] = -2;
    dx[2] = 1, dy[2] = dz[2] = 0;  /* axes, and the seam from both sides */
    dx[3] = -0.0, dy[3] = 0, dz[3] = -1;
    dx[4] = 0.0, dy[4] = 0, dz[4] = -1;
    wp_proj_from_dir_row(&p, N, dx, dy, dz, pl, x, y, ok, &jf);
    for (int i = 0; i < N; i++) {
        const double d[3] = {dx[i], dy[i], dz[i]};
        int q;
        double qx, qy, J[2][3];
        bool v = wp_proj_from_dir(&p, d, &q, &qx, &qy, J);
        if (v != (ok[i] != 0) || (v && q != pl[i])) {
            mismatched++;
            continue;
        }
        if (v) {
            worst_x = fmax(worst_x, fmax(fabs(qx - x[i]), fabs(qy - y[i])));
            for (int r = 0; r < 2; r++)
                for (int k = 0; k < 3; k++)
                    worst_j = fmax(worst_j, fabs(J[r][k] - Jf[r][k][i]) /
                                                (1e-3 + fabs(J[r][k])));
        }
    }
    CHECK(mismatched == 0, "%s: %d row results differ in validity or plane", cls->name,
          mismatched);
    CHECK(worst_d < 1e-12, "%s: to_dir_row off by %.3g", cls->name, worst_d);
    CHECK(worst_x < 1e-9, "%s: from_dir_row off by %.3g px", cls->name, worst_x);
    CHECK(worst_j < 1e-9, "%s: row Jacobians off by %.3g (relative)", cls->name, worst_j);
}

static void fast_atan2(void)
{
    unsigned seed = 3;
    double worst = 0;
    for (int i = 0; i < 2000000; i++) {
        double a = 2 * urand(&seed) - 1, b = 2 * urand(&seed) - 1;
        if (i % 5 == 0)
            a *= 1e-7; /* near the axes */
        if (i % 7 == 0)
            b *= 1e-7;
        worst = fmax(worst, fabs(wp__atan2(a, b) - atan2(a, b)));
    }
    CHECK(worst < 1.5e-9, "fast atan2 off by %.3g rad", worst);
    const double z[][2] = {{0.0, -1}, {-0.0, -1}, {1, 0}, {-1, 0}, {0.0, 0.0},
                           {0.0, 1}, {-0.0, 1}, {1, -1}, {-1, -1}};
    for (size_t i = 0; i < sizeof z / sizeof z[0]; i++) {
        double f = wp__atan2(z[i][0], z[i][1]), l = atan2(z[i][0], z[i][1]);
        CHECK(fabs(f - l) < 1e-9 && signbit(f) == signbit(l),
              "fast atan2(%g, %g) = %.17g, libm %.17g", z[i][0], z[i][1], f, l);
    }
}

/* A layout of pieces (wp_proj_class.pieces): each pixel that the
 * layout's inverse reaches is the own pixel of exactly one piece, where that piece's plane shows its
 * direction and gives it back; the pieces' maps, continued past their
 * edges and at half size (a mip level), have Jacobians that agree with
 * finite differences. */
static void pieces(const wp_proj_class *cls)
{
    wp_proj p, q;
    wp_piece pc[6];
    init(&p, cls);
    cls->pieces(&p, &q, pc);
    int n = q.cls->planes, bad = 0, owned = 0, pixels = 0;
    for (int y = 0; y < p.height; y++)
        for (int x = 0; x < p.width; x++) {
            /* The pixels the layout's inverse reaches (not its margins,
             * which repeat a neighbour's directions). */
            double d[3], lx, ly;
            int lp;
            if (!wp_proj_to_dir(&p, 0, x + 0.5, y + 0.5, d, NULL) ||
                !wp_proj_from_dir(&p, d, &lp, &lx, &ly, NULL) ||
                fabs(lx - x - 0.5) > 1e-7 || fabs(ly - y - 0.5) > 1e-7)
                continue;
            pixels++;
            int owners = 0;
            for (int k = 0; k < n; k++) {
                int i = x - pc[k].dx, j = y - pc[k].dy, k2;
                double e[3], x2, y2;
                if (i < 0 || j < 0 || i >= pc[k].w || j >= pc[k].h)
                    continue;
                if (!wp_proj_to_dir(&q, k, i + 0.5, j + 0.5, e, NULL) ||
                    !wp_proj_from_dir(&q, e, &k2, &x2, &y2, NULL) || k2 != k)
                    continue;
                owners++;
                if (fabs(x2 - i - 0.5) > 1e-7 || fabs(y2 - j - 0.5) > 1e-7 ||
                    fabs(e[0] - d[0]) + fabs(e[1] - d[1]) + fabs(e[2] - d[2]) > 1e-9)
                    bad++;
            }
            owned += owners == 1;
        }
    CHECK(owned == pixels && bad == 0,
          "%s's pieces: %d of %d pixels owned once, %d shown elsewhere", cls->name, owned,
          pixels, bad);
    unsigned seed = 3;
    double worst = 0;
    for (int half = 0; half < 2; half++) {
        wp_proj r = q;
        r.width = half ? (q.width + 1) / 2 : q.width;
        r.height = half ? (q.height + 1) / 2 : q.height;
        for (int t = 0; t < 2000; t++) {
            int k = (int)(urand(&seed) * n);
            double x = (urand(&seed) * 1.2 - 0.1) * r.width;
            double y = (urand(&seed) * 1.2 - 0.1) * r.height, d[3], J[3][2], a[3], b[3];
            const double h = 1e-5;
            if (!wp_proj_to_dir(&r, k, x, y, d, J) ||
                !wp_proj_to_dir(&r, k, x + h, y, a, NULL) ||
                !wp_proj_to_dir(&r, k, x - h, y, b, NULL))
                continue;
            for (int c = 0; c < 3; c++) {
                double fd = (a[c] - b[c]) / (2 * h);
                worst = fmax(worst, fabs(fd - J[c][0]) / (1e-3 + fabs(fd)));
            }
            int k2;
            double x2, y2, K[2][3];
            if (!wp_proj_from_dir(&r, d, &k2, &x2, &y2, K))
                continue;
            double e[3] = {d[0] + h, d[1], d[2]}, f[3] = {d[0] - h, d[1], d[2]}, xe, ye, xf, yf;
            int ke, kf;
            wp_proj_from_dir(&r, e, &ke, &xe, &ye, NULL);
            wp_proj_from_dir(&r, f, &kf, &xf, &yf, NULL);
            if (ke != k2 || kf != k2)
                continue;
            double fx = (xe - xf) / (2 * h), fy = (ye - yf) / (2 * h);
            worst = fmax(worst, fabs(fx - K[0][0]) / (1e-3 + fabs(fx)));
            worst = fmax(worst, fabs(fy - K[1][0]) / (1e-3 + fabs(fy)));
        }
    }
    CHECK(worst < 1e-4, "%s's pieces: Jacobians off by %.3g (relative)", cls->name, worst);
}

int main(void)
{
    fast_atan2();
    for (const wp_proj_class *const *c = wp_proj_all(); *c; c++) {
        round_trip(*c);
        jacobians(*c);
        solid_angle(*c);
        rows(*c);
        if ((*c)->pieces)
            pieces(*c);
        CHECK(wp_proj_find((*c)->name) == *c, "lookup of %s", (*c)->name);
    }
    CHECK(wp_proj_find("nonesuch") == NULL, "unknown projection");
    /* A padded cube: its planes reach past the faces' edges, the same
     * plane of each face continued (so no total of 4π). */
    cube_pad = 0.1;
    round_trip(&wp_proj_cube);
    jacobians(&wp_proj_cube);
    rows(&wp_proj_cube);
    wp_proj pc;
    init(&pc, &wp_proj_cube);
    double d[3];
    wp_proj_to_dir(&pc, WP_FACE_PZ, 0.05 * pc.width, 0.5 * pc.height, d, NULL);
    CHECK(fabs(d[0] / d[2] - 1) < 1e-12, "the rim of a 0.1-padded cube ends at the face's edge");
    wp_proj_to_dir(&pc, WP_FACE_PZ, 0.0, 0.5 * pc.height, d, NULL);
    CHECK(fabs(d[0] / d[2] - 1 / 0.9) < 1e-12, "…and its plane reaches 1/(1 − pad)");
    cube_pad = 0;
    conventions();
    v360_relatives();
    rotations();
    return check_finish("proj");
}
