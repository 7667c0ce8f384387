#!/bin/sh
# mitigation-study.sh — what the model says about the paper's mitigation (motor-suspension
# vertical stiffness +150 % raises the motor frequency by about 22.5 %; docs/design.md §7).
#
# In metro-lim.yaml the hanger bushings are the only compliance of the motor suspension, so
# kz x 2.5 gives +45 % (docs/modes.md). Here a compliance in series with the bushings (the
# beam on the axle boxes, the bushing seats) is added as series_kz = r x 2.774e7 N/m, the
# bushing kz is re-calibrated so that the motor bounce stays at Table 1's 41.7 Hz
# (polywear calibrate, one parameter), and then only the bushing is stiffened by 150 %.
#
# Usage: sh data-samples/calibration/mitigation-study.sh POLYWEAR [WORK_DIR] [R ...]
# Prints: r, series_kz, calibrated kz, ks/kz, motor bounce after kz x 2.5, gain [%].
set -eu
PW=$1
WORK=${2:-./mitigation-work}
shift; [ $# -gt 0 ] && shift
RS=${*:-"1.25 1.5 2 2.5 2.6 3 5 1000"}
HERE=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$WORK"
cat > "$WORK/calib.yaml" <<YAML
model: variant.yaml
parameters:
  - {path: elements.motor_hanger.kz, bounds: [0.2, 20]}
targets:
  - {frequency_hz: 41.7, mode: motor_1.bounce}
optimizer: {global: none, local: LN_BOBYQA}
YAML
printf 'r,series_kz_n_per_m,hanger_kz_n_per_m,ks_over_kz,motor_bounce_hz,gain_percent\n'
for r in $RS; do
    ks=$(awk -v r="$r" 'BEGIN { printf "%.10g", r * 2.774e7 }')
    sed "s|^    kz: 2.774e7 .*|    kz: 2.774e7\n    series_kz: $ks|" "$HERE/../models/metro-lim.yaml" \
        > "$WORK/variant.yaml"
    "$PW" calibrate "$WORK/calib.yaml" --report "$WORK/report.yaml" --quiet
    kz=$(awk '/^    calibrated:/ { print $2; exit }' "$WORK/report.yaml")
    k2=$(awk -v k="$kz" 'BEGIN { printf "%.17g", 2.5 * k }')
    f=$("$PW" modes "$WORK/variant.yaml" --undamped --set "elements.motor_hanger.kz=$k2" |
        awk -F, '/motor_1\+motor_2\.bounce/ { print $2; exit }')
    awk -v r="$r" -v ks="$ks" -v kz="$kz" -v f="$f" \
        'BEGIN { printf "%s,%s,%.6g,%.4g,%.6g,%.4g\n", r, ks, kz, ks / kz, f, 100 * (f / 41.7 - 1) }'
done
