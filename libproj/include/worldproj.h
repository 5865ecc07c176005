/* worldproj.h — the whole public interface of libworldproj. */
#ifndef WORLDPROJ_H
#define WORLDPROJ_H

#include "wp_color.h"
#include "wp_envmap.h"
#include "wp_fisheye.h"
#include "wp_frames.h"
#include "wp_error.h"
#include "wp_image.h"
#include "wp_io.h"
#include "wp_layout.h"
#include "wp_proj.h"
#include "wp_resample.h"
#include "wp_scene.h"
#include "wp_convolve.h"
#include "wp_sh.h"
#include "wp_prefilter.h"
#include "wp_shade.h"

#define WORLDPROJ_VERSION "0.1.0"

#endif
