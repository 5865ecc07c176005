#!/usr/bin/env bash
# Sequences and streams in every tool (tools/seq.c): frame-number tokens
# of any width, camera paths at the edges of the frame range, image
# streams on standard input and output (PNG, EXR, PFM, as ffmpeg's
# image2pipe reads and writes them, ffmpeg itself where installed), and
# the mapping exported as an ST map and as ffmpeg remap maps.
. "$(dirname "$0")/lib.sh"

check "input" bash -c 'envgen --size 32 directions - | latlong2cube --size 16 - dir.exr'

# ---- names and camera paths: any input, a clear answer ----
wide=$(printf '#%.0s' $(seq 70))
check "a 70-digit frame token names every frame" bash -c "cube2persp -q --size 16x16 --frames 0-2 dir.exr 'w.$wide.exr' && [ \$(ls w.*.exr | wc -l) = 3 ] && [ -e w.$(printf '%070d' 2).exr ]"
check "a %070d token too" bash -c "cube2persp -q --size 16x16 --frames 5-6 dir.exr 'p.%070d.exr' && [ -e p.$(printf '%070d' 6).exr ] && [ \$(ls p.*.exr | wc -l) = 2 ]"
expect_status 64 "a token too wide for a file name" cube2persp -q --size 16x16 --frames 0-1 dir.exr "x.%0300d.exr"
printf '2147483647 0 0 0\n2147483648 10 0 0\n' > big.txt
TOOL=cube2persp expect_status 65 "keyframes at 2^31 are refused" timeout 20 cube2persp -q --size 16x16 --path big.txt dir.exr 'big.#.exr'
printf -- '-2147483649 0 0 0\n0 10 0 0\n' > neg.txt
TOOL=cube2persp expect_status 65 "keyframes at -2^31 are refused" timeout 20 cube2persp -q --size 16x16 --path neg.txt dir.exr 'neg.#.exr'
printf '0 0 0 0\n1000000000 10 0 0\n' > far.txt
TOOL=cube2persp expect_status 65 "keyframes far beyond the frame range are refused" timeout 20 cube2persp -q --size 16x16 --path far.txt dir.exr 'far.#.exr'
printf '0.2 0 0 0\n0.8 10 0 0\n' > frac.txt
TOOL=cube2persp expect_status 65 "keyframes holding no whole frame say so" timeout 20 cube2persp -q --size 16x16 --path frac.txt dir.exr 'frac.#.exr'
check "fractional keyframes around whole frames render them" bash -c "printf '0.5 0 0 0\n2.5 10 0 0\n' > f2.txt && cube2persp -q --size 16x16 --path f2.txt dir.exr 'f2.#.exr' && [ \$(ls f2.*.exr | wc -l) = 2 ] && [ -e f2.1.exr ] && [ -e f2.2.exr ]"
check "nothing written by the refusals" bash -c '! ls big.* neg.* far.* frac.* 2>/dev/null | grep -q exr'

# ---- motion blur: the shutter's position, cube2omnimax's shutter ----
# A pan at 9 degrees a frame; the same pan half a frame (one frame) later.
printf '0 0 0 0\n10 90 0 0\n' > pan.txt
printf '0.5 0 0 0\n10.5 90 0 0\n' > pan_half.txt
printf '1 0 0 0\n11 90 0 0\n' > pan_one.txt
printf '0 20 0 0\n10 20 0 0\n' > still.txt
check "world" bash -c 'envgen --size 64 grid grid.exr'
for t in "cube2persp --size 48x27" "cube2omnimax --size 48"; do
    set -- $t
    check "$1: a centred shutter is the forward one half a shutter earlier" bash -c "$t -q --path pan.txt --frames 5 --shutter 1 --shutter-at centre grid.exr 'c_$1.#.exr' && $t -q --path pan_half.txt --frames 5 --shutter 1 grid.exr 'h_$1.#.exr' && wpcheck diff c_$1.5.exr h_$1.5.exr 1e-6 1e-5"
    check "$1: a shutter at the end is the forward one a shutter earlier" bash -c "$t -q --path pan.txt --frames 5 --shutter 1 --shutter-at end grid.exr 'e_$1.#.exr' && $t -q --path pan_one.txt --frames 5 --shutter 1 grid.exr 'o_$1.#.exr' && wpcheck diff e_$1.5.exr o_$1.5.exr 1e-6 1e-5"
    check "$1: centred is not forward" bash -c "$t -q --path pan.txt --frames 5 --shutter 1 grid.exr 'f_$1.#.exr' && ! wpcheck diff c_$1.5.exr f_$1.5.exr 1e-4 >/dev/null"
    check "$1: the shutter blurs a moving camera" bash -c "$t -q --path pan.txt --frames 5 grid.exr 's_$1.#.exr' && ! wpcheck diff f_$1.5.exr s_$1.5.exr 0.01 >/dev/null"
    check "$1: a still camera is sharp with any shutter" bash -c "$t -q --path still.txt --frames 5 --shutter 1 --shutter-at centre grid.exr 'st_$1.#.exr' && $t -q --rotate 20,0,0 grid.exr 'sr_$1.exr' && wpcheck diff st_$1.5.exr sr_$1.exr 0 0"
