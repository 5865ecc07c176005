#!/usr/bin/env bash
# The fuzz targets' replay drivers over their generated seed corpora and
# the committed regression inputs (tests/fuzz/corpus/TARGET/): no input
# may crash, hang or trip a sanitizer.
. "$(dirname "$0")/../cli/lib.sh"
command -v python3 >/dev/null || { echo "SKIP: python3 makes the seeds"; exit 77; }
export PATH="$B/tests/fuzz:$PATH"
check "seeds made" bash "$S/tests/fuzz/seeds.sh" seeds
for t in read meta options seq write; do
    dirs="seeds/$t"
    [ -d "$S/tests/fuzz/corpus/$t" ] && dirs="$dirs $S/tests/fuzz/corpus/$t"
    check "fuzz_$t replays its corpus" timeout 300 "fuzz_${t}_replay" $dirs
done
finish
