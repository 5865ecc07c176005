#!/usr/bin/env bash
# The tools' --in-pad / --out-pad, --in-flip / --out-flip and
# --in-transpose / --out-transpose against FFmpeg's v360 options of the
# same meaning (in_pad, out_pad, ih_flip, iv_flip, h_flip, v_flip, d_flip,
# in_trans, out_trans), on whole images through both programs, and each
# against the result without the option, which must differ.
# (tests/test_v360_options.c checks the geometry on direction-encoded
# images.)
. "$(dirname "$0")/lib.sh"
if ! command -v ffmpeg >/dev/null 2>&1; then
    echo "SKIP: ffmpeg not installed"
    exit 77
fi
# A real panorama when the shared images are there (a detailed but not
# razor-sharp one, as v360.sh takes), else the grid chart enlarged
# (softened) from a small one.
if [ -f "$DATA/openexr/StageEnvLatLong.jpg" ]; then
    oiiotool "$DATA/openexr/StageEnvLatLong.jpg" --resize 512x256 -o pano.png >/dev/null 2>&1
else
    envgen --size 48 grid small.exr &&
        envconvert --to latlong --size 256 --filter bicubic --type uint8 small.exr pano.png
fi
check "panorama ready" test -s pano.png
ff() { ffmpeg -v error -y -i "$1" -vf "$2" -frames:v 1 -pix_fmt rgb24 "$3"; }
differs() { ! wpcheck diff "$1" "$2" 0.03 >/dev/null 2>&1; }

# Padding, written and read.
check "v360 e→c3x2 out_pad" ff pano.png "v360=e:c3x2:interp=cubic:out_pad=0.1:w=384:h=256" ff_pad.png
check "latlong2cube --out-pad" latlong2cube --out-layout 3x2 --out-pad 0.1 --size 128 \
    --filter bicubic pano.png our_pad.png
check "our padded cube matches v360's" wpcheck diff our_pad.png ff_pad.png 0.03
check "…and says it is padded" sh -c "wpcheck info our_pad.png | grep -q 'worldproj:cube-pad=0.1'"
check "latlong2cube unpadded" latlong2cube --out-layout 3x2 --size 128 --filter bicubic pano.png plain.png
check "…differs" differs plain.png ff_pad.png
check "cube2latlong --in-pad of v360's padded cube" cube2latlong --in-layout 3x2 --in-pad 0.1 \
    --size 256 --filter bicubic ff_pad.png back.png
check "…gives the panorama back" wpcheck diff back.png pano.png 0.05
check "v360 c3x2→e in_pad of ours" ff our_pad.png "v360=c3x2:e:interp=cubic:in_pad=0.1:w=512:h=256" ffback.png
check "…gives the panorama back" wpcheck diff ffback.png pano.png 0.05
expect_status 64 "--in-pad on a panorama is refused" \
    envconvert --to cube --in-pad 0.1 pano.png x.png
expect_status 64 "--out-pad on an EAC output is refused" \
    envconvert --to eac --out-pad 0.1 pano.png x.png

# Flips of the output (the world mirrored after the rotation) and of the
# input (the picture).
for f in h v hd; do
    opts="h_flip=0:v_flip=0:d_flip=0"
    case $f in h) opts="h_flip=1" ;; v) opts="v_flip=1" ;; hd) opts="h_flip=1:d_flip=1" ;; esac
    check "v360 e→c3x2 $opts" ff pano.png "v360=e:c3x2:interp=cubic:$opts:yaw=30:w=384:h=256" ff_$f.png
    check "envconvert --out-flip $f" envconvert --to cube --out-layout 3x2 --out-flip $f \
        --rotate 30,0,0 --size 128 --filter bicubic pano.png our_$f.png
    check "…matches v360's" wpcheck diff our_$f.png ff_$f.png 0.03
done
check "envconvert without the flip differs" envconvert --to cube --out-layout 3x2 \
    --rotate 30,0,0 --size 128 --filter bicubic pano.png noflip.png
check "…from v360's h_flip" differs noflip.png ff_h.png
check "v360 c3x2→e ih_flip" ff plain.png "v360=c3x2:e:interp=cubic:ih_flip=1:w=512:h=256" ff_ih.png
check "cube2latlong --in-flip h" cube2latlong --in-layout 3x2 --in-flip h --size 256 \
    --filter bicubic plain.png our_ih.png
check "…matches v360's" wpcheck diff our_ih.png ff_ih.png 0.04
check "…and differs from the unflipped" sh -c "cube2latlong --in-layout 3x2 --size 256 \
    --filter bicubic plain.png unflipped.png && ! wpcheck diff unflipped.png ff_ih.png 0.04 >/dev/null"