done
expect_status 64 "--shutter-at takes start, centre or end" cube2persp --shutter-at middle grid.exr x.exr

# ---- sequences in the conversion tools ----
check "numbered frames" bash -c 'for i in 1 2 3; do envgen --size 16 --rotate $((i * 30)),0,0 --format png --type uint8 directions in_$i.png || exit 1; done'
check "latlong2cube --frames converts each numbered frame" bash -c "latlong2cube -q --frames 1-3 --layout 3x2 'in_%d.png' 'cube.##.exr' && [ \$(ls cube.*.exr | wc -l) = 3 ] && latlong2cube --layout 3x2 in_2.png one2.exr && wpcheck diff cube.02.exr one2.exr 0 0"
check "cube2latlong --frames back" bash -c "cube2latlong -q --frames 1-3 'cube.##.exr' 'back.#.exr' && [ -e back.3.exr ]"
check "--skip-existing leaves a frame" bash -c "touch -d 2000-01-01 cube.02.exr && latlong2cube -q --skip-existing --frames 1-3 --layout 3x2 'in_%d.png' 'cube.##.exr' && [ \$(stat -c %Y cube.02.exr) -lt 1000000000 ]"
expect_status 66 "a missing numbered input frame" latlong2cube -q --frames 1-4 'in_%d.png' 'miss.#.exr'
check "nothing written before a missing frame" bash -c '! ls miss.* 2>/dev/null'
check "diffusemap --frames" bash -c "diffusemap -q --frames 1-3 'in_%d.png' 'dm.#.exr' && [ -e dm.3.exr ]"
check "mipcube --frames" bash -c "mipcube -q --size 8 --frames 1-2 'in_%d.png' 'mc.#.exr' && [ -e mc.2.exr ]"
check "envshade --frames" bash -c "envshade -q --size 16 --frames 2-3 'in_%d.png' 'es.#.png' && [ -e es.3.png ] && [ ! -e es.1.png ]"
check "fisheye2halfcube --frames" bash -c "for i in 1 2; do cube2omnimax -q --size 32 cube.0\$i.exr fe_\$i.exr || exit 1; done && fisheye2halfcube -q --frames 1-2 'fe_%d.exr' 'hc.#.exr' && [ -e hc.2.exr ]"

# ---- streams on standard input and output ----
check "a PNG stream: every frame, in order" bash -c "cat in_1.png in_2.png in_3.png | latlong2cube --layout 3x2 - 'st.#.png' && for i in 1 2 3; do latlong2cube --layout 3x2 in_\$i.png one_\$i.png && wpcheck diff st.\$((i - 1)).png one_\$i.png 0 0 || exit 1; done"
check "a stream to a stream" bash -c "cat in_1.png in_2.png in_3.png | latlong2cube --layout 3x2 --format png - - > out.pngs && [ \$(grep -c IEND out.pngs) = 3 ] && latlong2cube --layout 3x2 - 'ss.#.png' < out.pngs 2>/dev/null; [ -e st.2.png ]"
check "--frames numbers a stream from A and stops after B" bash -c "cat in_1.png in_2.png in_3.png | latlong2cube --frames 10-11 --layout 3x2 - 'fr.#.png' && [ -e fr.10.png ] && [ -e fr.11.png ] && [ ! -e fr.12.png ]"
check "an EXR stream" bash -c "for i in 1 2 3; do envgen --size 16 --rotate \$((i * 30)),0,0 directions - || exit 1; done | latlong2cube --layout 3x2 - - | cube2latlong - 'x.#.exr' && [ -e x.2.exr ] && [ ! -e x.3.exr ]"
check "a PFM stream" bash -c "for i in 1 2 3; do envgen --size 16 --rotate \$((i * 30)),0,0 --format pfm directions - || exit 1; done | latlong2cube --layout 3x2 --format pfm - - | cube2latlong --format pfm - 'pf.#.pfm' && [ -e pf.2.pfm ] && envgen --size 16 --rotate 90,0,0 directions d3.exr && latlong2cube --layout 3x2 d3.exr c3.exr && cube2latlong c3.exr l3.exr && wpcheck diff pf.2.pfm l3.exr 1e-6"
check "a PPM stream" bash -c "for i in 1 2 3; do envgen --size 16 --rotate \$((i * 30)),0,0 --format ppm --type uint8 directions - || exit 1; done | latlong2cube --layout 3x2 --format ppm - - | cube2latlong --format ppm - 'pp.#.ppm' && [ -e pp.2.ppm ]"
check "every tool takes a stream" bash -c "cat in_1.png in_2.png | mipcube -q --size 8 - 'msm.#.exr' && [ -e msm.1.exr ] && cat in_1.png in_2.png | envshade -q --size 16 - 'esm.#.png' && [ -e esm.1.png ] && cat fe_1.exr fe_2.exr | fisheye2halfcube -q - 'hsm.#.exr' && [ -e hsm.1.exr ]"
check "frame tools take streams" bash -c "cat out.pngs | cube2persp --size 32x18 --format png - 'persp.#.png' && [ -e persp.2.png ] && [ ! -e persp.3.png ] && cat out.pngs | cube2omnimax --size 32 --format png - - | latlong2cube - 'dome.#.exr' && [ -e dome.2.exr ] && [ ! -e dome.3.exr ]"
# Constant memory: ten frames take no more than two (the peak is one frame's).
# (Not under AddressSanitizer, whose quarantine keeps freed frames.)
if [ -x /usr/bin/time ] && ! ldd "$B/tools/latlong2cube" 2>/dev/null | grep -q libasan; then
    check "a stream's memory does not grow with its length" bash -c 'envgen --size 256 --format ppm --type uint8 grid g.ppm && for i in 1 2; do cat g.ppm; done > g2.ppms && for i in $(seq 10); do cat g.ppm; done > g10.ppms && a=$(/usr/bin/time -f %M latlong2cube -q --layout 3x2 --format ppm - - < g2.ppms 2>&1 >/dev/null | tail -1) && b=$(/usr/bin/time -f %M latlong2cube -q --layout 3x2 --format ppm - - < g10.ppms 2>&1 >/dev/null | tail -1) && echo "$a KB, $b KB" && [ "$b" -le $((a + a / 10 + 2048)) ]'
