# envmap/ — environment files and what they hold: which projection and
# layout an image is, its split into faces and the source made from it,
# the default output size, rendering straight into a layout's image, and
# the metadata that tags an output (envmap.c); the names users give
# projections (v360's included) and stereo pairs (names.c); a dual
# fisheye rendered with its lenses blended (blend.c).
# Public headers: wp_envmap.h.
# May use: camera, sampling, proj, core.
libproj_sources += files(
  'envmap.c',
  'identify.c',
  'names.c',
  'blend.c',
)
