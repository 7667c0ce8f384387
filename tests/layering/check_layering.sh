#!/bin/sh
# check_layering.sh CMAKE BUILD_DIR "DOWN_TARGETS" "UP_TARGET:HEADER ..."
# Every "down" probe must compile; every "up" probe must fail, and the compiler must say that
# its header was not found (so a probe that fails for another reason does not pass).
set -u
cmake=$1 build=$2 down=$3 up=$4
down=$(echo "$down" | tr ';' ' ')
up=$(echo "$up" | tr ';' ' ')
fail=0
log=$build/tests/layering/check.log
if ! "$cmake" --build "$build" --parallel 2 --target $down >"$log" 2>&1; then
    cat "$log" >&2
    echo "FAIL: a module cannot compile with the headers of the modules below it" >&2
    exit 1
fi
# All "up" probes in one build that keeps going after errors (make -k / ninja -k 0); each
# probe's source must then show its own "not found" error in the log.
targets=""
for pair in $up; do targets="$targets ${pair%%:*}"; done
keep=-k
grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja' "$build/CMakeCache.txt" && keep="-k 0"
if "$cmake" --build "$build" --parallel 2 --target $targets -- $keep >"$log" 2>&1; then
    echo "FAIL: the up probes compiled: headers are visible to modules below them" >&2
    exit 1
fi
for pair in $up; do
    target=${pair%%:*} header=${pair#*:}
    if ! grep -q "$target\.c:.*polywear/$header: No such file" "$log"; then
        echo "FAIL: $target did not fail on a missing polywear/$header" >&2
        fail=1
    fi
done
[ "$fail" -eq 0 ] || cat "$log" >&2
[ "$fail" -eq 0 ] && echo "layering: $(echo $down | wc -w) down probes compile, $(echo $up | wc -w) up probes refused"
exit "$fail"