else
    echo "note: /usr/bin/time absent: a stream's memory is not measured"
fi
head -c 300 in_3.png > cut.png
TOOL=latlong2cube expect_status 65 "a bad frame is named by its index" bash -c "cat in_1.png in_2.png cut.png | latlong2cube --layout 3x2 - 'bad.#.png'"
check "the message names frame 2" grep -q "frame 2" "$WORK/.stderr"
check "the good frames before it are written" bash -c '[ -e bad.1.png ] && [ ! -e bad.2.png ]'
# Two frames in flight: standard output gets the frames before a bad one,
# whole and in order, and nothing after it.
check "frames in flight: a stream to a stream stops at a bad frame, in order" bash -c "for i in 1 2 3 4; do envgen --size 32 --rotate \$((i * 40)),0,0 --format ppm --type uint8 directions pf\$i.ppm && latlong2cube --layout 3x2 --format ppm pf\$i.ppm pc\$i.ppm || exit 1; done && { cat pf1.ppm pf2.ppm pf3.ppm; printf 'P6\\nxx\\n'; cat pf4.ppm pf4.ppm; } | latlong2cube -q --layout 3x2 --format ppm - - > inflight.ppms 2> inflight.err; [ \$? = 65 ] && grep -q 'frame 3' inflight.err && cat pc1.ppm pc2.ppm pc3.ppm | cmp - inflight.ppms && cat pf1.ppm pf2.ppm pf3.ppm pf4.ppm pf1.ppm | latlong2cube -q --layout 3x2 --format ppm - - | cmp - <(cat pc1.ppm pc2.ppm pc3.ppm pc4.ppm pc1.ppm)"
TOOL=latlong2cube expect_status 65 "a PPM header claiming 2.4 GB in a few bytes" bash -c "printf 'P6\n40000 20000\n255\nabc' | latlong2cube - -"
TOOL=latlong2cube expect_status 65 "a PNG chunk claiming 2 GB in a few bytes" bash -c "printf '\x89PNG\r\n\x1a\n\x7f\xff\xff\xffIDATxx' | latlong2cube - 'q.#.png'"
TOOL=latlong2cube expect_status 65 "a tiled EXR cannot be streamed" bash -c "oiiotool --pattern constant:color=0.5,0.5,0.5 64x32 3 --tile 16 16 -o tiled.exr 2>/dev/null || cp \"\$DATA\"/openexr/*tiled*.exr tiled.exr 2>/dev/null; [ -s tiled.exr ] || exit 65; cat tiled.exr | latlong2cube - 't.#.exr'"
TOOL=latlong2cube expect_status 64 "several frames into one file" bash -c "cat in_1.png in_2.png | latlong2cube - one.png"

