# camera/ — what cameras give and take: photographs in (the fisheye image
# circle, circle.c; EXIF orientation and the coverage alpha of a map that
# does not cover the sphere, photo.c) and frames out (dome presets, camera
# paths and motion blur, frames.c). The lens from calibration maps:
# calib.c; lens files (JSON): lensfile.c; the sun's position: sun.c;
# the camera calibrated from the sun: suncal.c; the sky batches' outputs
# (horizon band, cloud plane, keogram) and frame times: sky.c.
# Public headers: wp_fisheye.h (circles, orientation), wp_frames.h.
# May use: sampling, proj, core.
libproj_sources += files(
  'circle.c',
  'calib.c',
  'lensfile.c',
  'sun.c',
  'suncal.c',
  'sky.c',
  'photo.c',
  'frames.c',
)
