#!/usr/bin/env bash
# Builds the .deb with CPack, checks its contents, installs it into a temporary root, builds the
# C host against the installed header only, and runs the installed binary on the demo model.
# usage: package_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
source=$2
root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
(cd "$build" && cpack -G DEB > "$root/cpack.log" 2>&1) || { cat "$root/cpack.log"; exit 1; }
deb=$(ls -t "$build"/package/unscatter_*.deb | head -n 1)
dpkg-deb -c "$deb" > "$root/contents"
for f in ./usr/bin/unscatter ./usr/lib/unscatter/drivers/libunscatter-j750.so \
         ./usr/include/unscatter/driver_abi.h ./usr/share/unscatter/profiles/j750.json \
         ./usr/share/unscatter/profiles/polyjet-base.json \
         ./usr/share/unscatter/profiles/j750.data/cmykw_table.tsv \
         ./usr/lib/pkgconfig/unscatter-driver.pc ./usr/lib/cmake/unscatter/unscatterConfig.cmake \
         ./usr/share/man/man1/unscatter.1; do
  grep -q " $f\$" "$root/contents" || { echo "missing from $deb: $f"; cat "$root/contents"; exit 1; }
done
dpkg-deb -x "$deb" "$root/install"
usr=$root/install/usr

# The C host, against the installed header only (no source tree include path).
cc -std=c99 -Wall -Wextra -pedantic -Werror -I"$usr/include" "$source/tests/c_host/c_host.c" \
   -o "$root/c_host" -ldl
# Profiles and drivers must come from the installed tree, not the source tree.
export XDG_CONFIG_HOME=$root/config
"$usr/bin/unscatter" demo-model --out "$root/model" > /dev/null
"$usr/bin/unscatter" drivers | grep -q "$usr/lib/unscatter/drivers/libunscatter-j750.so"
"$usr/bin/unscatter" profiles | grep -q "$usr/share/unscatter/profiles/j750.json"
"$usr/bin/unscatter" print "$root/model/demo.obj" --up z --size-mm 10 --mode direct \
    --profile j750 --out "$root/job" --quiet
test -f "$root/job/job.json"
test "$(ls "$root/job/slices" | wc -l)" -ge 30
mkdir "$root/c_out"
"$root/c_host" "$usr/lib/unscatter/drivers/libunscatter-j750.so" j750 "$root/model/demo.obj" "$root/c_out"
# Scale-out: the binary links no MPI; the installed plug-in beside it serves mpirun.
if grep -q " ./usr/lib/unscatter/libunscatter-mpi.so\$" "$root/contents"; then
  if ldd "$usr/bin/unscatter" | grep -q libmpi; then echo "unscatter links MPI"; exit 1; fi
  mpirun --allow-run-as-root --oversubscribe --mca btl_vader_single_copy_mechanism none -n 2 \
      "$usr/bin/unscatter" predict \
      "$root/model/demo.obj" --up z --size-mm 4 --spp 2 --threads 1 --quiet --out "$root/mpi"
  grep -q '"rank_busy_seconds"' "$root/mpi/report.json"
fi
man -l "$usr/share/man/man1/unscatter.1" > /dev/null 2>&1 || true
echo "package test: $(basename "$deb") installs and runs"
