#!/bin/sh
# A damaged metrics.csv or config.txt (docs/reliability.md "Files"): `train --resume` and
# `slim` refuse a damaged metrics.csv (no header, a short row, a NaN or negative step,
# success > 1, a NUL byte, non-UTF-8, a 1 MB line, a symlink to /dev/zero) in one line
# naming the file, and leave it as it was; `report` refuses a config.txt with an unknown
# task or agent, a NaN lr, a garbage or overflowing seed, a duplicate key, a NUL byte or a
# truncated line, in one line naming the file and the line.
#   tests/cli/run_text_damage_test.sh LOADKIT WORKDIR
set -eu
. "$(dirname "$0")/small_run.sh"
one_line() {  # $1: what; $2: stderr file; $3: text the line must hold
  test "$(wc -l < "$2")" -eq 1 || { echo "$1: not one line:"; cat "$2"; exit 1; }
  grep -q "$3" "$2" || { echo "$1: does not say '$3':"; cat "$2"; exit 1; }
}
n=0
metrics_case() {  # $1: name; stdin: the damaged metrics.csv
  n=$((n + 1))
  rm -rf "m$n"
  cp -r run "m$n"
  cat > "m$n/metrics.csv"
  cp "m$n/metrics.csv" "m$n.before"
  if timeout 60 "$L" train --resume "m$n" --steps 700 --quiet > /dev/null 2> "m$n.err"; then
    echo "$1: resume accepted"; exit 1
  fi
  one_line "$1 (resume)" "m$n.err" "metrics.csv"
  cmp "m$n/metrics.csv" "m$n.before"
  if timeout 60 "$L" slim "m$n" --out "m$n.slim" > /dev/null 2> "m$n.err"; then
    echo "$1: slim accepted"; exit 1
  fi
  one_line "$1 (slim)" "m$n.err" "metrics.csv"
}
header=$(head -1 run/metrics.csv)
row=$(sed -n 2p run/metrics.csv)
rest=${row#*,}
tail -n +2 run/metrics.csv | metrics_case "no header"
{ echo "$header"; echo "300,0.5"; } | metrics_case "short row"
{ echo "$header"; echo "nan,$rest"; } | metrics_case "NaN step"
{ echo "$header"; echo "-300,$rest"; } | metrics_case "negative step"
{ echo "$header"; echo "300,1.5,${rest#*,}"; } | metrics_case "success over 1"
{ echo "$header"; printf '300,0\000.5,%s\n' "${rest#*,}"; } | metrics_case "NUL byte"
{ echo "$header"; printf '300,0.5,\377\376,%s\n' "${rest#*,*,}"; } | metrics_case "non-UTF-8"
{ echo "$header"; head -c 1048576 /dev/zero | tr '\0' '1'; echo; } | metrics_case "1 MB line"
# a symlink to /dev/zero is refused at once, not read until memory runs out
rm -rf z
cp -r run z
rm z/metrics.csv
ln -s /dev/zero z/metrics.csv
if timeout 60 "$L" train --resume z --steps 700 --quiet > /dev/null 2> z.err; then
  echo "/dev/zero: accepted"; exit 1
fi
one_line "/dev/zero" z.err "not a regular file"

config_case() {  # $1: name; stdin: the damaged config.txt; $2: text of the refusal
  n=$((n + 1))
  rm -rf "r$n"
  mkdir -p "r$n/run"
  cp run/metrics.csv "r$n/run/"
  cat > "r$n/run/config.txt"
  if "$L" report "r$n" --out "r$n.out" > /dev/null 2> "r$n.err"; then
    echo "$1: report accepted"; exit 1
  fi
  one_line "$1 (report)" "r$n.err" "$2"
}
sed 's/^task .*/task make-coffee/' run/config.txt | config_case "unknown task" "config.txt:1: field 'task'"
sed 's/^agent .*/agent loud/' run/config.txt | config_case "unknown agent" "field 'agent'"
sed 's/^lr .*/lr nan/' run/config.txt | config_case "NaN lr" "field 'lr'"
sed 's/^seed .*/seed 7x/' run/config.txt | config_case "garbage seed" "field 'seed'"
sed 's/^seed .*/seed 18446744073709551616/' run/config.txt | config_case "overflowing seed" "field 'seed'"
{ cat run/config.txt; echo "task fill-cup"; } | config_case "duplicate key" "duplicate key 'task'"
{ printf 'task fill\000-cup\n'; tail -n +2 run/config.txt; } | config_case "NUL byte" "NUL byte"
{ cat run/config.txt; printf 'seed 3'; } | config_case "truncated line" "no newline"
# the undamaged run reports
"$L" report run --out report.out > /dev/null
echo text-damage-ok
