#!/usr/bin/env bash
# Runs AMC's libFuzzer targets (test/fuzz) and reports what they did.
#   fuzz.sh run BIN SECONDS WORKDIR SEED...
#       fuzzes one target for SECONDS from its seeds; its corpus grows in
#       WORKDIR/corpus/NAME (kept between runs), an input that broke it lands
#       in WORKDIR/findings/NAME/, its log in WORKDIR/logs/NAME.log; one line
#       of figures on stdout and in WORKDIR/report.tsv. Exit 1 on a finding.
#   fuzz.sh all SECONDS WORKDIR TARGETS_FILE [NAME...]
#       every target of TARGETS_FILE (the build's fuzz_targets.txt; NAME...:
#       only those), as many at once as there are cores; then the table of
#       WORKDIR/report.tsv. Exit 1 if any target found something.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

say() { printf 'amc fuzz: %s\n' "$*" >&2; }

run_one() {
  local bin="$1" seconds="$2" work="$3"
  shift 3
  local name
  name="$(basename "$bin")"
  name="${name#fuzz_}"
  [ -x "$bin" ] || { say "$name: no executable $bin (build with AMC_FUZZ=ON first)"; return 2; }
  mkdir -p "$work/corpus/$name" "$work/findings/$name" "$work/logs"
  work="$(cd "$work" && pwd)"
  # The seeds join the corpus under names made of their paths (two folders may hold a system.toml).
  local seed
  for seed in "$@"; do
    local copy="$work/corpus/$name/seed_$(realpath --relative-to="$root" "$seed" | tr '/' '_')"
    [ -e "$copy" ] || cp "$seed" "$copy"
  done
  local tmp="$work/tmp/$name" log="$work/logs/$name.log" status=0
  rm -rf "$tmp"
  mkdir -p "$tmp"
  # From the source folder (seeds name shipped files relative to it); temporary files in tmp.
  # -timeout: an input slower than 20 s is a finding (-report_slow_units: only such a one is kept as slow;
  # libFuzzer's 10 s catches a fuzzer that merely waited on a busy machine); -rss_limit_mb: so is one that
  # needs 2 GiB.
  (cd "$root" && TMPDIR="$tmp" exec "$bin" -max_total_time="$seconds" -print_final_stats=1 -timeout=20 -report_slow_units=20 \
     -rss_limit_mb=2048 -artifact_prefix="$work/findings/$name/" "$work/corpus/$name") >"$log" 2>&1 &
  local pid=$!
  wait "$pid" || status=$?
  rm -rf "$tmp"
  rm -f /dev/shm/amc_fuzz_"$pid"_*
  local runs eps cov ft corpus findings
  runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
  eps="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)"
  cov="$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)"
  ft="$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)"
  corpus="$(find "$work/corpus/$name" -type f | wc -l)"
  findings="$(find "$work/findings/$name" -type f | wc -l)"
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$seconds" "${runs:-0}" "${eps:-0}" "${cov:-0}" "${ft:-0}" \
    "$corpus" "$findings" >>"$work/report.tsv"
  printf '%-22s %6s s %10s runs %7s/s  cov %5s  ft %6s  corpus %5s  findings %s\n' "$name" "$seconds" \
    "${runs:-0}" "${eps:-0}" "${cov:-0}" "${ft:-0}" "$corpus" "$findings"
  if [ "$status" -ne 0 ] || [ "$findings" -ne 0 ]; then
    say "$name: exit status $status, $findings input(s) in $work/findings/$name/; the log's end:"
    grep -B2 -A25 -m1 -E 'ERROR|fuzz property broken|deadly signal|runtime error' "$log" >&2 || tail -n 30 "$log" >&2
    return 1
  fi
}

run_all() {
  local seconds="$1" work="$2" list="$3"
  shift 3
  local only=" $* " jobs
  jobs="$(nproc 2>/dev/null || echo 2)"
  [ -f "$list" ] || { say "no target list $list (configure with AMC_FUZZ=ON)"; exit 2; }
  mkdir -p "$work"
  rm -f "$work/report.tsv"
  local names=() failed=0 name bin
  while read -r name bin seeds; do
    [ -n "$name" ] || continue
    [ "$only" = "  " ] || [[ "$only" == *" $name "* ]] || continue
    names+=("$name")
    # shellcheck disable=SC2086
    run_one "$bin" "$seconds" "$work" $seeds &
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || failed=1; done
  done <"$list"
  while [ "$(jobs -rp | wc -l)" -gt 0 ]; do wait -n || failed=1; done
  [ ${#names[@]} -gt 0 ] || { say "no target matches: $*"; exit 2; }
  say "${#names[@]} targets, $seconds s each; $work/report.tsv:"
  sort "$work/report.tsv" | awk -F'\t' 'BEGIN { printf "%-22s %8s %12s %9s %6s %7s %7s %8s\n", "target", "seconds", "runs", "runs/s", "cov", "ft", "corpus", "findings" }
    { printf "%-22s %8s %12s %9s %6s %7s %7s %8s\n", $1, $2, $3, $4, $5, $6, $7, $8 }' >&2
  return "$failed"
}

case "${1:-}" in
  run) shift; [ $# -ge 3 ] || { say "run BIN SECONDS WORKDIR SEED..."; exit 2; }; run_one "$@" ;;
  all) shift; [ $# -ge 3 ] || { say "all SECONDS WORKDIR TARGETS_FILE [NAME...]"; exit 2; }; run_all "$@" ;;
  *) sed -n '2,/^set -euo/s/^# \{0,1\}//p' "${BASH_SOURCE[0]}" | sed '$d'; exit 2 ;;
esac
