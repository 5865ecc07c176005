/* proj.c — the table of projections, lookup by name, initialisation.
 *
 * Adding a projection means one proj_*.c file and one row here.
 */
#include "wp_proj.h"

#include <string.h>

static const wp_proj_class *const all[] = {
    &wp_proj_latlong, &wp_proj_equalarea, &wp_proj_cube,
    &wp_proj_angular, &wp_proj_mirrorball,
    &wp_proj_halfcube,
    &wp_proj_equidistant, &wp_proj_equisolid, &wp_proj_orthographic,
    &wp_proj_stereographic, &wp_proj_polynomial,
    &wp_proj_opencv_fisheye, &wp_proj_ocamcalib,
    &wp_proj_persp,
    &wp_proj_eac, &wp_proj_dfisheye, &wp_proj_hequirect, &wp_proj_dualparaboloid,
    &wp_proj_mercator, &wp_proj_sinusoidal, &wp_proj_hammer,
    &wp_proj_octahedral, &wp_proj_sphstereo, &wp_proj_cylindrical, &wp_proj_barrel,
    &wp_proj_horizon, &wp_proj_cloudplane, &wp_proj_meridian,
    &wp_proj_pannini, &wp_proj_cylindricalea, &wp_proj_tetrahedron, &wp_proj_tsp,
    &wp_proj_barrelsplit, &wp_proj_perspective,
    &wp_proj_fisheye_v360, &wp_proj_equisolid_v360, &wp_proj_orthographic_v360,
    &wp_proj_octahedron_v360,
    NULL,
};

const wp_proj_class *const *wp_proj_all(void) { return all; }

const wp_proj_class *wp_proj_find(const char *name)
{
    for (int i = 0; all[i]; i++)
        if (strcmp(all[i]->name, name) == 0)
            return all[i];
    return NULL;
}

wp_status wp_proj_init(wp_proj *p, const wp_proj_class *cls, int width,
                       int height, wp_error *err)
{
    memset(p, 0, sizeof *p);
    if (width <= 0 || height <= 0)
        return wp_error_set(err, WP_ERR_DATA, "%s plane size %d×%d is empty",
                            cls->name, width, height);
    p->cls = cls;
    p->width = width;
    p->height = height;
    return WP_OK;
}

void wp_proj_to_dir_row(const wp_proj *p, int plane, double x0, double step,
                        double y, int n, double *dx, double *dy, double *dz,
                        unsigned char *valid, const wp_jac_row *J)
{
    if (p->cls->to_dir_row) {
        p->cls->to_dir_row(p, plane, x0, step, y, n, dx, dy, dz, valid, J);
        return;
    }
    for (int i = 0; i < n; i++) {
        double d[3] = {0, 0, 0}, K[3][2] = {{0}};
        valid[i] = p->cls->to_dir(p, plane, x0 + i * step, y, d, J ? K : NULL);
        dx[i] = d[0];
        dy[i] = d[1];
        dz[i] = d[2];
        for (int a = 0; J && a < 2; a++)
            for (int c = 0; c < 3; c++)
                J->v[a][c][i] = K[c][a];
    }
}

void wp_proj_from_dir_row(const wp_proj *p, int n, const double *dx,
                          const double *dy, const double *dz, int *plane,
                          double *x, double *y, unsigned char *valid,
                          const wp_jac_row *J)
{
    if (p->cls->from_dir_row) {
        p->cls->from_dir_row(p, n, dx, dy, dz, plane, x, y, valid, J);
        return;
    }
    for (int i = 0; i < n; i++) {
        const double d[3] = {dx[i], dy[i], dz[i]};
        double K[2][3] = {{0}};
        plane[i] = 0;
        x[i] = y[i] = 0;
        valid[i] = p->cls->from_dir(p, d, &plane[i], &x[i], &y[i], J ? K : NULL);
        for (int a = 0; J && a < 2; a++)
            for (int c = 0; c < 3; c++)
                J->v[a][c][i] = K[a][c];
    }
}
