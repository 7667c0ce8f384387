#!/bin/sh
# test_roughness.sh — command-line tests of `polywear roughness`.
# Usage (ctest): sh test_roughness.sh POLYWEAR_BINARY SOURCE_DIR WORK_DIR
#
# Profiles are generated here with awk (known polygon orders, amplitudes and phases); the
# numbers in the output are compared with those, and the sample wheels of
# data-samples/wheels/ must give their documented polygon orders.
set -u
PW=$1
SRC=$2
WORK=$3
. "$SRC/tests/cli/lib.sh"
fresh_work_dir

# near_row FILE ROWKEY COLUMN WANT TOL DESCRIPTION: the value of COLUMN (1-based) in the CSV row
# whose first field is ROWKEY is within TOL of WANT (one check; a missing row fails).
near_row() {
    within "$(awk -F, -v k="$2" -v c="$3" 'NR > 1 && $1 == k { print $c; exit }' "$1")" "$4" "$5" \
        "$6 (row $2, column $3 of $1)"
}

# ---- inputs ---------------------------------------------------------------------------------
# poly.csv: 0.5 deg grid (open), 9th order 0.0873 mm at phase -2.1 rad, 4th 0.0371 mm at 1.234,
# 1st 0.0123 mm at 0.3, offset 0.00456 mm.
awk 'BEGIN { pi = 3.14159265358979323846; print "angle_deg,deviation_mm";
    for (i = 0; i < 720; i++) { a = i * 0.5; t = a * pi / 180;
        r = 0.00456 + 0.0873 * cos(9 * t + 2.1) + 0.0371 * cos(4 * t - 1.234) + 0.0123 * cos(t - 0.3);
        printf "%.4f,%.12f\n", a, r } }' >poly.csv
# poly_um_closed.csv: the same in micrometres, closed (360 deg repeats 0 deg).
awk -F, 'NR == 1 { print "angle_deg,deviation_um"; next } { printf "%s,%.9f\n", $1, $2 * 1000 }
    NR == 2 { first = $2 * 1000 } END { printf "360.0000,%.9f\n", first }' poly.csv >poly_um_closed.csv
# not_closed.csv: closed at 360 deg but 20 um off the first point: error on line 722, col 2.
awk -F, '{ print } NR == 2 { first = $2 } END { printf "360.0000,%.12f\n", first + 0.020 }' \
    poly.csv >not_closed.csv
# wrongcols.csv: no recognised deviation column.
printf 'angle_deg,radius_mm\n0,1\n90,2\n180,1\n270,2\n' >wrongcols.csv
# backwards.csv: angle not increasing on line 5 (header line 1).
awk -F, 'NR == 5 { print "1.0000," $2; next } { print }' poly.csv >backwards.csv

# ---- help, version, usage errors ------------------------------------------------------------
expect 0 "--help" -- "$PW" roughness --help && contains out.txt "Usage: polywear roughness" "--help"
contains out.txt "\-\-wheel-diameter" "--help lists --wheel-diameter"
expect 0 "--version" -- "$PW" roughness --version && contains out.txt "polywear 0" "--version"
expect 64 "no operand" -- "$PW" roughness --wheel-diameter 0.73
expect 64 "no diameter" -- "$PW" roughness poly.csv
contains err.txt "wheel-diameter" "missing diameter is named"
expect 64 "diameter out of range" -- "$PW" roughness poly.csv --wheel-diameter 7
expect 64 "unknown option" -- "$PW" roughness poly.csv --wheel-diameter 0.73 --bogus
expect 64 "bad number" -- "$PW" roughness poly.csv --wheel-diameter 0.7x
expect 66 "missing input" -- "$PW" roughness nonexistent.csv --wheel-diameter 0.73

# ---- exact recovery -------------------------------------------------------------------------
expect 0 "order table" -- "$PW" roughness poly.csv --wheel-diameter 0.7342 -o orders.csv \
    --bands bands.csv --max-order 60
