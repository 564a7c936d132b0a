#!/usr/bin/env bash
# One ten-minute campaign of one target, as recorded in README.md:
#   fuzz/run.sh TARGET [SECONDS]
# nice'd, one job, libFuzzer's final statistics printed; the log goes to fuzz/logs/TARGET.log.
set -euo pipefail
cd "$(dirname "$0")"
target=$1
secs=${2:-600}
case $target in
  read | plan) args=(-max_len=4096 -dict=dict/spl.dict) ;;
  plan_gen) args=(-max_len=4096 -len_control=0) ;;
  ipc) args=(-max_len=8192 -dict=dict/ipc.dict) ;;
  *) echo "unknown target $target (read, plan, plan_gen, ipc)" >&2; exit 2 ;;
esac
[ -d corpus/read ] || ./seeds.sh >/dev/null
mkdir -p "corpus/$target" logs
nice -n 10 cargo +nightly fuzz run "$target" "corpus/$target" -- \
  -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "${args[@]}" \
  2>&1 | tee "logs/$target.log" | grep -E '^(stat::|Done|==|SUMMARY)|panicked|Test unit written|ERROR'
