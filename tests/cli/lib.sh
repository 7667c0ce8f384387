# lib.sh — helpers shared by the command-line test scripts (tests/cli/test_*.sh).
#
# Sourced, never run on its own: a script sets its arguments, then sources this file:
#     PW=$1        # the polywear binary
#     SRC=$2       # the source tree
#     WORK=$3      # a scratch folder of its own
#     . "$SRC/tests/cli/lib.sh"
# (ctest runs every test as `sh test_X.sh POLYWEAR_BINARY SOURCE_DIR WORK_DIR`, see
# tests/CMakeLists.txt.) The name does not match the glob tests/cli/test_*.sh, so CMake does not
# take this file for a test of its own. POSIX sh only (dash is /bin/sh on Debian): no `local`,
# no arrays, no [[ ]]; the helpers' own variables start with _pw_ so that they do not clobber the
# script's variables (in sh every variable is global).
#
# Counting. $checks counts the checks made and $fails those that did not hold. Every assertion
# helper below (expect, contains, lacks, same_file, same_text, absent, present, near, within,
# holds, check, no_temporaries, only, ok, bad) adds exactly 1 to $checks, and 1 to $fails (through
# `fail`) when its assertion does not hold. A script that asserts something inline counts it
# itself, then reports a failure with `fail`:
#     checks=$((checks + 1))
#     [ -s x.csv ] || fail "x.csv missing"
# Return status: an assertion helper returns 0 when its assertion holds and 1 when it does not, so
# that dependent checks can be chained (`expect 0 ... && contains out.txt ...`); no helper exits
# the script except fresh_work_dir on a folder it cannot make. Failures are reported on stderr as
# `test_X.sh: FAIL: MESSAGE`; passing checks print nothing (except `ok`, which logs one).
# `summary`, the script's last command, prints the counts and gives the script's exit status.

set -u

