#!/bin/bash
# Thin-wall cross-talk (paper Fig. 12): the two-sided chart cropped to 12 x 12 mm at 0.5, 1 and
# 2.5 mm, printed in compensate mode with the conventional mapping only (--no-content-aware),
# with the content-aware mapping (the default) and with it plus the multi-surface
# correspondences (--multi-connections); 6 iterations of 32 paths, report at 64, seed 1.
# Prints each run's report figures (imprint of the other side, CIEDE2000 against the original).
#   tests/bench/thin_wall_bench.sh BUILD
set -euo pipefail
build=${1:-build}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
u="$build/bin/unscatter"
for t in 0.5 1 2.5; do
  "$u" chart two-sided --out "$out/wall$t.glb" --extent-mm 12 --thickness-mm "$t" 2>/dev/null
  for v in conventional:--no-content-aware content-aware: multi:--multi-connections; do
    name=${v%%:*}
    "$u" print "$out/wall$t.glb" --profile j750 --out "$out/$t$name" --iterations 6 --spp 32 \
      --report-spp 64 --seed 1 --quiet ${v#*:}
    python3 -c "
import json, sys
r = json.load(open(sys.argv[1]))
keys = ['mean_de2000', 'imprint_front', 'imprint_back', 'mean_de2000_front_original',
        'mean_de2000_back_original', 'seconds']
print(sys.argv[2], sys.argv[3], ' '.join('%s=%.3f' % (k, r[k]) for k in keys))
" "$out/$t$name/report.json" "$t" "$name"
  done
done
