#!/usr/bin/env bash
# Memory over a long `generate` run: resident set size when sample 100 and sample 2,000 are
# done, and the peak, read from /proc every 0.2 s while the run goes. Small images at 1 spp, so the run is
# quick and what is measured is the pipeline's own memory (model, buffers, bookkeeping), not
# a render buffer.
#
#     cargo build --release && bash benches/dataset_memory.sh [COUNT]
set -euo pipefail
cd "$(dirname "$0")/.."
count="${1:-2000}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
printf 'width = 96\nheight = 54\nspp = 1\nmax_depth = 2\n' > "$out/tiny.toml"
target/release/dynadog generate --quiet --config "$out/tiny.toml" --count "$count" --out "$out/set" &
pid=$!
rss() { awk '/VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || echo 0; }
peak=0; gen_peak=0; at100=""; late=""; last=0
while kill -0 "$pid" 2>/dev/null; do
    n=$( (find "$out/set/labels" -name '*.json' 2>/dev/null || true) | wc -l)
    r=$(rss)
    [ "${r:-0}" -gt "$peak" ] && peak=$r
    if [ -z "$at100" ] && [ "$n" -ge 100 ]; then at100=$r; fi
    if [ -z "$late" ] && [ "$n" -ge $((count - 100)) ]; then late=$r; fi
    if [ "$n" -lt "$count" ] && [ "${r:-0}" -gt "$gen_peak" ]; then gen_peak=$r; fi
    [ "${r:-0}" -gt 0 ] && last=$r
    sleep 0.2
done
wait "$pid"
echo "samples: $count; RSS at sample 100: ${at100} kB, at sample $((count - 100)): ${late} kB; peak while generating: ${gen_peak} kB; peak with the final coco.json and contact sheet: ${peak} kB"
