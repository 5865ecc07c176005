/* proj_dfisheye.c — two circular fisheye images side by side, as consumer
 * 360° cameras (Ricoh Theta, Insta360, ...) and FFmpeg v360's `dfisheye`
 * store them; and the dual paraboloid map (Heidrich & Seidel, "View-
 * independent Environment Maps", 1998), which is the same picture with the
 * paraboloid's law, r = tan(θ/2), over exactly 180° each.
 *
 * As v360 lays them out, the left half holds the lens looking along −Z
 * (its right +X, its up +Y) and the right half the lens looking along +Z
 * (its right −X, up +Y), so the right circle's centre is a panorama's
 * centre: each seen from inside, never mirrored. Each lens is
 * one of the fisheye projections (fisheye.c: centre, radius, field of
 * view, lens law) on its half of the plane, turned from the fisheyes' sky
 * frame (axis +Y) into its own frame and then by its own rotation
 * (yaw, pitch, roll, wp_rotation_from_ypr), so every lens law and its
 * Jacobians come from one place. A direction seen by both lenses (each
 * wider than 180°) goes to the lens it is relatively nearer the axis of,
 * θ/θmax the smaller.
 *
 * Parameters, lens k = 0 (left, −Z) or 1 (right, +Z) at 7k: centre
 * x, y in pixels of its half (radius ≤ 0: centred in the half), radius,
 * field of view in degrees (≤ 0: 190 for the dual fisheye, 180 for the
 * paraboloids), yaw, pitch, roll; param[14] the lens law (0 equidistant,
 * 1 equisolid, 2 stereographic, 3 orthographic; the paraboloids:
 * stereographic); param[15] (WP__DFISHEYE_ONLY) 1 or 2 keeps one lens,
 * the left or the right, as the projection (the other half and what only
 * it sees have no direction or position), which is how an input's two
 * lenses are rendered apart and blended (envmap/blend.c).
 */
#include "proj/dfisheye.h"
#include "proj/fisheye.h"
#include "wp_proj.h"

#include <math.h>
#include <string.h>

enum { LENS_PARAMS = 7, LAW = 14 };

typedef struct kind {
    double fov;  /* default field of view, degrees */
    int law;     /* default lens law */
} kind;

static const kind dual_fisheye = {190, 0}, dual_paraboloid = {180, 2};

static const wp_proj_class *const laws[] = {&wp_proj_equidistant, &wp_proj_equisolid,
                                            &wp_proj_stereographic, &wp_proj_orthographic};

static void default_size(int size, int *w, int *h)
{
    *w = 2 * size;
    *h = size;
}

/* Lens k as a fisheye projection of its half, and the rotation M from
 * the fisheyes' sky frame into the world: M = R(yaw, pitch, roll) · Q,
 * with Q taking the sky axis +Y to the lens's axis, the sky image's right
 * (+X) to the lens's right and its up (+Z) to +Y. */
static void lens(const wp_proj *p, int k, wp_proj *q, double M[3][3])
{
    const kind *kd = p->cls->law;
    const double *a = p->param + LENS_PARAMS * k;
    int law = p->param[LAW] > 0 ? (int)p->param[LAW] : kd->law;
    memset(q, 0, sizeof *q);
    q->cls = laws[law >= 0 && law < 4 ? law : 0];
    q->width = p->width / 2;
    q->height = p->height;
    q->param[WP_FISHEYE_CX] = a[0];
    q->param[WP_FISHEYE_CY] = a[1];
    q->param[WP_FISHEYE_RADIUS] = a[2];
    q->param[WP_FISHEYE_FOV] = a[3] > 0 ? a[3] : kd->fov;
    /* Q's columns: the images of the sky frame's x, y, z. */
    const double s = k == 0 ? -1 : 1;
    const double Q[3][3] = {{-s, 0, 0}, {0, 0, 1}, {0, s, 0}};
    double R[3][3];
    wp_rotation_from_ypr(R, a[4], a[5], a[6]);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            M[i][j] = R[i][0] * Q[0][j] + R[i][1] * Q[1][j] + R[i][2] * Q[2][j];
}

static bool to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                   double J[3][2])
{
    (void)plane;
    int half = p->width / 2, k = x >= half ? 1 : 0, only = (int)p->param[WP__DFISHEYE_ONLY];
    if (only && k != only - 1)
        return false;
    wp_proj q;
    double M[3][3], e[3], K[3][2];
    lens(p, k, &q, M);
    if (!q.cls->to_dir(&q, 0, x - k * half, y, e, J ? K : NULL))
        return false;
    for (int i = 0; i < 3; i++) {
        d[i] = M[i][0] * e[0] + M[i][1] * e[1] + M[i][2] * e[2];
        for (int c = 0; J && c < 2; c++)
            J[i][c] = M[i][0] * K[0][c] + M[i][1] * K[1][c] + M[i][2] * K[2][c];
    }
    return true;
}

/* The angle of d from lens k's axis, as a fraction of its half field. */
static double reach(const wp_proj *q, double M[3][3], const double d[3])
{
    double c = (M[0][1] * d[0] + M[1][1] * d[1] + M[2][1] * d[2]) /
               sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    return acos(fmax(-1, fmin(1, c))) / (q->param[WP_FISHEYE_FOV] * M_PI / 360);
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                     double *y, double J[2][3])
{
    wp_proj q[2];
    double M[2][3][3];
    lens(p, 0, &q[0], M[0]);
    lens(p, 1, &q[1], M[1]);
    int only = (int)p->param[WP__DFISHEYE_ONLY];
    int k = only ? only - 1 : reach(&q[1], M[1], d) < reach(&q[0], M[0], d) ? 1 : 0;
    double e[3], K[2][3];
    for (int i = 0; i < 3; i++) /* Mᵀ·d */
        e[i] = M[k][0][i] * d[0] + M[k][1][i] * d[1] + M[k][2][i] * d[2];
    if (!q[k].cls->from_dir(&q[k], e, plane, x, y, J ? K : NULL))
        return false;
    *plane = 0;
    *x += k * (p->width / 2);
    for (int a = 0; J && a < 2; a++) /* ∂x/∂d = K · Mᵀ */
        for (int i = 0; i < 3; i++)
            J[a][i] = K[a][0] * M[k][i][0] + K[a][1] * M[k][i][1] + K[a][2] * M[k][i][2];
    return true;
}

double wp__dfisheye_reach(const wp_proj *p, double x, double y, double *half_field)
{
    int k = x >= p->width / 2 ? 1 : 0;
    wp_proj q;
    double M[3][3], d[3];
    lens(p, k, &q, M);
    *half_field = q.param[WP_FISHEYE_FOV] * M_PI / 360;
    if (!to_dir(p, 0, x, y, d, NULL))
        return -1;
    return reach(&q, M, d) * *half_field;
}

const wp_proj_class wp_proj_dfisheye = {
    .name = "dfisheye",
    .description = "dual fisheye: two lenses side by side, front (+Z) on the right, 190° each",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
    .law = &dual_fisheye,
};

const wp_proj_class wp_proj_dualparaboloid = {
    .name = "dualparaboloid",
    .description = "Heidrich–Seidel dual paraboloid map: front and back side by side",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
    .law = &dual_paraboloid,
};
