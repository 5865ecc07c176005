/* wp_proj.h — world projections: pixel position ↔ direction.
 *
 * Directions are right-handed with +Y up, as OpenEXR's ImfEnvmap.h defines
 * them: latitude-longitude x runs from longitude +π (left edge) to −π
 * (right edge), y from latitude +π/2 (top) to −π/2 (bottom); longitude 0 is
 * +Z and longitude +π/2 is +X:
 *
 *     direction = (sin lon · cos lat, sin lat, cos lon · cos lat)
 *
 * Positions are continuous pixel coordinates with the area convention:
 * pixel i of a row covers [i, i+1) and its centre is i + ½ (OpenEXR's helper
 * functions instead put the first and last pixel centres on the extremes).
 *
 * A projection maps one or more planes (a cube has six, one per face, in
 * the order +X −X +Y −Y +Z −Z) to directions. Each projection is one file
 * (proj_*.c) that fills one wp_proj_class; nothing else in the library
 * knows which projection it is working with. Both mappings may also return
 * their Jacobians, which the filters use for footprints:
 *
 *   to_dir:   J[3][2] = ∂dir/∂x, ∂dir/∂y of the unit direction (columns)
 *   from_dir: J[2][3] = ∂(x, y)/∂dir, for a direction of any length (the
 *             mapping is homogeneous of degree 0, so J·dir = 0)
 *
 * Positions outside a plane's rectangle are legal arguments: to_dir extends
 * the projection as far as it is defined (a cube face extends its plane, a
 * latitude-longitude map continues over the poles and around the seam),
 * which is how borders are filled from neighbouring pixels.
 *
 * Cube faces are oriented as ImfEnvmap.h draws them, each an upright view
 * from inside the cube: with u, v ∈ [−1, 1] running left→right and
 * top→bottom across the face, direction = F + u·U + v·V for
 *
 *     face   F     U (right)  V (down)
 *     +X    +X     +Z         −Y
 *     −X    −X     −Z         −Y
 *     +Y    +Y     +X         −Z      (front, +Z, at the top)
 *     −Y    −Y     +X         +Z      (back, −Z, at the top)
 *     +Z    +Z     −X         −Y
 *     −Z    −Z     +X         −Y
 */
#ifndef WP_PROJ_H
#define WP_PROJ_H

#include <stdbool.h>

#include "wp_error.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { WP_FACE_PX, WP_FACE_NX, WP_FACE_PY, WP_FACE_NY, WP_FACE_PZ, WP_FACE_NZ };

#define WP_PROJ_MAX_PARAMS 16

typedef struct wp_proj wp_proj;

/* How a plane's borders are filled for filtering. */
typedef enum wp_border {
    WP_BORDER_GEOMETRIC, /* from the direction beyond the edge (equal-area, half cube) */
    WP_BORDER_CLAMP,     /* repeat the edge pixel (maps with an outer rim) */
    /* Geometric, and known to be texel copies: the rows continue across
     * the ±180° seam and, half a turn round, over the poles (latlong). */
    WP_BORDER_WRAP_POLES,
    /* Geometric, and the planes are a cube's faces seen from its centre:
     * a row beyond a face's edge is a straight line on the next face,
     * found from a few directions (cube). */
    WP_BORDER_CUBE_FACES
} wp_border;

/* A row of Jacobians as six arrays, one per entry, so that the row loops
 * that fill and read them vectorise: v[a][c][i] is element i's entry for
 * the plane's coordinate a (0: x, 1: y) and the direction's component c
 * (0: x, 1: y, 2: z), that is J[c][a] of to_dir's ∂dir/∂(x, y) and J[a][c]
 * of from_dir's ∂(x, y)/∂dir. */
typedef struct wp_jac_row {
    double *v[2][3];
} wp_jac_row;

/* A piece of a one-plane layout made of several maps side by side
 * (wp_proj_class.pieces): its plane's pixel (x, y) is the layout's pixel
 * (x + dx, y + dy), and the plane's pixels [0, w) × [0, h) are the
 * piece's own, or with `shaped` (a trapezoid in its bounding box) those
 * of them that the pieces' from_dir gives back to the piece; the rest of
 * the plane and its border show the piece's map continued past its
 * edges. */
typedef struct wp_piece {
    int dx, dy, w, h;
    bool shaped;
} wp_piece;