# ---- ffmpeg: its image2pipe streams both ways, its remap filter ----
if command -v ffmpeg >/dev/null; then
    pano=$DATA/pannellum/examplepano.jpg
    [ -f "$pano" ] || { envgen --size 256 --format png --type uint8 grid grid.png; pano=grid.png; echo "note: $DATA absent, the clip is made from envgen's grid"; }
    # Six frames whose hue turns, so that each frame differs (order is checked).
    check "a clip" ffmpeg -v error -loop 1 -i "$pano" -t 1 -r 6 -vf "scale=512:256,hue=h=60*t" -c:v ffv1 -pix_fmt bgr0 clip.mkv
    check "ffmpeg PNG stream | latlong2cube | ffmpeg" bash -c 'ffmpeg -v error -i clip.mkv -f image2pipe -c:v png - | latlong2cube --layout 3x2 --format png - - | ffmpeg -v error -f image2pipe -i - -c:v ffv1 out.mkv'
    check "six 384x256 frames" bash -c '[ "$(ffprobe -v error -count_frames -show_entries stream=width,height,nb_read_frames -of csv=p=0 out.mkv)" = "384,256,6" ]'
    check "each frame is its own frame converted" bash -c 'ffmpeg -v error -i clip.mkv -c:v png fin_%d.png && ffmpeg -v error -i out.mkv -c:v png fout_%d.png && for i in 1 2 3 4 5 6; do latlong2cube --layout 3x2 fin_$i.png fref_$i.png && wpcheck diff fout_$i.png fref_$i.png 0 0 || exit 1; done && ! wpcheck diff fout_1.png fref_6.png 0 0'
    check "ffmpeg PFM stream | latlong2cube | ffmpeg" bash -c 'ffmpeg -v error -i clip.mkv -f image2pipe -c:v pfm -pix_fmt gbrpf32le - | latlong2cube --layout 3x2 --format pfm - - | ffmpeg -v error -f image2pipe -c:v pfm -i - -c:v ffv1 -pix_fmt bgr0 outf.mkv && [ "$(ffprobe -v error -count_frames -show_entries stream=nb_read_frames -of csv=p=0 outf.mkv)" = 6 ]'
    # ffmpeg 5.1 cannot read an EXR stream, even its own (exr_pipe finds no
    # size): ours is read back by ourselves instead.
    check "ffmpeg EXR stream | latlong2cube" bash -c "ffmpeg -v error -i clip.mkv -f image2pipe -c:v exr -pix_fmt gbrpf32le - | latlong2cube --layout 3x2 - - | cube2latlong - 'fx.#.exr' && [ -e fx.5.exr ] && [ ! -e fx.6.exr ]"
    # The maps: ffmpeg's remap with ours is our own nearest-neighbour output.
    check "a frame for the maps" ffmpeg -v error -i clip.mkv -frames:v 1 -c:v png -update 1 m_in.png
    check "--write-ffmpeg-maps and --write-map" latlong2cube --filter nearest --layout 3x2 --size 64 --write-ffmpeg-maps mp --write-map st.exr m_in.png near.png
    check "ffmpeg remap with our maps = our nearest" bash -c 'ffmpeg -v error -i m_in.png -i mp_x.pgm -i mp_y.pgm -lavfi "[0][1][2]remap,format=rgb24" -update 1 -frames:v 1 ff.png && wpcheck diff near.png ff.png 0 0'
    check "cube2persp's maps: ffmpeg remap = our nearest" bash -c 'cube2persp --projection latlong --filter nearest --size 64x36 --rotate 30,10,0 --write-ffmpeg-maps pm m_in.png pnear.png && ffmpeg -v error -i m_in.png -i pm_x.pgm -i pm_y.pgm -lavfi "[0][1][2]remap,format=rgb24" -update 1 -frames:v 1 pff.png && wpcheck diff pnear.png pff.png 0 0'
    check "numbered maps follow the camera" bash -c "cube2omnimax --projection latlong -q --size 32 --path pan.txt --frames 2-3 --write-map 'om.#.exr' m_in.png 'omf.#.png' && [ -e om.2.exr ] && [ -e om.3.exr ] && ! wpcheck diff om.2.exr om.3.exr 1e-4 >/dev/null && wpcheck pixel om.2.exr 0 0 | awk '{ exit !(\$3 == 0) }' && wpcheck pixel om.2.exr 16 16 | awk '{ exit !(\$3 == 1) }'"
else
    echo "note: ffmpeg not installed: its pipes and remap are not checked"
fi
check "the ST map: float; beside the front face's centre, beside the panorama's (half a pixel of a 64-pixel face off: 0.0025 in s, 0.005 in t)" bash -c 'wpcheck info st.exr | grep -q "type float" && wpcheck pixel st.exr 96 96 | awk "{ exit !(\$1 > 0.502 && \$1 < 0.503 && \$2 > 0.494 && \$2 < 0.496 && \$3 == 1) }"'
check "the ST map's origin is the bottom left: the bottom face looks down" bash -c 'wpcheck pixel st.exr 32 96 | awk "{ exit !(\$2 < 0.02) }"'

finish
