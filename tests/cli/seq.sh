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

finish
