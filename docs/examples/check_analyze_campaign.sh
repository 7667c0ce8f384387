#!/bin/sh
# check_analyze_campaign.sh POLYWEAR EXAMPLE CAMPAIGN.yaml WORK_DIR — the tables written by
# docs/examples/analyze_campaign.c must be byte for byte those of `polywear analyze`.
set -u
PW=$1
EX=$2
CAMPAIGN=$3
WORK=$4
rm -rf "$WORK"
mkdir -p "$WORK/cli" "$WORK/lib" || exit 1
"$PW" analyze "$CAMPAIGN" -o "$WORK/cli" --no-plots --quiet || { echo "FAIL polywear analyze"; exit 1; }
"$EX" "$CAMPAIGN" "$WORK/lib" || { echo "FAIL analyze_campaign"; exit 1; }
fail=0
n=0
for f in "$WORK"/cli/*.csv; do
    name=$(basename "$f")
    n=$((n + 1))
    if cmp "$f" "$WORK/lib/$name"; then
        echo "ok   $name"
    else
        echo "FAIL $name differs"
        fail=1
    fi
done
for f in "$WORK"/lib/*; do
    [ -f "$WORK/cli/$(basename "$f")" ] || { echo "FAIL $(basename "$f"): not written by polywear"; fail=1; }
done
[ "$n" -ge 4 ] || { echo "FAIL only $n tables"; fail=1; }
exit $fail