checks=0
fails=0
# The script's name for the messages: $0 is the script (a sourced file does not change $0).
PW_TEST_NAME=${0##*/}

# ---- setup -----------------------------------------------------------------------------------

# fresh_work_dir: empty the script's scratch folder $WORK (rm -rf, then mkdir -p), make it the
# current directory and set WORK to its absolute path (the scripts write relative names there).
# A relative path in PW, BIN (the binary) or SRC is made absolute first, so that it still names
# the same file after the cd. Exits the script with 1 when WORK is empty or the folder cannot be
# made or entered. Counts nothing.
fresh_work_dir() {
    if [ -z "${WORK:-}" ]; then
        echo "$PW_TEST_NAME: usage: sh $PW_TEST_NAME POLYWEAR_BINARY SOURCE_DIR WORK_DIR" >&2
        exit 1
    fi
    case ${PW:-/} in /*) ;; */*) PW=$(pwd)/$PW ;; esac    # a bare name is looked up in PATH
    case ${BIN:-/} in /*) ;; */*) BIN=$(pwd)/$BIN ;; esac
    case ${SRC:-/} in /*) ;; *) SRC=$(pwd)/$SRC ;; esac
    rm -rf "$WORK"
    mkdir -p "$WORK" || exit 1
    cd "$WORK" || exit 1
    WORK=$(pwd)
}

# ---- counting and reporting ------------------------------------------------------------------

# fail MESSAGE...: record a failed check (adds 1 to $fails, NOT to $checks: the caller counted
# the check) and print `test_X.sh: FAIL: MESSAGE` on stderr. Returns 0 (so that
# `cond || fail ...` does not leave a failing status behind).
fail() {
    fails=$((fails + 1))
    echo "$PW_TEST_NAME: FAIL: $*" >&2
}

# ok DESCRIPTION...: count a check that held (adds 1 to $checks) and log `ok   DESCRIPTION` on
# stdout. Returns 0.
ok() {
    checks=$((checks + 1))
    echo "ok   $*"
}

# bad DESCRIPTION...: count a check that did not hold (adds 1 to $checks and, through fail, 1 to
# $fails). Returns 1.
bad() {
    checks=$((checks + 1))
    fail "$*"
    return 1
}

# summary: print `test_X.sh: N checks, F failed` on stderr; returns 0 when no check failed and
# at least one check was made (a script that checked nothing has not tested anything), else 1.
# Call it as the script's last command: its status is the script's exit status.
summary() {
    echo "$PW_TEST_NAME: $checks checks, $fails failed" >&2
    [ "$fails" -eq 0 ] && [ "$checks" -gt 0 ]
}

# ---- assertions ------------------------------------------------------------------------------

# expect CODE DESCRIPTION -- COMMAND...: run COMMAND with stdout to out.txt and stderr to err.txt
# (in the current folder) and check that it exits with CODE. On failure the message shows the
# exit status and the first 600 bytes of err.txt. One check; returns 0 when the exit status is
# CODE, else 1.
expect() {
    _pw_want=$1
    _pw_what=$2
    checks=$((checks + 1))
    if [ "${3-}" != "--" ]; then
        fail "$_pw_what: expect CODE DESCRIPTION -- COMMAND...: no '--'"
        return 1
    fi
    shift 3
    "$@" >out.txt 2>err.txt
    _pw_got=$?
    if [ "$_pw_got" -ne "$_pw_want" ]; then
        fail "$_pw_what: exit $_pw_got, want $_pw_want; stderr: $(head -c 600 err.txt)"
        return 1
    fi
    return 0
}

# contains FILE PATTERN DESCRIPTION: FILE has a line matching the basic regular expression
# PATTERN (grep -e). One check; returns 0 when it does, else 1.
contains() {
    checks=$((checks + 1))
    grep -q -e "$2" "$1" && return 0
    fail "$3: '$2' not in $1: $(head -c 600 "$1" 2>/dev/null)"
    return 1
}

# lacks FILE PATTERN DESCRIPTION: no line of FILE matches PATTERN (grep -e). One check; returns
# 0 when none does, else 1.
lacks() {
    checks=$((checks + 1))
    ! grep -q -e "$2" "$1" && return 0
    fail "$3: '$2' in $1: $(head -c 600 "$1")"
    return 1
}

# same_file FILE1 FILE2 DESCRIPTION: the two files are byte-identical (cmp: the same numbers to
# the last digit). One check; returns 0 when they are, else 1.
same_file() {
    checks=$((checks + 1))
    cmp -s "$1" "$2" && return 0
    fail "$3: $1 and $2 differ: $(diff "$1" "$2" 2>&1 | head -4)"
    return 1
}

# same_text FILE TEXT DESCRIPTION: the content of FILE is TEXT ($(cat FILE) = TEXT: trailing
# newlines ignored). One check; returns 0 when it is, else 1 (also when FILE does not exist).
same_text() {
    checks=$((checks + 1))
    [ "$(cat "$1" 2>/dev/null)" = "$2" ] && return 0
    fail "$3: $1 is '$(head -c 200 "$1" 2>/dev/null)'"
    return 1
}

# absent FILE DESCRIPTION: FILE does not exist (as anything: file, folder, link). One check;
# returns 0 when it does not, else 1.
absent() {
    checks=$((checks + 1))
    [ ! -e "$1" ] && return 0
    fail "$2: $1 exists"
    return 1
}

# present FILE DESCRIPTION: FILE exists and is not empty. One check; returns 0 when so, else 1.
present() {
    checks=$((checks + 1))
    [ -s "$1" ] && return 0
    fail "$2: $1 missing or empty"
    return 1
}

# is_near GOT REF RTOL ATOL: a predicate, counts nothing: 0 when GOT is not empty and
# |GOT - REF| <= RTOL |REF| + ATOL (the PW_CHECK_TOL rule of tests/pw_check.h), else 1. For use
# inside `check` or a condition.
is_near() {
    awk -v g="$1" -v r="$2" -v rt="$3" -v at="$4" 'BEGIN {
        d = g - r; if (d < 0) d = -d; m = r < 0 ? -r : r;
        exit !(g != "" && d <= rt * m + at) }'
}

# near GOT REF RTOL ATOL DESCRIPTION: is_near GOT REF RTOL ATOL (an empty GOT fails). One
# check; returns 0 when it holds, else 1.
near() {
    checks=$((checks + 1))
    is_near "$1" "$2" "$3" "$4" && return 0
    fail "$5: got '$1', want $2 (rtol $3, atol $4)"
    return 1
}

# within GOT WANT ATOL DESCRIPTION: |GOT - WANT| <= ATOL, an absolute tolerance (is_near with
# RTOL 0; an empty GOT fails). One check; returns 0 when it holds, else 1.
within() {
    checks=$((checks + 1))
    is_near "$1" "$2" 0 "$3" && return 0
    fail "$4: got '$1', want $2 +- $3"
    return 1
}

# holds DESCRIPTION AWK-CONDITION: the awk expression (numbers already substituted by the
# caller, e.g. "$rank == 3") is true in awk's BEGIN block. One check; returns 0 when it is,
# else 1.
holds() {
    checks=$((checks + 1))
    awk "BEGIN { exit !($2) }" && return 0
    fail "$1 ($2)"
    return 1
}

# check DESCRIPTION COMMAND...: COMMAND (run as it is, output not redirected) exits 0, e.g.
# `check "output written" [ -s out.yaml ]` or `check "fs ~ 200" is_near "$fs" 200 0 0.05`.
# One check; returns 0 when COMMAND succeeded, else 1.
check() {
    _pw_what=$1
    shift
    checks=$((checks + 1))
    "$@" && return 0
    fail "$_pw_what"
    return 1
}

# no_temporaries FOLDER DESCRIPTION: FOLDER holds no temporary of the output group (docs/
# outputs.md): no '*.tmp-*', '*.old-*', nor a hidden '.*.png.*' / '.*.svg.*' plot temporary.
# One check; returns 0 when there is none, else 1.
no_temporaries() {
    checks=$((checks + 1))
    # shellcheck disable=SC2010 # the names are ours (no newlines); ls -a shows the hidden ones
    _pw_left=$(ls -a "$1" | grep -e '\.tmp-' -e '\.old-' -e '^\..*\.png\.' -e '^\..*\.svg\.' |
        head -3)
    [ -z "$_pw_left" ] && return 0
    fail "$2: temporaries left in $1: $_pw_left"
    return 1
}

# only FOLDER "NAMES..." DESCRIPTION: FOLDER holds exactly the entries NAMES (blank-separated,
# any order; hidden entries count, . and .. do not). One check; returns 0 when so, else 1.
only() {
    checks=$((checks + 1))
    # shellcheck disable=SC2012 # the names are ours (no newlines)
    _pw_got=$(ls -A "$1" | sort | tr '\n' ' ')
    # shellcheck disable=SC2086 # NAMES is split on purpose
    _pw_want=$(printf '%s\n' $2 | sort | tr '\n' ' ')
    [ "$_pw_got" = "$_pw_want" ] && return 0
    fail "$3: $1 holds '$_pw_got', want '$_pw_want'"
    return 1
}

# ---- reading outputs (count nothing) ---------------------------------------------------------

# col FILE NAME: prints the 1-based number of the column NAME in FILE's CSV header (nothing when
# there is no such column).
col() {
    head -1 "$1" | tr ',' '\n' | grep -n -x -e "$2" | cut -d: -f1
}

# cell FILE ROW NAME: prints the value in column NAME of data row ROW (1 = the first row after
# the header) of the CSV FILE (nothing when there is no such row or column).
cell() {
    _pw_c=$(col "$1" "$3")
    awk -F, -v r=$(($2 + 1)) -v c="$_pw_c" 'c != "" && NR == r { print $c }' "$1"
}

# is_png FILE: a predicate, counts nothing: 0 when FILE starts with the PNG signature
# (\211 P N G), else 1.
is_png() {
    [ "$(head -c 4 "$1" 2>/dev/null | od -An -c | tr -d ' \n')" = '211PNG' ]
}

# ---- independent references ------------------------------------------------------------------

# wz_ref A F K: prints Sperling's ride index of a pure sine of amplitude A [m/s^2] at F [Hz],
# Wz = (100 A B(F))^0.3 with the vertical weighting B_v(f) of docs/ride.md scaled by K (K = 1:
# vertical, K = 1.25: lateral, B_l = 1.25 B_v), printed with %.10g.
wz_ref() {
    awk -v a="$1" -v f="$2" -v k="$3" 'BEGIN {
        f2 = f * f; num = 1.911 * f2 + (0.25 * f2) ^ 2;
        den = (1 - 0.277 * f2) ^ 2 + (1.563 * f - 0.0368 * f2 * f) ^ 2;
        b = k * 0.588 * sqrt(num / den); printf "%.10g", (100 * a * b) ^ 0.3 }'
}
