libproj_headers = files(
  'worldproj.h',
  'wp_error.h',
  'wp_image.h',
  'wp_proj.h',
  'wp_layout.h',
  'wp_resample.h',
  'wp_io.h',
  'wp_color.h',
  'wp_scene.h',
  'wp_envmap.h',
  'wp_convolve.h',
  'wp_sh.h',
  'wp_prefilter.h',
  'wp_shade.h',
  'wp_fisheye.h',
  'wp_frames.h',
)

libproj_sources = files(
  'error.c',
  'image.c',
  'rotation.c',
  'proj.c',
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
  'proj_persp.c',
  'circle.c',
  'photo.c',
  'layout.c',
  'source.c',
  'filter.c',
  'pyramid.c',
  'ewa.c',
  'resample.c',
  'scene.c',
  'envmap.c',
  'io.cpp',
  'io_exr.cpp',
  'io_jpeg.c',
  'io_common.c',
  'io_png.c',
  'io_module.c',
  'color.cpp',
  'convolve.c',
  'sh.c',
  'prefilter.c',
  'shade.c',
  'frames.c',
)

# OpenImageIO is not linked: formats the built-in codecs do not handle go
# to the module below, loaded on first use (io_module.c finds it).
module_dir = get_option('prefix') / get_option('libdir') / 'worldproj'
libworldproj = both_libraries('worldproj', libproj_sources,
  c_args : ['-DWP_MODULE_DIR="' + module_dir + '"'],
  dependencies : [openexr_dep, jpeg_dep, ocio_dep, png_dep, zlib_dep, thread_dep, m_dep, dl_dep],
  version : meson.project_version(),
  gnu_symbol_visibility : 'default',
  install : true)

libproj_inc = include_directories('.')
worldproj_dep = declare_dependency(link_with : libworldproj.get_static_lib(),
  include_directories : libproj_inc,
  dependencies : [openexr_dep, jpeg_dep, ocio_dep, png_dep, zlib_dep, thread_dep, m_dep, dl_dep])

# The OpenImageIO backend, with its own copies of the few state-free
# helpers it uses.
oiio_module = shared_module('worldproj-oiio', 'io_oiio.cpp',
  objects : libworldproj.get_shared_lib().extract_objects('error.c', 'image.c', 'io_common.c'),
  name_prefix : '',
  dependencies : [oiio_dep, m_dep],
  gnu_symbol_visibility : 'hidden',
  install : true,
  install_dir : module_dir)

install_headers(libproj_headers, subdir : 'worldproj')

pkg = import('pkgconfig')
pkg.generate(libworldproj,
  name : 'worldproj',
  filebase : 'worldproj',
  description : 'World projections (environment maps): projections, cube layouts, filtered resampling',
  subdirs : 'worldproj')
