#!/usr/bin/env bash
# Speed of the admissible-map sweep (sweeps/admissible.toml, 10^6 points): points per second on
# 1 and 2 threads, and the sweep machinery's overhead against `drtk map` of the same grid on one
# thread (the same evaluations, without specs, chunks, files or merging).
#   scripts/bench-sweep.sh [SPEC]      (results under out/bench-sweep/)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
cargo build --release -q
drtk=target/release/drtk
spec=${1:-sweeps/admissible.toml}
out=out/bench-sweep
rm -rf "$out"
mkdir -p "$out"
secs() { local s; s=$(date +%s.%N); "$@" >/dev/null; echo "$(date +%s.%N) - $s" | bc -l; }
t1=$(secs $drtk sweep run "$spec" --out "$out/t1" --threads 1 --quiet)
t2=$(secs $drtk sweep run "$spec" --out "$out/t2" --threads 2 --quiet)
$drtk sweep merge "$out/t1" >/dev/null
$drtk sweep merge "$out/t2" >/dev/null
cmp "$out/t1/results.csv" "$out/t2/results.csv"
points=$(($(wc -l < "$out/t1/results.csv") - 1))
if [ "$spec" = sweeps/admissible.toml ]; then
  tm=$(RAYON_NUM_THREADS=1 secs $drtk map --m 1.861 --c 2.495 --k 355.6 --h 0.002:0.05:40 \
    --zeta-bar 0.05:1.0:25 --wd 0.5:100:1000 --band 0,50.26 --floor-factor 5 --out "$out/map.csv")
else
  tm=""
fi
printf 'points %d\n1 thread  %.2f s  %.0f points/s\n2 threads %.2f s  %.0f points/s  speed-up %.2f\n' \
  "$points" "$t1" "$(echo "$points / $t1" | bc -l)" "$t2" "$(echo "$points / $t2" | bc -l)" \
  "$(echo "$t1 / $t2" | bc -l)"
if [ -n "$tm" ]; then
  printf 'drtk map, 1 thread %.2f s: sweep overhead %.1f %%\n' "$tm" "$(echo "100 * ($t1 / $tm - 1)" | bc -l)"
fi
