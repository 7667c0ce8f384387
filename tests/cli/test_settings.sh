#!/bin/sh
# test_settings.sh — the settings tables of the measuring commands on the command line:
# `--list-settings` lists every row with its range and default, `--set KEY=VALUE` is the same
# as the option it aliases (byte-identical tables), bad values are usage errors with the row's
# message, and the settings lines of a sidecar given back as --set reproduce the table.
# Usage (ctest): sh test_settings.sh POLYWEAR_BINARY SOURCE_DIR WORK_DIR
set -u
PW=$1
SRC=$2
WORK=$3
. "$SRC/tests/cli/lib.sh"
fresh_work_dir

# sine.csv: 2.385 sin(2 pi 12.5 t + 0.3) + 0.37 + LCG noise on acc_z, noise on acc_y; 200 Hz,
# 60 s, speed 36 km/h.
awk 'BEGIN { s = 12345; pi = 3.14159265358979323846;
    print "time_s,acc_z,acc_y,speed_kmh";
    for (i = 0; i < 12000; i++) {
        t = i / 200.0;
        s = (s * 1103515245 + 12345) % 2147483648; u = s / 2147483648.0 - 0.5;
        printf "%.17g,%.17g,%.17g,36\n", t, 2.385 * sin(2 * pi * 12.5 * t + 0.3) + 0.37 + 0.05 * u, 0.8 * u;
    } }' >sine.csv
IN="sine.csv --time-column time_s --speed-column speed_kmh"
# joined: out.txt with the wrapped help lines joined (a continuation starts with 27 blanks).
joined() {
    awk '/^                           / { sub(/^ +/, " "); printf "%s", $0; next }
         { if (NR > 1) printf "\n"; printf "%s", $0 } END { printf "\n" }' out.txt >joined.txt
}

# ---- --list-settings ------------------------------------------------------------------------
expect 0 "psd --list-settings" -- "$PW" psd --list-settings && joined &&
    contains joined.txt "^Welch PSD:" "psd lists the Welch table" &&
    contains joined.txt "^  nperseg .*default automatic" "psd: the command's nperseg default" &&
    contains joined.txt "^  noverlap .*or auto; default auto" "psd: noverlap auto" &&
    contains joined.txt "^  window .*hann | hamming | boxcar; default hann" "psd: window names"
expect 0 "ride --list-settings" -- "$PW" ride --list-settings && joined &&
    contains joined.txt "^Sperling ride index:" "ride lists the Sperling table" &&
    contains joined.txt "^  band_hi_hz .*default 30" "ride: band_hi_hz" &&
    lacks joined.txt "nperseg" "ride: no Welch rows"
expect 0 "analyze --list-settings" -- "$PW" analyze --list-settings && joined &&
    contains joined.txt "^Peak search:" "analyze lists the peak search" &&
    contains joined.txt "^  max_peaks_per_spectrum .*default 40" "analyze: max peaks"
expect 0 "resonance --list-settings" -- "$PW" resonance --list-settings && joined &&
    contains joined.txt "^  bin_width_kmh .*\[km/h\].*default 5" "resonance: bin width in km/h"
expect 0 "comfort --list-settings" -- "$PW" comfort --list-settings && joined &&
    contains joined.txt "^  percentile .*in \[0, 100\]; default 95" "comfort: percentile"
expect 0 "psd --help" -- "$PW" psd --help && joined &&
    contains joined.txt "^  --set KEY=VALUE" "psd --help has --set" &&
    contains joined.txt "^  --nperseg N .*Welch segment length" "psd --help line from the table"

# ---- --set is the option it aliases ---------------------------------------------------------
expect 0 "psd options" -- "$PW" psd $IN --nperseg 512 --noverlap 100 --window hamming \
    --detrend linear -o a.csv &&
    expect 0 "psd --set" -- "$PW" psd $IN --set nperseg=512 --set noverlap=100 \
        --set window=hamming --set detrend=linear -o b.csv &&
    same_file a.csv b.csv "psd --set = options"
contains a.csv.yaml "^nperseg: 512$" "psd sidecar nperseg" &&
    contains a.csv.yaml "^noverlap: 100$" "psd sidecar noverlap" &&
    contains a.csv.yaml "^nperseg_source: option$" "psd sidecar nperseg_source"
expect 0 "ride options" -- "$PW" ride $IN -c acc_z:vertical --window-s 2.385 --step-s 1.1 \
    --method lines --band 0.7:25 -o r1.csv &&
    expect 0 "ride --set" -- "$PW" ride $IN -c acc_z:vertical --set window_s=2.385 \
        --set step_s=1.1 --set method=lines --set band_lo_hz=0.7 --set band_hi_hz=25 -o r2.csv &&
    same_file r1.csv r2.csv "ride --set = options"
contains r1.csv.yaml "^window_s: 2.385  # s$" "ride sidecar window_s" &&
    contains r1.csv.yaml "^band_lo_hz: 0.7  # Hz$" "ride sidecar band_lo_hz"

# The settings lines of a sidecar given back as --set reproduce the table.
sets=$(grep -E '^(nperseg|noverlap|nfft|window|detrend|average): ' a.csv.yaml |
    sed 's/  #.*//; s/: /=/; s/^/--set /' | tr '\n' ' ')
expect 0 "psd from its sidecar lines" -- "$PW" psd $IN $sets -o c.csv &&
    same_file a.csv c.csv "psd sidecar lines as --set"
sets=$(grep -E '^(window_s|step_s|weighting|method|band_lo_hz|band_hi_hz): ' r1.csv.yaml |
    sed 's/  #.*//; s/: /=/; s/^/--set /' | tr '\n' ' ')
expect 0 "ride from its sidecar lines" -- "$PW" ride $IN -c acc_z:vertical $sets -o r3.csv &&
    same_file r1.csv r3.csv "ride sidecar lines as --set"

# ---- errors: the row's message, usage exit -------------------------------------------------
expect 64 "psd nperseg 0" -- "$PW" psd $IN --nperseg 0 &&
    contains err.txt "option --nperseg: nperseg = 0: must be in \[1, 1073741824\]" "range message"
expect 64 "psd --set unknown key" -- "$PW" psd $IN --set npreseg=512 &&
    contains err.txt "unknown setting 'npreseg' (did you mean 'nperseg'?)" "key suggestion"
expect 64 "psd --set window" -- "$PW" psd $IN --set window=hanning &&
    contains err.txt "window: value 'hanning' is not one of hann, hamming, boxcar" "names"
expect 64 "psd --set without =" -- "$PW" psd $IN --set nperseg &&
    contains err.txt "expected KEY=VALUE" "--set syntax"
expect 64 "ride band order" -- "$PW" ride $IN -c acc_z:vertical --band 30:10 &&
    contains err.txt "band_hi_hz = 10 Hz: must be > band_lo_hz = 30 Hz" "band order message"
expect 64 "ride --set a Welch key" -- "$PW" ride $IN --set nperseg=512 &&
    contains err.txt "unknown setting 'nperseg'" "ride has no Welch rows"
expect 64 "comfort zone < block" -- "$PW" comfort $IN -c acc_z:z --zone-s 2 &&
    contains err.txt "zone_s = 2 s: must be >= block_s = 5 s" "comfort cross check"
expect 64 "peaks prominence" -- "$PW" peaks $IN --prominence-db -1 &&
    contains err.txt "min_prominence_db = -1 dB: must be finite and >= 0 dB" "peaks range"

summary
