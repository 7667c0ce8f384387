#!/bin/sh
# run.sh — the calibration twin experiment through a synthesised campaign, end to end
# (results in README.md here and docs/calibration.md):
#   1. build polywear (skipped when POLYWEAR names a binary),
#   2. polywear synth spec.yaml: the metro model with motor hanger kz x 0.90, frame mass
#      x 1.07, primary kz x 1.10, three station runs over a random track (about 15-20 s),
#   3. polywear peaks: Welch PSD peaks of the four channels,
#   4. polywear calibrate: the NOMINAL model's three parameters against those peaks,
#   5. the recovered factors against the truth.
# Usage: sh run.sh [SCRATCH_DIR]          (default /tmp/polywear-synth-twin)
#        POLYWEAR=/path/to/polywear sh run.sh [SCRATCH_DIR]
# Writes only into SCRATCH_DIR. Deterministic: the same spec gives the same bytes, so
# SCRATCH_DIR/peaks.csv equals the committed peaks.csv (checked below).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../../.." && pwd)
out=${1:-/tmp/polywear-synth-twin}
mkdir -p "$out"
out=$(cd "$out" && pwd)

if [ -z "${POLYWEAR:-}" ]; then
    cmake -S "$repo" -B "$out/build" -DCMAKE_BUILD_TYPE=Release >"$out/build.log"
    cmake --build "$out/build" -j2 --target polywear >>"$out/build.log"
    POLYWEAR="$out/build/tools/polywear"
fi

# 2. the synthesised campaign (campaign.yaml + run-s1/s2/s3.csv + sidecar)
"$POLYWEAR" synth "$here/spec.yaml" -o "$out/campaign"

# 3. PSD peaks: nperseg 2048 at 500 Hz = 0.244 Hz bins, about 30 Welch segments per run;
#    16..70 Hz (below 16 Hz the PSD has wheelbase-filter lobes of the track input, not modes);
#    8 dB prominence (keeps the modal peaks, drops the Welch scatter and the noise-only
#    lateral channel)
"$POLYWEAR" peaks "$out/campaign/campaign.yaml" -c bogie_z -c bogie_x -c bogie_y -c motor_z \
    --fmin 16 --fmax 70 --nperseg 2048 --prominence-db 8 -o "$out/peaks.csv"
if cmp -s "$out/peaks.csv" "$here/peaks.csv"; then
    echo "run.sh: peaks.csv identical to the committed one"
else
    echo "run.sh: note: peaks.csv differs from the committed one (other build or platform?)" >&2
fi

# 4. calibrate: calibration.yaml with its relative paths pointed at the repository model and
#    the fresh peaks
sed -e "s|^model: .*|model: $repo/data-samples/models/metro-lim.yaml|" \
    -e "s|^  file: peaks.csv|  file: $out/peaks.csv|" \
    "$here/calibration.yaml" >"$out/calibration.yaml"
"$POLYWEAR" calibrate "$out/calibration.yaml" -o "$out/calibrated-model.yaml" \
    --report "$out/report.yaml" --plot "$out/convergence.png"

# 5. recovered factors vs the truth, and the identifiability figures of the report
awk '
    /^parameters:/ { inpar = 1 }
    /^sensitivity:/ { inpar = 0 }
    inpar && /- name:/ { gsub(/[" ]/, "", $3); name = $3 }
    inpar && /^    factor:/ {
        t = (name == "motor_hanger_kz") ? 0.90 : (name == "frame_mass") ? 1.07 : 1.10
        printf "run.sh: %-16s true x %.2f  recovered x %.5f  error %+.2f %%\n", name, t, $2, 100 * ($2 / t - 1)
    }
    /^  singular_values:|^  condition_number:|^  sigma_ln_factor:|^  rms_relative_error/ { print "run.sh: " $0 }
' "$out/report.yaml"
echo "run.sh: outputs in $out (report.yaml, calibrated-model.yaml, convergence.png)"