typedef struct wp_proj_class {
    const char *name;        /* "latlong", "cube", ... (as on command lines) */
    const char *description; /* one line for --help */
    int planes;              /* 1, or 6 for the cube */
    wp_border border;
    /* Total solid angle of the valid pixels with default parameters, in
     * steradians; 0 means the whole sphere (4π). A projection that covers
     * less (the half cube: 2π; a 180° fisheye: 2π) has regions without a
     * direction, and inputs in it get an alpha channel saying where
     * (wp_envmap_source). */
    double solid_angle;
    /* Natural size of a plane for an output size request: fills *w, *h from
     * a single "size" (the height of a latlong, the face of a cube, ...). */
    void (*default_size)(int size, int *w, int *h);
    bool (*to_dir)(const wp_proj *p, int plane, double x, double y,
                   double dir[3], double J[3][2]);
    bool (*from_dir)(const wp_proj *p, const double dir[3], int *plane,
                     double *x, double *y, double J[2][3]);
    /* Optional batch forms, for the engine's inner loop (NULL: the scalar
     * ones, called per element): to_dir_row maps positions (x0 + i·step,
     * y) of plane for i < n, from_dir_row n directions, writing valid[i] =
     * whether element i has a result, and each one's Jacobian into J's
     * arrays when J is not NULL (wp_jac_row). They agree with to_dir and
     * from_dir to rounding. Arrays may not overlap. */
    void (*to_dir_row)(const wp_proj *p, int plane, double x0, double step,
                       double y, int n, double *dx, double *dy, double *dz,
                       unsigned char *valid, const struct wp_jac_row *J);
    void (*from_dir_row)(const wp_proj *p, int n, const double *dx,
                         const double *dy, const double *dz, int *plane,
                         double *x, double *y, unsigned char *valid,
                         const struct wp_jac_row *J);
    /* Private data of a family of projections that share to_dir and
     * from_dir (a fisheye lens's radial law); NULL for the others. */
    const void *law;
    /* A one-plane layout of several maps side by side (EAC's six faces,
     * the barrels' strips and caps; NULL for the others): fills *q, a
     * projection with one plane per piece, all of one size, each plane
     * its piece's map continued past the piece's edges, and where each
     * piece's pixels lie in p's plane. A source samples the layout
     * through q (wp_source_create), so that no filter or mip level reads
     * across a seam between pieces. */
    void (*pieces)(const wp_proj *p, wp_proj *q, wp_piece piece[6]);
} wp_proj_class;

/* A projection bound to a plane size and its parameters. Plain data: copy
 * it freely. */
struct wp_proj {
    const wp_proj_class *cls;
    int width, height;                /* of one plane, in pixels */
    double param[WP_PROJ_MAX_PARAMS]; /* projection-specific; see each file */
};

/* The projection classes, and lookup by name (NULL if unknown). */
extern const wp_proj_class wp_proj_latlong;   /* proj_latlong.c */
extern const wp_proj_class wp_proj_equalarea; /* proj_equalarea.c: Hall's */
extern const wp_proj_class wp_proj_cube;      /* proj_cube.c */
extern const wp_proj_class wp_proj_angular;   /* proj_angular.c: Debevec's light probe */
extern const wp_proj_class wp_proj_mirrorball;/* proj_mirrorball.c */
extern const wp_proj_class wp_proj_halfcube;  /* proj_halfcube.c: sky models */
/* Fisheye lenses (wp_fisheye.h has their parameters). */
extern const wp_proj_class wp_proj_equidistant;   /* proj_fisheye_equidistant.c */
extern const wp_proj_class wp_proj_equisolid;     /* proj_fisheye_equisolid.c */
extern const wp_proj_class wp_proj_orthographic;  /* proj_fisheye_orthographic.c */
extern const wp_proj_class wp_proj_stereographic; /* proj_fisheye_stereographic.c */
extern const wp_proj_class wp_proj_polynomial;    /* proj_fisheye_polynomial.c */
extern const wp_proj_class wp_proj_opencv_fisheye; /* proj_fisheye_opencv.c */
extern const wp_proj_class wp_proj_ocamcalib;     /* proj_fisheye_ocamcalib.c */
/* The pinhole perspective camera (backgrounds): param[0] horizontal field
 * of view in degrees (≤ 0: from param[1], else 90), param[1] vertical. */
extern const wp_proj_class wp_proj_persp;         /* proj_persp.c */
/* 360° camera and video formats, and other world maps (FFmpeg v360's
 * where it has them; each file says its layout and parameters). */
