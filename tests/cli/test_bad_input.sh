#!/bin/sh
# test_bad_input.sh POLYWEAR SOURCE_DIR WORK_DIR — run `polywear info` (or the command the case
# names) on every case of the bad-input corpus (tests/bad-input/<case>.{csv,yaml} +
# <case>.expect) and check the exit code and that stderr contains the expected
# "FILE:LINE:COL: error: ..." text.
#
# <case>.expect holds lines KEY=VALUE: cmd= (optional: command instead of info, e.g.
# roughness for wheel profiles), args= (extra options), exit= (expected exit code),
# stderr= (substring of stderr), input= (optional: input file instead of <case>.csv/.yaml).
set -u
BIN=$1
SRC=$2
WORK=$3
. "$SRC/tests/cli/lib.sh"
fresh_work_dir
DIR=$SRC/tests/bad-input
for exp in "$DIR"/*.expect; do
    case=$(basename "$exp" .expect)
    cmd=$(sed -n 's/^cmd=//p' "$exp")
    args=$(sed -n 's/^args=//p' "$exp")
    want_exit=$(sed -n 's/^exit=//p' "$exp")
    want_err=$(sed -n 's/^stderr=//p' "$exp")
    input=$(sed -n 's/^input=//p' "$exp")
    if [ -z "$input" ]; then
        if [ -f "$DIR/$case.yaml" ]; then input=$case.yaml; else input=$case.csv; fi
    fi
    checks=$((checks + 1))
    # Run inside the corpus folder so that messages carry the bare file name.
    # shellcheck disable=SC2086
    (cd "$DIR" && "$BIN" "${cmd:-info}" $args "$input") >"$WORK/$case.out" 2>"$WORK/$case.err"
    got_exit=$?
    if [ "$got_exit" != "$want_exit" ]; then
        fail "$case: exit $got_exit, want $want_exit; stderr:"
        sed 's/^/    /' "$WORK/$case.err" >&2
        continue
    fi
    if ! grep -F -q -- "polywear: $want_err" "$WORK/$case.err"; then
        fail "$case: stderr lacks 'polywear: $want_err'; got:"
        sed 's/^/    /' "$WORK/$case.err" >&2
        continue
    fi
    if [ -s "$WORK/$case.out" ]; then
        fail "$case: numbers on stdout despite the error:"
        head -5 "$WORK/$case.out" | sed 's/^/    /' >&2
        continue
    fi
    echo "ok   $case (exit $got_exit)"
done
summary
