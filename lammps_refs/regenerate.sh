#!/bin/sh
# Regenerate every LAMMPS reference in lammps_refs/<case>/: runs lmp on in.<case>, keeps the unedited log
# (log.<case>), extracts the thermo table at full precision (ref.txt: a header line, then %.17g rows) and
# writes PROVENANCE. References change only through this script. Usage: lammps_refs/regenerate.sh
set -eu
here=$(cd "$(dirname "$0")" && pwd)
commit=$(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)
for dir in "$here"/*/; do
  case=$(basename "$dir")
  [ -f "$dir/in.$case" ] || continue
  (cd "$dir" && lmp -in "in.$case" -log "log.$case" -screen none -nocite)
  awk '/^ *Step /{on=1; sub(/^ +/, ""); print; next} /^Loop time/{on=0} on{sub(/^ +/, ""); print}' \
    "$dir/log.$case" > "$dir/ref.txt"
  {
    echo "case: $case"
    echo "engine: $(head -n 1 "$dir/log.$case")  (Debian package $(dpkg-query -W -f='${Version}' lammps 2>/dev/null || echo '?'))"
    echo "command: cd lammps_refs/$case && lmp -in in.$case -log log.$case -screen none -nocite"
    echo "extracted: ref.txt = thermo rows of log.$case (format %.17g), by lammps_refs/regenerate.sh"
    echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
    echo "crushprobe commit: $commit"
  } > "$dir/PROVENANCE"
  echo "$case: $(($(wc -l < "$dir/ref.txt") - 1)) rows"
done