extern const wp_proj_class wp_proj_eac;            /* proj_eac.c: equi-angular cubemap */
extern const wp_proj_class wp_proj_dfisheye;       /* proj_dfisheye.c: dual fisheye */
extern const wp_proj_class wp_proj_dualparaboloid; /* proj_dfisheye.c: Heidrich–Seidel */
extern const wp_proj_class wp_proj_hequirect;      /* proj_hequirect.c: VR180 */
extern const wp_proj_class wp_proj_mercator;       /* proj_mercator.c */
extern const wp_proj_class wp_proj_sinusoidal;     /* proj_sinusoidal.c */
extern const wp_proj_class wp_proj_hammer;         /* proj_hammer.c */
extern const wp_proj_class wp_proj_octahedral;     /* proj_octahedral.c */
extern const wp_proj_class wp_proj_sphstereo;      /* proj_sphstereo.c: v360's sg */
extern const wp_proj_class wp_proj_cylindrical;    /* proj_cylindrical.c */
extern const wp_proj_class wp_proj_barrel;         /* proj_barrel.c: Facebook's */
/* Sky cameras' outputs (each file says its parameters). */
extern const wp_proj_class wp_proj_horizon;    /* proj_horizon.c: a band of altitudes */
extern const wp_proj_class wp_proj_cloudplane; /* proj_cloudplane.c: metres on a cloud layer */
extern const wp_proj_class wp_proj_meridian;   /* proj_meridian.c: a keogram's column */
extern const wp_proj_class wp_proj_pannini;        /* proj_pannini.c */
extern const wp_proj_class wp_proj_cylindricalea;  /* proj_cylindricalea.c */
extern const wp_proj_class wp_proj_tetrahedron;    /* proj_tetrahedron.c */
extern const wp_proj_class wp_proj_tsp;            /* proj_tsp.c: truncated square pyramid */
extern const wp_proj_class wp_proj_barrelsplit;    /* proj_barrelsplit.c: Facebook's */
extern const wp_proj_class wp_proj_perspective;    /* proj_perspective.c: v360's, not flat */
/* v360's fisheye framings: looking at the front, the field filling the
 * frame (proj_fisheye_v360.c; param[0], param[1]: h_fov, v_fov). */
extern const wp_proj_class wp_proj_fisheye_v360;
extern const wp_proj_class wp_proj_equisolid_v360;
extern const wp_proj_class wp_proj_orthographic_v360;
/* v360's octahedron: the octahedral map, front at the centre. */
extern const wp_proj_class wp_proj_octahedron_v360; /* proj_octahedron_v360.c */

const wp_proj_class *wp_proj_find(const char *name);
/* NULL-terminated list of every class, for help texts and tests. */
const wp_proj_class *const *wp_proj_all(void);

/* Initialises p as cls with a plane of width × height and default
 * parameters. */
wp_status wp_proj_init(wp_proj *p, const wp_proj_class *cls, int width,
                       int height, wp_error *err);

/* Convenience wrappers. */
static inline bool wp_proj_to_dir(const wp_proj *p, int plane, double x,
                                  double y, double dir[3], double J[3][2])
{
    return p->cls->to_dir(p, plane, x, y, dir, J);
}
static inline bool wp_proj_from_dir(const wp_proj *p, const double dir[3],
                                    int *plane, double *x, double *y,
                                    double J[2][3])
{
    return p->cls->from_dir(p, dir, plane, x, y, J);
}

/* The batch forms above, falling back on the scalar ones (proj.c). */
void wp_proj_to_dir_row(const wp_proj *p, int plane, double x0, double step,
                        double y, int n, double *dx, double *dy, double *dz,
                        unsigned char *valid, const wp_jac_row *J);
void wp_proj_from_dir_row(const wp_proj *p, int n, const double *dx,
                          const double *dy, const double *dz, int *plane,
                          double *x, double *y, unsigned char *valid,
                          const wp_jac_row *J);

/* Rotations. wp_rotation_from_ypr fills R from yaw, pitch, roll in degrees:
 * the orientation of the output's view within the input's world. Yaw > 0
 * turns the view to the right (toward −X from +Z), pitch > 0 looks up, roll
 * > 0 tilts the view's up direction to the right. An output direction d
 * samples the input at R·d, with R = Ry(−yaw)·Rx(−pitch)·Rz(roll). */
void wp_rotation_from_ypr(double R[3][3], double yaw, double pitch, double roll);
/* The inverse: yaw, pitch and roll (degrees; yaw in (−180, 180], pitch in
 * [−90, 90], roll in (−180, 180]) of a proper rotation R; at pitch ±90°
 * the roll is taken as 0 and the yaw holds the turn. */
void wp_rotation_to_ypr(const double R[3][3], double ypr[3]);
void wp_rotation_identity(double R[3][3]);
bool wp_rotation_is_identity(const double R[3][3]);

#ifdef __cplusplus
}
#endif
#endif
