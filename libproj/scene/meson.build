# scene/ — the built-in environments, analytic functions of direction
# (orientation grid, sky with sun, gradient, directions, detail) that
# envgen renders and the tests and benchmarks use as ground truth
# (scene.c).
# Public headers: wp_scene.h.
# May use: core.
libproj_sources += files(
  'scene.c',
)