# Transposes: the picture's rows for its columns, in and out.
check "v360 e→e out_trans" ff pano.png "v360=e:e:interp=cubic:out_trans=1:w=256:h=512" ff_ot.png
check "envconvert --out-transpose" envconvert --to latlong --out-transpose --size 256 \
    --filter bicubic pano.png our_ot.png
check "…matches v360's" wpcheck diff our_ot.png ff_ot.png 0.03
check "v360 transposes back with in_trans" ff our_ot.png "v360=e:e:interp=cubic:in_trans=1:w=512:h=256" ff_it.png
check "…the panorama" wpcheck diff ff_it.png pano.png 0.05
check "envconvert --in-transpose" envconvert --to latlong --in-transpose --size 256 \
    --filter bicubic ff_ot.png our_it.png
check "…the panorama" wpcheck diff our_it.png pano.png 0.05

# Grids spelled cell by cell: a horizontal and a vertical tee, written,
# recorded in the metadata, read back with no options, and read from a
# file without metadata by the same spec.
for tee in "4x3:u.../lfrb/d... 200" "3x4:.ur/.f./.d./lb. 50"; do
    spec=${tee% *} empty=${tee#* }
    check "latlong2cube --out-layout $spec" latlong2cube --out-layout "$spec" --size 128 \
        --filter bicubic pano.png tee.png
    check "…with its empty cells black" sh -c "wpcheck pixel tee.png $empty 50 | grep -qx '0 0 0'"
    check "cube2latlong reads it back from its metadata" cube2latlong --size 256 --filter bicubic \
        tee.png tee_back.png
    check "…as the panorama" wpcheck diff tee_back.png pano.png 0.05
    check "…and by the spec, without metadata" sh -c "oiiotool tee.png --eraseattrib '.*' -o tee.ppm \
        >/dev/null 2>&1 && cube2latlong --in-layout '$spec' --size 256 --filter bicubic tee.ppm tee_back2.png \
        && wpcheck diff tee_back2.png pano.png 0.05"
done
expect_status 64 "a spec naming a face twice is refused" \
    latlong2cube --out-layout "4x3:u.../lfrb/u..." pano.png x.png

# The same options on the other tools that read or write a cube (the
# shared CLI_IN_GEOMETRY / CLI_OUT_GEOMETRY): v360's padded 3x2 (a PNG
# without metadata) seen by cube2persp with --in-pad is the unpadded
# cube's view, and not without it; a mirrored cube read by cube2omnimax
# with --in-flip; envgen's transposed and mirrored outputs are v360's.
check "an unpadded 3x2" latlong2cube --out-layout 3x2 --size 128 --filter bicubic pano.png plain3x2.png
check "cube2persp of it" cube2persp --in-layout 3x2 --size 128 plain3x2.png persp_plain.png
check "cube2persp --in-pad of v360's padded one" \
    cube2persp --in-layout 3x2 --in-pad 0.1 --size 128 ff_pad.png persp_pad.png
check "…is the same view" wpcheck diff persp_pad.png persp_plain.png 0.03
check "cube2persp without --in-pad" cube2persp --in-layout 3x2 --size 128 ff_pad.png persp_nopad.png
check "…is another (the test can fail)" differs persp_nopad.png persp_plain.png
check "the 3x2 mirrored by ffmpeg" ff plain3x2.png hflip flop3x2.png
check "cube2omnimax --in-flip h" cube2omnimax --in-layout 3x2 --in-flip h --size 128 flop3x2.png om_flip.png
check "…is the unmirrored cube's frame" sh -c 'cube2omnimax --in-layout 3x2 --size 128 plain3x2.png om_plain.png && wpcheck diff om_flip.png om_plain.png 0.002'
check "…and not without it (the test can fail)" sh -c 'cube2omnimax --in-layout 3x2 --size 128 flop3x2.png om_noflip.png && ! wpcheck diff om_noflip.png om_plain.png 0.03'
check "envgen's panorama" envgen --size 64 --type uint8 grid gen.png
check "v360 out_trans of it" ff gen.png "v360=e:e:interp=near:out_trans=1" ff_gen_t.png
check "envgen --out-transpose is v360's" sh -c 'envgen --size 64 --type uint8 --out-transpose grid gen_t.png && wpcheck diff gen_t.png ff_gen_t.png 0.03'
check "v360 h_flip of it" ff gen.png "v360=e:e:interp=near:h_flip=1" ff_gen_h.png
check "envgen --out-flip h is v360's" sh -c 'envgen --size 64 --type uint8 --out-flip h grid gen_h.png && wpcheck diff gen_h.png ff_gen_h.png 0.03'
check "…and not the plain one (the test can fail)" differs gen_h.png gen.png
finish
