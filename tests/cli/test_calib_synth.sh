#!/bin/sh
# test_calib_synth.sh — the calibration twin experiment through a synthesised campaign
# end to end: data-samples/calibration/synth-twin/run.sh runs `polywear synth` on
# the "true" vehicle (motor hanger kz x 0.90, frame mass x 1.07, primary kz x 1.10), `polywear
# peaks`, and `polywear calibrate` of the NOMINAL model; this test checks the recovered factors.
# Usage (ctest): sh test_calib_synth.sh POLYWEAR_BINARY SOURCE_DIR WORK_DIR     (about 20 s)
#
# Tolerances = 2 x the errors measured with guided wheelsets (docs/calibration.md,
# "Twin experiment through a synthesised campaign"): hanger -0.18 % (three seeds: -0.18..-0.29 %)
# -> 0.6 %; primary kz +3.5 % -> 7 %; frame mass -5.7 % -> 11.5 %. With wheelset lateral/yaw
# DOFs the committed case gives -0.18 %, +0.13 %, -8.4 % (three seeds: hanger
# -0.18..-0.30 %, kz +0.1..+4.9 %, mass -3.9..-12.8 %); they fit inside those tolerances.
# The frame mass is the poorly determined
# parameter (heavily damped bounce, see the doc): its uncalibrated error (-6.5 %) lies inside
# its tolerance, so for it only the bound is asserted; for the hanger (uncalibrated +11.1 %)
# and the primary kz (uncalibrated -9.1 %) the test also asserts that calibration reduced
# the error, and for all targets that the rms frequency error went down.
set -u
PW=$1
SRC=$2
WORK=$3
. "$SRC/tests/cli/lib.sh"
fresh_work_dir
DIR=$SRC/data-samples/calibration/synth-twin

checks=$((checks + 1))
if ! POLYWEAR=$PW sh "$DIR/run.sh" "$WORK" >"$WORK/run.out" 2>"$WORK/run.err"; then
    fail "run.sh failed: $(tail -c 800 "$WORK/run.err")"
    summary
    exit 1
fi
REP=$WORK/report.yaml

# factor NAME: the calibrated factor of parameter NAME from the report
factor() {
    awk -v n="\"$1\"" '
        /^parameters:/ { p = 1 } /^sensitivity:/ { p = 0 }
        p && $2 == "name:" { cur = $3 }
        p && $1 == "factor:" && cur == n { print $2 }' "$REP"
}
field() { awk -v k="$1:" '$1 == k { print $2; exit }' "$REP"; }

hz=$(factor motor_hanger_kz)
fm=$(factor frame_mass)
kz=$(factor primary_kz)
echo "test_calib_synth.sh: factors hanger $hz (0.90), frame mass $fm (1.07), primary kz $kz (1.10)"
holds "three factors in the report" "\"$hz\" != \"\" && \"$fm\" != \"\" && \"$kz\" != \"\""
holds "hanger kz factor within 0.6 % of 0.90" "($hz / 0.90 - 1)^2 <= 0.006^2"
holds "primary kz factor within 7 % of 1.10" "($kz / 1.10 - 1)^2 <= 0.07^2"
holds "frame mass factor within 11.5 % of 1.07" "($fm / 1.07 - 1)^2 <= 0.115^2"
# the nominal model (factor 1) is further off than the calibrated one
holds "hanger: calibrated error < uncalibrated" "($hz / 0.90 - 1)^2 < (1 / 0.90 - 1)^2"
holds "primary kz: calibrated error < uncalibrated" "($kz / 1.10 - 1)^2 < (1 / 1.10 - 1)^2"
before=$(field rms_relative_error_before_percent)
after=$(field rms_relative_error_after_percent)
holds "rms frequency error reduced ($before % -> $after %)" "$after < 0.8 * $before"
# identifiability: all three determined, well conditioned (2.9 measured)
rank=$(field rank)
cond=$(field condition_number)
holds "identifiability rank 3" "$rank == 3"
holds "condition number < 6" "$cond < 6"
# assignment: 12 peaks assigned (4 per run: frame bounce, frame pitch, motor bounce, pitch)
n_used=$(awk '/^targets:/ { t = 1 } /^parameters:/ { t = 0 } t && /after: \{frequency_hz/ { n++ } END { print n + 0 }' "$REP")
holds "12 assigned targets ($n_used)" "$n_used == 12"
# determinism: the committed peaks.csv is what this build produces
same_file "$WORK/peaks.csv" "$DIR/peaks.csv" "peaks.csv is the committed one"

summary