contains orders.csv "^order,wavelength_m,amplitude_m,level_db,level_rms_db" "order header"
near_row orders.csv 9 3 8.73e-05 1e-12 "order 9 amplitude [m]"
near_row orders.csv 4 3 3.71e-05 1e-12 "order 4 amplitude [m]"
near_row orders.csv 1 3 1.23e-05 1e-12 "order 1 amplitude [m]"
near_row orders.csv 9 2 0.256284147 1e-8 "order 9 wavelength pi D / 9"
near_row orders.csv 9 4 38.82 0.01 "order 9 level 20 log10(87.3) dB"
near_row orders.csv 9 5 35.81 0.01 "order 9 rms level 3.01 dB lower"
near_row orders.csv 9 8 -2.1 1e-9 "order 9 phase"
near_row orders.csv 5 3 0 1e-15 "order 5 absent"
checks=$((checks + 1))
[ "$(wc -l <orders.csv)" -eq 61 ] || fail "60 orders + header, got $(wc -l <orders.csv) lines"
contains orders.csv.yaml "level_db: \"peak amplitude" "sidecar says peak"
contains orders.csv.yaml "wheel_diameter_m: 0.7342" "sidecar diameter"
contains orders.csv.yaml "resampled: false" "uniform input not resampled"
contains bands.csv "^wavelength_centre_m,wavelength_lower_m,wavelength_upper_m" "band header"
# Band k = -6 (0.2512 m, 0.2239..0.2818 m) holds orders 9 and 10 (8.5..10.3): rms of order 9.
checks=$((checks + 1))
# (An `exit` in a main action still runs END: the verdict is kept in `bad` and given there.)
awk -F, 'NR > 1 && $1 > 0.2511 && $1 < 0.2513 { found = 1;
    if ($4 != 9 || $5 != 10) { bad = 1; exit } l = 20 * log(0.0873 / sqrt(2) * 1000) / log(10);
    d = $8 - l; if (d < 0) d = -d; if (d > 1e-6) { bad = 1; exit } } END { exit bad || !found }' \
    bands.csv ||
    fail "band 0.2512 m: orders 9..10 at the rms level of order 9"

# Closed profile in um: same numbers.
expect 0 "closed profile in um" -- "$PW" roughness poly_um_closed.csv --wheel-diameter 0.7342 \
    -o closed.csv --max-order 60
near_row closed.csv 9 3 8.73e-05 1e-12 "closed: order 9 amplitude"
contains closed.csv.yaml "closed_profile: true" "closed profile detected"

# Stdout by default.
expect 0 "stdout" -- "$PW" roughness poly.csv --wheel-diameter 0.7342 --max-order 20
contains out.txt "^9," "order table on stdout"

# ---- data errors with locations -------------------------------------------------------------
expect 65 "does not close" -- "$PW" roughness not_closed.csv --wheel-diameter 0.73
contains err.txt "not_closed.csv:722:10: error: profile does not close" "closure error at line 722, character column 10"
expect 65 "wrong columns" -- "$PW" roughness wrongcols.csv --wheel-diameter 0.73
contains err.txt "wrongcols.csv:1:1: error: the header needs" "missing column named"
expect 65 "angles backwards" -- "$PW" roughness backwards.csv --wheel-diameter 0.73
contains err.txt "backwards.csv:5:1: error: angles must increase" "backwards angle at 5:1"
expect 64 "max order too high" -- "$PW" roughness poly.csv --wheel-diameter 0.73 --max-order 400

# ---- sample wheels --------------------------------------------------------------------------
W=$SRC/data-samples/wheels
# strongest ORDER of an order table
strongest() { awk -F, 'NR > 1 && $3 > m { m = $3; o = $1 } END { print o }' "$1"; }
expect 0 "9th-order wheel" -- "$PW" roughness "$W/polygon_9th.csv" --wheel-diameter 0.73 -o w9.csv
checks=$((checks + 1))
[ "$(strongest w9.csv)" = 9 ] || fail "polygon_9th: strongest order $(strongest w9.csv)"
near_row w9.csv 9 3 7.5e-05 3e-06 "polygon_9th: 0.075 mm 9th order (+- roughness)"
near_row w9.csv 8 3 3.5e-05 3e-06 "polygon_9th: 0.035 mm 8th order"
expect 0 "4th-order wheel" -- "$PW" roughness "$W/polygon_4th.csv" --wheel-diameter 0.73 -o w4.csv
checks=$((checks + 1))
[ "$(strongest w4.csv)" = 4 ] || fail "polygon_4th: strongest order $(strongest w4.csv)"
near_row w4.csv 4 3 1.0e-04 3e-06 "polygon_4th: 0.1 mm"
expect 0 "arc-length wheel" -- "$PW" roughness "$W/polygon_8th_arc.csv" --wheel-diameter 0.73 \
    -o w8.csv --grid 3600 --max-order 100
near_row w8.csv 8 3 6.0e-05 3e-06 "polygon_8th_arc: 0.06 mm 8th order"
contains w8.csv.yaml "resampled: true" "arc-length profile resampled"
expect 0 "new wheel" -- "$PW" roughness "$W/new_wheel.csv" --wheel-diameter 0.73 -o wn.csv
checks=$((checks + 1))
awk -F, 'NR > 1 && $3 > 1.2e-05 { exit 1 }' wn.csv || fail "new wheel: all orders below 12 um"

# ---- plot -----------------------------------------------------------------------------------
if "$PW" roughness "$W/polygon_9th.csv" --wheel-diameter 0.73 --plot w9.png -o w9b.csv \
    2>err.txt; then
    checks=$((checks + 1))
    is_png w9.png || fail "plot is a PNG"
    contains w9.png.yaml "output_role: plot" "plot sidecar"
else
    contains err.txt "no plotting" "plot failure only for builds without plots"
fi

summary
