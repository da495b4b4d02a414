#!/bin/sh
# Peak memory of every estimator at 256×256 with 16 and 256 spp (it must not grow with spp), and of edge,
# reparam and hybrid on the 5M-edge tree (must stay within 4 GB). Each render is its own process, so its
# peak resident set (run.json's peak_rss_mb) is its own. Writes results/bench/memory.csv; about 10 minutes on
# 2 cores. Usage: bench/memory.sh [build/visgrad]
set -eu
cd "$(dirname "$0")/.."
exe=${1:-build/visgrad}
out=results/bench
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
field() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }
echo "scene,estimator,size,spp,peak_rss_mb,time_s" > "$tmp/memory.csv"
run() {  # scene param estimator size spp
  if [ "$3" = none ]; then set -- "$1" "" "$3" "$4" "$5"; fi
  "$exe" render "experiments/scenes/$1" ${2:+--param "$2"} --estimator "$3" --size "$4" --spp "$5" --quiet \
    --out "$tmp/run" > /dev/null
  echo "$1,$3,$4,$5,$(field "$tmp/run/run.json" peak_rss_mb),$(field "$tmp/run/run.json" time_s)" \
    | tee -a "$tmp/memory.csv"
}
for est in none naive fd reparam edge hybrid; do
  for spp in 16 256; do run shadow.json occluder.translate.x "$est" 256x256 "$spp"; done
done
for est in reparam edge hybrid; do run fig10_tree.json tree.translate.x "$est" 64x64 4; done
mv "$tmp/memory.csv" "$out/memory.csv"
echo "wrote $out/memory.csv"
