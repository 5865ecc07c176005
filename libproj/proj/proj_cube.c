/* proj_cube.c — the cube: six 90° perspective faces (OpenEXR's ENVMAP_CUBE).
 *
 * A direction projects onto the face of its largest component with one
 * division, no trigonometry: u = d·U / d·F, v = d·V / d·F, and the face's
 * pixel position is ((u + 1)·N/2, (v + 1)·N/2). Faces are oriented as
 * ImfEnvmap.h draws them (table in wp_proj.h). A position beyond a face's
 * edge extends the face's plane, which is how borders are copied from the
 * neighbouring faces.
 *
 * A padded cube (FFmpeg v360's in_pad / out_pad, param[0] = pad, a
 * fraction of the face) draws the face's 90° into the central (1 − pad)
 * of each plane, and the plane's outer rim continues the face's own plane:
 * plane position (u·(1 − pad) + 1)·N/2 shows F + u·U + v·V, u beyond ±1 in
 * the rim. With pad 0 this is the plain cube.
 *
 * The row forms are the implementation (the scalar forms are rows of one):
 * a row of directions is worked in its face's own axes, each written to
 * the component it lies along; a row of positions picks each direction's
 * face by comparisons instead of branches. Both vectorise, Jacobians
 * included (one array per entry, wp_jac_row).
 */
#include "core/fastmath.h"
#include "wp_proj.h"

#include <math.h>
#include <string.h>

/* F, U (right), V (down) of each face, in face order +X −X +Y −Y +Z −Z. */
static const double basis[6][3][3] = {
    {{1, 0, 0}, {0, 0, 1}, {0, -1, 0}},
    {{-1, 0, 0}, {0, 0, -1}, {0, -1, 0}},
    {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},
    {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
    {{0, 0, 1}, {-1, 0, 0}, {0, -1, 0}},
    {{0, 0, -1}, {1, 0, 0}, {0, -1, 0}},
};

static void default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

/* A row of directions, and with jac their Jacobians, in the face's own
 * axes F, U, V, where q = (1, u, v): d = q/|q| and ∂d/∂x = (U − d·(d·U))·
 * su/|q| with d·U = u/|q| (the same for y and V). Each axis is ± one of
 * x, y, z, so the row's results go to the arrays of those components with
 * those signs: no products by the basis's zeros, and a loop that
 * vectorises. */
static inline void face_row(double su, double sv, double v, double u0, double x0, double step,
                            int n, const double sg[3], double *restrict dF,
                            double *restrict dU, double *restrict dV, bool jac,
                            double *restrict xF, double *restrict xU,
                            double *restrict xV, double *restrict yF,
                            double *restrict yU, double *restrict yV)
{
    const double sF = sg[0], sU = sg[1], sV = sg[2], vV = v * sV, vv = 1.0 + v * v;
    /* With jac, u first in a loop of its own: converting i to a double in
     * the main loop halves its vectors' length, and spills registers */
    for (int i = 0; jac && i < n; i++)
        dU[i] = (x0 + i * step) * su - u0;
    for (int i = 0; i < n; i++) {
        double u = jac ? dU[i] : (x0 + i * step) * su - u0;
        double inv = 1.0 / sqrt(vv + u * u);
        dF[i] = sF * inv;
        dU[i] = sU * u * inv;
        dV[i] = vV * inv;
        if (!jac)
            continue;
        double ui = u * inv, vi = v * inv;
        double ax = inv * su, ex = ui * ax, ay = inv * sv, ey = vi * ay;
        xF[i] = -sF * inv * ex;
        xU[i] = sU * (ax - ui * ex);
        xV[i] = -sV * vi * ex;
        yF[i] = -sF * inv * ey;
        yU[i] = -sU * ui * ey;
        yV[i] = sV * (ay - vi * ey);
    }
}

/* The row of to_dir_row, but for validity (always). Inlined by force:
 * out of line it would miss to_dir_row's AVX2 clone. */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline void dirs(const wp_proj *p, int plane, double x0, double step, double y,
                        int n, double *dx, double *dy, double *dz, const wp_jac_row *J)
{
    /* u0 = 1/c: the face's u at the plane's left edge */
    double c = 1.0 - p->param[0], u0 = 1.0 / c;
    double su = 2.0 / (p->width * c), sv = 2.0 / (p->height * c), v = y * sv - u0;
    /* F, U, V: the component each is along, and its sign */
    int ax[3];
    double sg[3];
    for (int k = 0; k < 3; k++) {
        const double *e = basis[plane][k];
        ax[k] = e[0] != 0 ? 0 : (e[1] != 0 ? 1 : 2);
        sg[k] = e[ax[k]];
    }
    double *d[3] = {dx, dy, dz};
    if (J)
        face_row(su, sv, v, u0, x0, step, n, sg, d[ax[0]], d[ax[1]], d[ax[2]], true,
                 J->v[0][ax[0]], J->v[0][ax[1]], J->v[0][ax[2]], J->v[1][ax[0]],
                 J->v[1][ax[1]], J->v[1][ax[2]]);
    else
        face_row(su, sv, v, u0, x0, step, n, sg, d[ax[0]], d[ax[1]], d[ax[2]], false,
                 NULL, NULL, NULL, NULL, NULL, NULL);
}

WP__ROW_CLONES static void to_dir_row(const wp_proj *p, int plane, double x0, double step,
                       double y, int n, double *dx, double *dy, double *dz,
                       unsigned char *valid, const wp_jac_row *J)
{
    dirs(p, plane, x0, step, y, n, dx, dy, dz, J);
    memset(valid, 1, (size_t)(n > 0 ? n : 0)); /* apart: see positions_row */
}

/* The scalar forms are the rows' of one element. */
static bool to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                   double J[3][2])
{
    wp_jac_row jr = {{{NULL}}};
    if (J)
        jr = (wp_jac_row){{{&J[0][0], &J[1][0], &J[2][0]}, {&J[0][1], &J[1][1], &J[2][1]}}};
    dirs(p, plane, x, 0, y, 1, &d[0], &d[1], &d[2], J ? &jr : NULL);
    return true;
}

