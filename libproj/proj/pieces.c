/* pieces.c — a one-plane layout's pieces as planes (pieces.h): the
 * position scaling between a plane of any size and the layout, and the
 * layout's piece maps and inverse behind it.
 */
#include "proj/pieces.h"

static wp_proj layout_of(const wp_proj *q)
{
    const wp__piecewise *pw = q->cls->law;
    return (wp_proj){.cls = pw->layout, .width = (int)q->param[0],
                     .height = (int)q->param[1]};
}

void wp__pieces_make(const wp_proj_class *cls, const wp_proj *p, const wp_piece pc[],
                     wp_proj *q)
{
    int n = cls->planes, w = 0, h = 0;
    for (int k = 0; k < n; k++) {
        w = pc[k].w > w ? pc[k].w : w;
        h = pc[k].h > h ? pc[k].h : h;
    }
    *q = (wp_proj){.cls = cls, .width = w, .height = h};
    q->param[0] = p->width;
    q->param[1] = p->height;
    q->param[2] = w;
    q->param[3] = h;
    for (int k = 0; k < n; k++) {
        q->param[4 + k] = pc[k].dx;
        q->param[10 + k] = pc[k].dy;
    }
}

bool wp__pieces_to_dir(const wp_proj *q, int plane, double x, double y, double d[3],
                       double J[3][2])
{
    const wp__piecewise *pw = q->cls->law;
    wp_proj L = layout_of(q);
    double kx = q->param[2] / q->width, ky = q->param[3] / q->height;
    if (!pw->dir(&L, plane, x * kx + q->param[4 + plane], y * ky + q->param[10 + plane],
                 d, J))
        return false;
    for (int i = 0; J && i < 3; i++) {
        J[i][0] *= kx;
        J[i][1] *= ky;
    }
    return true;
}

bool wp__pieces_from_dir(const wp_proj *q, const double d[3], int *plane, double *x,
                         double *y, double J[2][3])
{
    const wp__piecewise *pw = q->cls->law;
    wp_proj L = layout_of(q);
    double X, Y;
    int pl;
    if (!L.cls->from_dir(&L, d, &pl, &X, &Y, J))
        return false;
    int k = pw->piece_of(&L, X, Y);
    double kx = q->width / q->param[2], ky = q->height / q->param[3];
    *plane = k;
    *x = (X - q->param[4 + k]) * kx;
    *y = (Y - q->param[10 + k]) * ky;
    for (int i = 0; J && i < 3; i++) {
        J[0][i] *= kx;
        J[1][i] *= ky;
    }
    return true;
}
