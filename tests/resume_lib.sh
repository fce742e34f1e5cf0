# Sourced by the resume tests (cli_resume.sh, cli_resume_path.sh, cli_resume_checkpoint.sh).
# same_results REF DIR: every result file of REF is in DIR with the same bytes, folders (frames/) included (run.json,
# the log and the PNGs excepted: dates, timings, matplotlib); prints how many were compared, or what differs (and
# returns 1).
same_results() {
  local n=0 f b m
  for f in "$1"/*; do
    b=$(basename "$f")
    case "$b" in run.json|log.crushprobe|*.png) continue ;; esac
    [ -e "$2/$b" ] || { echo "missing after resume: $b"; return 1; }
    if [ -d "$f" ]; then
      m=$(same_results "$f" "$2/$b") || { echo "$b/$m"; return 1; }
      n=$((n + m))
      continue
    fi
    cmp -s "$f" "$2/$b" || { echo "differs after resume: $b"; return 1; }
    n=$((n + 1))
  done
  echo "$n"
}