/* The face of direction d as face_of picks it (fx, fy: its axis is x, y;
 * else z) and d's component m on that axis. Selects of two values at a
 * time: longer chains are not if-converted. */
static inline void major(double d0, double d1, double d2, bool *fx, bool *fy, double *m)
{
    double a0 = fabs(d0), a1 = fabs(d1), a2 = fabs(d2);
    *fx = (a0 >= a1) & (a0 >= a2);
    *fy = !*fx & (a1 >= a2);
    double t = *fy ? d1 : d2;
    *m = *fx ? d0 : t;
}

static inline int face_of(const double d[3])
{
    bool fx, fy;
    double m;
    major(d[0], d[1], d[2], &fx, &fy, &m);
    int f = fy ? 2 : 4;
    f = fx ? 0 : f;
    return f + (m >= 0 ? 0 : 1);
}

int wp__cube_face_of(const double d[3]) { return face_of(d); }

/* A row of positions and with jac their Jacobians: from_dir without
 * branches, so that it vectorises. The face's F, U and V are ± unit axes,
 * picked by comparisons instead of read from the table, and enter the same
 * arithmetic as there (d·F is ±d's major component, exactly). */
static inline void positions_row(double hx, double hy, double c, int n,
                                 const double *restrict dx, const double *restrict dy,
                                 const double *restrict dz, int *restrict plane,
                                 double *restrict x, double *restrict y,
                                 unsigned char *restrict valid, bool jac,
                                 double *restrict jx0, double *restrict jx1,
                                 double *restrict jx2, double *restrict jy0,
                                 double *restrict jy1, double *restrict jy2)
{
    /* Validity, the planes and the arithmetic in loops of their own, so
     * that none mixes widths: one that stores bytes runs 32 elements a
     * vector, more doubles than there are registers. */
    for (int i = 0; i < n; i++)
        valid[i] = (dx[i] != 0) | (dy[i] != 0) | (dz[i] != 0); /* ma > 0 */
    for (int i = 0; i < n; i++)
        plane[i] = face_of((const double[3]){dx[i], dy[i], dz[i]});
    for (int i = 0; i < n; i++) {
        double d0 = dx[i], d1 = dy[i], d2 = dz[i], m;
        bool fx, fy;
        major(d0, d1, d2, &fx, &fy, &m);
        double s = m >= 0 ? 1.0 : -1.0;
        double ma = fabs(m);
        double inv = ma > 0 ? 1.0 / ma : 0; /* 0 only for the zero vector */
        /* d·U and d·V of the faces' table in wp_proj.h */
        double nu = fy ? d0 : -(s * d0);
        nu = fx ? s * d2 : nu;
        double nv = fy ? -(s * d2) : -d1;
        double u = nu * inv, v = nv * inv;
        x[i] = (u * c + 1.0) * hx;
        y[i] = (v * c + 1.0) * hy;
        if (!jac)
            continue;
        /* hx/ma·(U − u·F) and hy/ma·(V − v·F), with F, U and V from the
         * face's one-hot axis weights: arithmetic, as selects that store
         * become branches */
        double ex = fx ? 1.0 : 0.0, ey = fy ? 1.0 : 0.0, ez = 1.0 - ex - ey;
        double cx = hx * c * inv, cy = hy * c * inv, px = -(cx * u * s), py = -(cy * v * s);
        jx0[i] = cx * (ey - s * ez) + px * ex;
        jx1[i] = px * ey;
        jx2[i] = cx * s * ex + px * ez;
        jy0[i] = py * ex;
        jy1[i] = py * ey - cy * (ex + ez);
        jy2[i] = py * ez - cy * s * ey;
    }
}

WP__ROW_CLONES static void from_dir_row(const wp_proj *p, int n, const double *dx,
                         const double *dy, const double *dz, int *plane,
                         double *x, double *y, unsigned char *valid,
                         const wp_jac_row *J)
{
    double hx = 0.5 * p->width, hy = 0.5 * p->height, c = 1.0 - p->param[0];
    if (J)
        positions_row(hx, hy, c, n, dx, dy, dz, plane, x, y, valid, true, J->v[0][0],
                      J->v[0][1], J->v[0][2], J->v[1][0], J->v[1][1], J->v[1][2]);
    else
        positions_row(hx, hy, c, n, dx, dy, dz, plane, x, y, valid, false, NULL, NULL,
                      NULL, NULL, NULL, NULL);
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                     double *y, double J[2][3])
{
    double hx = 0.5 * p->width, hy = 0.5 * p->height, c = 1.0 - p->param[0];
    unsigned char ok;
    if (J)
        positions_row(hx, hy, c, 1, &d[0], &d[1], &d[2], plane, x, y, &ok, true, &J[0][0],
                      &J[0][1], &J[0][2], &J[1][0], &J[1][1], &J[1][2]);
    else
        positions_row(hx, hy, c, 1, &d[0], &d[1], &d[2], plane, x, y, &ok, false, NULL,
                      NULL, NULL, NULL, NULL, NULL);
    return ok;
}

const wp_proj_class wp_proj_cube = {
    .name = "cube",
    .description = "cube map: six 90-degree faces (layout chosen with --layout)",
    .planes = 6,
    .border = WP_BORDER_CUBE_FACES,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
    .to_dir_row = to_dir_row,
    .from_dir_row = from_dir_row,
};
