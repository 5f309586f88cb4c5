#!/bin/bash
# Thin-wall cross-talk (paper Fig. 12): the two-sided chart cropped to EXTENT x EXTENT mm (12 by
# default; 20 is the whole chart) at 0.5, 1 and 2.5 mm, printed in compensate mode with the
# conventional mapping only (--no-content-aware), with the content-aware mapping (the default),
# with it plus the multi-surface correspondences (--multi-connections; multi-paper: with the
# paper's unweighted secondary lightening, --negotiation-length-mm 0), and with less smoothing
# before the pairing (--content-aware-sigma-mm 0.1 and 0); 6 iterations of 32 paths, report at
# 64, seed 1. Prints each run's report figures (imprint of the other side, CIEDE2000 against
# the original). THICKNESSES and CONFIGS (names from the list below) narrow the sweep.
#   tests/bench/thin_wall_bench.sh BUILD [EXTENT]
#   THICKNESSES="0.5" CONFIGS="conventional sigma0.1" tests/bench/thin_wall_bench.sh build 20
set -euo pipefail
build=${1:-build}
extent=${2:-12}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
u="$build/bin/unscatter"
declare -A flags=(
  [conventional]="--no-content-aware"
  [content-aware]=""
  [multi]="--multi-connections"
  [multi-paper]="--multi-connections --negotiation-length-mm 0"
  [sigma0.1]="--content-aware-sigma-mm 0.1"
  [sigma0.1+multi]="--content-aware-sigma-mm 0.1 --multi-connections"
  [sigma0]="--content-aware-sigma-mm 0"
  [sigma0+multi]="--content-aware-sigma-mm 0 --multi-connections"
)
for t in ${THICKNESSES:-0.5 1 2.5}; do
  "$u" chart two-sided --out "$out/wall$t.glb" --extent-mm "$extent" --thickness-mm "$t" 2>/dev/null
  for name in ${CONFIGS:-conventional content-aware multi sigma0.1 sigma0}; do
    # shellcheck disable=SC2086
    "$u" print "$out/wall$t.glb" --profile j750 --out "$out/$t$name" --iterations 6 --spp 32 \
      --report-spp 64 --seed 1 --quiet ${flags[$name]}
    python3 -c "
import json, sys
r = json.load(open(sys.argv[1]))
keys = ['mean_de2000', 'imprint_front', 'imprint_back', 'mean_de2000_front_original',
        'mean_de2000_back_original', 'direct_imprint_front', 'seconds']
print(sys.argv[2], sys.argv[3], ' '.join('%s=%.3f' % (k, r[k]) for k in keys))
" "$out/$t$name/report.json" "$t" "$name"
  done
done
