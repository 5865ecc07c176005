# proj/ — pure geometry: the projection class and one file per projection
# (proj.c holds the table, proj_*.c the projections), the azimuthal disc
# that the angular map, mirror ball and lenses share (azimuthal.c), the
# fisheye lens laws (fisheye.c), the longitude-latitude maps' shared
# geometry (lonlat.c) and perspective faces' (face.c), rotations
# (rotation.c), and the one table of cube layouts with their assembly
# into images (layout.c).
# Public headers: wp_proj.h, wp_layout.h (wp_fisheye.h's lens model).
# May use: core.
libproj_sources += files(
  'proj.c',
  'rotation.c',
  'azimuthal.c',
  'proj_latlong.c',
  'proj_equalarea.c',
  'proj_cube.c',
  'proj_angular.c',
  'proj_mirrorball.c',
  'proj_halfcube.c',
  'fisheye.c',
  'proj_fisheye_equidistant.c',
  'proj_fisheye_equisolid.c',
  'proj_fisheye_orthographic.c',
  'proj_fisheye_stereographic.c',
  'proj_fisheye_polynomial.c',
  'proj_fisheye_opencv.c',
  'proj_fisheye_ocamcalib.c',
  'proj_persp.c',
  'lonlat.c',
  'face.c',
  'pieces.c',
  'proj_eac.c',
  'proj_dfisheye.c',
  'proj_hequirect.c',
  'proj_mercator.c',
  'proj_sinusoidal.c',
  'proj_hammer.c',
  'proj_octahedral.c',
  'proj_sphstereo.c',
  'proj_cylindrical.c',
  'proj_barrel.c',
  'proj_horizon.c',
  'proj_cloudplane.c',
  'proj_meridian.c',
  'proj_pannini.c',
  'proj_cylindricalea.c',
  'proj_tetrahedron.c',
  'proj_tsp.c',
  'proj_barrelsplit.c',
  'proj_perspective.c',
  'proj_fisheye_v360.c',
  'proj_octahedron_v360.c',
  'layout.c',
)
