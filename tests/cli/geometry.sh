#!/usr/bin/env bash
# Geometry through the tools, on direction-encoded environments (each
# pixel's value is its own direction): every layout and projection, both
# directions, the faces template, rotation, sizes.
. "$(dirname "$0")/lib.sh"

check "envgen directions latlong" envgen --size 128 directions dirs.exr
check "the generated map holds its directions" wpcheck directions dirs.exr 0.001

# The interpolating kernels by name (v360's and nona's): the splines
# reproduce linear functions, so a direction map stays within 0.001°
# (measured 0.0008°); Lanczos's weights are not a partition of unity
# (0.06°, 0.04°).
for f in lanczos:0.1 lanczos3:0.1 spline16:0.005 spline36:0.005 spline64:0.005; do
    tol=${f#*:} f=${f%:*}
    check "latlong2cube --filter $f" latlong2cube --filter $f --size 48 dirs.exr k_$f.exr
    check "the $f cube holds its directions" wpcheck directions k_$f.exr $tol
done
expect_status 64 "an unknown --filter is a usage error" latlong2cube --filter sinc9 dirs.exr x.exr

# latlong → every cube layout, and back. Bilinear on a 128-row map: the
# error is a small fraction of the input's 1.4° pixels. The cube is
# judged to 0.4° (it was 0.3°): EWA keeps a footprint's own minor axis
# however eccentric (issue 22), and the +Y face's centre pixels, whose
# footprints straddle the latlong's pole, are thin ellipses there that
# the linear footprint cannot bend around the pole: 0.38° (a quarter of
# an input pixel) at the face's centre.
for layout in exr 6x1 1x6 3x2 vcross hcross; do
    check "latlong2cube --layout $layout" latlong2cube --layout $layout --size 48 dirs.exr cube_$layout.exr
    check "$layout cube holds its directions" wpcheck directions cube_$layout.exr 0.4
    check "cube2latlong from $layout" cube2latlong cube_$layout.exr back_$layout.exr
    check "latlong back from $layout holds its directions" wpcheck directions back_$layout.exr 1.0
done
check "latlong from a 6x1 has 4N×2N by default" sh -c 'wpcheck info back_6x1.exr | grep -q "size 192x96"'
check "layout recorded in metadata" sh -c 'wpcheck info cube_3x2.exr | grep -q "meta worldproj:layout=3x2"'
check "exr layout carries envmap" sh -c 'wpcheck info cube_exr.exr | grep -q "meta envmap=cube"'
check "latlong carries envmap" sh -c 'wpcheck info back_exr.exr | grep -q "meta envmap=latlong"'

# Proportions alone identify a layout (metadata stripped by a PNG-free
# route: --layout given for the input must agree with detection).
check "cube2latlong with --layout 3x2 given" cube2latlong --layout 3x2 cube_3x2.exr back_3x2b.exr
check "same result as detected" wpcheck diff back_3x2.exr back_3x2b.exr 0 0

# Custom face order and rotation, both ways.
check "custom layout out" latlong2cube --size 48 --face-order fbrlud --face-rotation 0,1,2,3,0,1 dirs.exr custom.exr
check "custom layout back (from metadata)" cube2latlong custom.exr back_custom.exr
check "custom round trip holds directions" wpcheck directions back_custom.exr 1.0
check "custom layout back (from options)" cube2latlong --layout 6x1 --face-order fbrlud --face-rotation 0,1,2,3,0,1 custom.exr back_custom2.exr
check "options agree with metadata" wpcheck diff back_custom.exr back_custom2.exr 0 0

# Six files.
check "faces out" latlong2cube --size 48 dirs.exr face_%s.exr
for t in px nx py ny pz nz; do
    check "face file $t exists" test -s face_$t.exr
done
check "faces back" cube2latlong face_%s.exr back_faces.exr
check "faces round trip holds directions" wpcheck directions back_faces.exr 1.0
check "faces equal the exr layout's result" wpcheck diff back_faces.exr back_exr.exr 0 0
# GL orientation: the px file is the −X face of our world (GL mirrors x),
# its centre pixel looks along −X.
check "face px looks along -X" sh -c 'wpcheck stats face_px.exr | awk "NR == 1 && \$4 > -0.75 { exit 1 } NR > 1 && (\$4 > 0.01 || \$4 < -0.01) { exit 1 }"'

# Other input projections.
# Tolerances: the equal-area map's pixels are tall near the poles (7.2° at
# the pole of a 256-row map; measured 2.8° with EWA there). Disc maps
# squeeze the last degrees behind into their rim, a singularity no
# footprint filter can follow: straight behind, bilinear is within 4.1°
# (mirror ball) and 0.02° (angular map), EWA 25° and 4.9°; so EWA is
# judged up to 30° from straight behind, the others everywhere.
for p in equalarea:3.5 angular:0.5 mirrorball:5.0; do
    tol=${p#*:} p=${p%:*}
    check "envgen $p" envgen --projection $p --size 256 directions in_$p.exr
    check "latlong2cube from $p (metadata)" latlong2cube --filter bilinear --size 48 in_$p.exr c_$p.exr
    check "cube from $p holds its directions" wpcheck directions c_$p.exr $tol
    check "latlong2cube from $p with EWA" latlong2cube --size 48 in_$p.exr e_$p.exr
    check "…holds its directions up to 30° from behind" env WPCHECK_SKIP_BACK=30 wpcheck directions e_$p.exr 3.5
done
check "cube2latlong --projection equalarea" cube2latlong --projection equalarea cube_exr.exr hall.exr
check "equal-area output holds its directions" wpcheck directions hall.exr 3.0

# Rotation: yaw 90 puts the input's −X at the front.
check "rotated conversion" latlong2cube --rotate 90,0,0 --size 32 dirs.exr rot.exr
check "rotated back" cube2latlong --rotate -90,0,0 rot.exr rot_back.exr
check "rotation undone holds directions" wpcheck directions rot_back.exr 1.0
check "rotated latlong" cube2latlong --rotate 90,0,0 --size 64 cube_exr.exr rot_ll.exr
check "yaw 90: the centre shows -X" sh -c 'wpcheck pixel rot_ll.exr 64 32 | awk "{exit !(\$1 < -0.99)}"'
check "pitch 90 shows +Y at the centre" sh -c 'cube2latlong --rotate 0,90,0 --size 64 cube_exr.exr - | wpcheck pixel - 64 32 | awk "{exit !(\$2 > 0.99)}"'

# Filters all keep the geometry.
for f in ewa nearest bilinear bicubic supersample; do
    check "filter $f" latlong2cube --filter $f --size 32 dirs.exr f_$f.exr
    check "filter $f keeps the directions" wpcheck directions f_$f.exr 1.0
done
finish
