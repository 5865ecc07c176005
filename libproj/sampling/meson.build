# sampling/ — the one resampling engine and its filters, knowing nothing of
# which projection they serve: inputs as padded planes with borders from
# the sphere (source.c), their mip pyramids (pyramid.c), the reconstruction
# filters (filter.c) and the elliptical weighted average (ewa.c, with
# sharp.c's reconstruction for small footprints), and the
# engine that maps every output pixel through both projections and takes
# single samples (resample.c). Within the folder the calls run one way:
# resample.c → ewa.c → sharp.c → filter.c, pyramid.c → source.c.
# Public headers: wp_resample.h.
# May use: proj, core.
libproj_sources += files(
  'source.c',
  'filter.c',
  'pyramid.c',
  'ewa.c',
  'sharp.c',
  'resample.c',
)
