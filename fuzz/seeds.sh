#!/usr/bin/env bash
# Seeds fuzz/corpus/{read,plan}/ with the example programs, their files separated by the byte
# 0xff as the targets read them (see src/sources.rs). Run from anywhere; safe to re-run.
set -euo pipefail
cd "$(dirname "$0")"
d=../examples/domains
for target in read plan; do
  mkdir -p "corpus/$target"
  while read -r name files; do
    out="corpus/$target/seed-$name"
    : > "$out"
    first=1
    for f in $files; do
      if [ "$first" = 0 ]; then printf '\377' >> "$out"; fi
      cat "$d/$f.spl" >> "$out"
      first=0
    done
  done <<'SETS'
exp1 g5 layout-right exp1
exp2 g5 layout-right exp2
exp3 g5 layout-left exp3
exp4 pr2 exp4
exp5 pr2 exp5
tidy g5 layout-right tidy
SETS
done
ls corpus/read corpus/plan
