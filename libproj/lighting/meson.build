# lighting/ — illumination from an environment: texel lists, the exact
# cosine convolution and glossy lobes (convolve.c), spherical harmonics
# (sh.c), prefiltered cube pyramids (prefilter.c), Greene's shaded
# spheres (shade.c) and the split-sum BRDF table (brdf.c).
# Public headers: wp_convolve.h, wp_sh.h, wp_prefilter.h, wp_shade.h.
# May use: envmap, camera, sampling, proj, core.
libproj_sources += files(
  'convolve.c',
  'sh.c',
  'prefilter.c',
  'shade.c',
  'brdf.c',
)
