# libproj/ — the library, a folder per subsystem. Each folder's
# meson.build lists its files and says what it holds and which folders it
# may use; the public headers (wp_*.h, and worldproj.h that includes them
# all) are together in include/ and are installed under worldproj/. Private
# headers sit beside their code and are included by their folder's name
# ("sampling/sampling.h"). The calls run one way, never back:
#
#   tools → lighting → envmap → camera → sampling → proj → core
#   tools → io → core          tools → scene → core
#
# tests/tree.py holds every include and every call between files to it.

libproj_headers = files(
  'include/worldproj.h',
  'include/wp_error.h',
  'include/wp_image.h',
  'include/wp_proj.h',
  'include/wp_layout.h',
  'include/wp_resample.h',
  'include/wp_io.h',
  'include/wp_color.h',
  'include/wp_scene.h',
  'include/wp_envmap.h',
  'include/wp_convolve.h',
  'include/wp_sh.h',
  'include/wp_prefilter.h',
  'include/wp_shade.h',
  'include/wp_fisheye.h',
  'include/wp_frames.h',
)

libproj_inc = include_directories('.', 'include')
libproj_sources = []
foreach d : ['core', 'io', 'proj', 'sampling', 'camera', 'envmap', 'lighting', 'scene']
  subdir(d)
endforeach

# OpenImageIO is not linked: formats the built-in codecs do not handle go
# to the module below, loaded on first use (io_module.c finds it).
module_dir = get_option('prefix') / get_option('libdir') / 'worldproj'
libworldproj = both_libraries('worldproj', libproj_sources,
  include_directories : libproj_inc,
  c_args : ['-DWP_MODULE_DIR="' + module_dir + '"'],
  dependencies : [openexr_dep, jpeg_dep, ocio_dep, png_dep, tiff_dep, zlib_dep, deflate_dep, thread_dep, m_dep, dl_dep],
  version : meson.project_version(),
  gnu_symbol_visibility : 'default',
  install : true)

worldproj_dep = declare_dependency(link_with : libworldproj.get_static_lib(),
  include_directories : libproj_inc,
  dependencies : [openexr_dep, jpeg_dep, ocio_dep, png_dep, tiff_dep, zlib_dep, deflate_dep, thread_dep, m_dep, dl_dep])

# The OpenImageIO backend, with its own copies of the few state-free
# helpers it uses.
oiio_module = shared_module('worldproj-oiio', libproj_oiio_source,
  include_directories : libproj_inc,
  objects : libworldproj.get_shared_lib().extract_objects(libproj_core + libproj_io_common),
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
