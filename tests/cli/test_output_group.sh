#!/bin/sh
# test_output_group.sh — the outputs of one command commit together (docs/outputs.md), and
# `peaks PSD.csv` takes the run and the Welch segment count from the table's sidecar.
# Usage (ctest): sh test_output_group.sh POLYWEAR_BINARY SOURCE_DIR WORK_DIR
set -u
PW=$1
SRC=$2
WORK=$3
. "$SRC/tests/cli/lib.sh"
fresh_work_dir
C=$SRC/data-samples/campaign/campaign.yaml

# ---- 1. psd: the plot's sidecar cannot be created (a folder of that name) -> 73, and the CSV,
# its sidecar and the plot keep their old content or stay absent.
echo "old psd" >psd.csv
mkdir p.png.yaml
expect 73 "psd, late sidecar failure" -- "$PW" psd "$C" --run m06 -c bogie_z -o psd.csv --plot p.png
contains err.txt "p.png.yaml" "the failing output is named"
same_text psd.csv "old psd" "psd.csv untouched"
absent psd.csv.yaml "no sidecar for a table that was not replaced"
absent p.png "no plot"
no_temporaries . "psd failure"
rmdir p.png.yaml
expect 0 "psd, all outputs" -- "$PW" psd "$C" --run m06 -c bogie_z -o psd.csv --plot p.png
contains psd.csv "^frequency_hz,bogie_z" "psd.csv replaced"
checks=$((checks + 1))
[ -s p.png ] && [ -s psd.csv.yaml ] && [ -s p.png.yaml ] || fail "psd: all outputs present"
no_temporaries . "psd success"

# ---- 2. peaks: the growth table cannot be created after the peak table was written -> 73.
echo "old peaks" >pk.csv
mkdir gdir
expect 73 "peaks, late growth failure" -- "$PW" peaks "$C" -o pk.csv --growth gdir
same_text pk.csv "old peaks" "peak table untouched"
absent pk.csv.yaml "no peaks sidecar"
no_temporaries . "peaks failure"

# ---- 3. campbell: the map and order spectrum are written, the plot's sidecar fails -> 73.
echo "old map" >map.csv
mkdir cb.png.yaml
expect 73 "campbell, late failure" -- "$PW" campbell "$C" --run m06 -c bogie_z -o map.csv \
    --order-spectrum ord.csv --plot cb.png
same_text map.csv "old map" "campbell map untouched"
absent ord.csv "no order spectrum"
absent cb.png "no campbell plot"
no_temporaries . "campbell failure"
rmdir cb.png.yaml

# ---- 4. ride: table + plot, the table's sidecar fails.
echo "old ride" >r.csv
mkdir r.csv.yaml
expect 73 "ride, sidecar failure" -- "$PW" ride "$C" --run m06 -c carbody_z -o r.csv --plot r.png
same_text r.csv "old ride" "ride table untouched"
absent r.png "no ride plot"
no_temporaries . "ride failure"
rmdir r.csv.yaml

# ---- 5. peaks PSD.csv keeps the run (from psd.csv.yaml) and records the threshold.
expect 0 "peaks of a one-run psd table" -- "$PW" peaks psd.csv -o pt.csv
checks=$((checks + 1))
awk -F, 'NR > 1 && $1 != "m06" { bad = 1 } END { exit bad || NR < 2 }' pt.csv ||
    fail "run column is m06 in every row (and there are rows): $(head -3 pt.csv)"
contains pt.csv.yaml "psd_sidecar: \"psd.csv.yaml\"" "peaks sidecar names the psd sidecar"
contains pt.csv.yaml "segments: 86, k_eff: 81.52" "segment count and K_eff recorded"
contains pt.csv.yaml "min_prominence_db: 6," "6 dB floor at 86 segments"
# Same peaks as from the measurements directly.
expect 0 "peaks of the measurements" -- "$PW" peaks "$C" --run m06 -c bogie_z -o pm.csv
checks=$((checks + 1))
cmp -s pt.csv pm.csv || fail "table and measurement peaks differ: $(diff pt.csv pm.csv | head -5)"

# ---- 6. A sidecar that does not parse: a located warning, the peaks still come (run empty).
cp psd.csv bad.csv
printf 'command: psd\nruns: [\n' >bad.csv.yaml
expect 0 "peaks with a broken sidecar" -- "$PW" peaks bad.csv -o pb.csv
contains err.txt "bad.csv.yaml:[0-9]*:[0-9]*: warning:" "located warning for the broken sidecar"
contains err.txt "segment count unknown" "note: threshold not tied to the scatter"
checks=$((checks + 1))
awk -F, 'NR > 1 && $1 != "" { bad = 1 } END { exit bad || NR < 2 }' pb.csv ||
    fail "run empty without sidecar (and there are rows)"
# A stale sidecar (another resolution) is refused with a warning, not used.
"$PW" psd "$C" --run m01 -c bogie_z --nperseg 2048 -o other.csv 2>/dev/null
cp psd.csv stale.csv
cp other.csv.yaml stale.csv.yaml
expect 0 "peaks with a stale sidecar" -- "$PW" peaks stale.csv -o ps.csv
contains err.txt "stale.csv.yaml:.*warning:.*stale" "stale sidecar warning"

# ---- 7. The threshold follows the segment count; --prominence-db overrides it.
expect 0 "peaks, 4096 samples per segment" -- "$PW" peaks "$C" --run m06 -c motor_z \
    --nperseg 4096 -o p4.csv
contains p4.csv.yaml "segments: 20, k_eff: 18.99" "20 segments recorded"
contains p4.csv.yaml "min_prominence_db: 7.88" "threshold above the floor at 20 segments"
n_auto=$(($(wc -l <p4.csv) - 1))
expect 0 "peaks, fixed 6 dB" -- "$PW" peaks "$C" --run m06 -c motor_z --nperseg 4096 \
    --prominence-db 6 -o p6.csv
contains p6.csv.yaml "fixed by --prominence-db" "override recorded"
n_fixed=$(($(wc -l <p6.csv) - 1))
checks=$((checks + 1))
[ "$n_auto" -lt "$n_fixed" ] || fail "auto threshold keeps fewer peaks ($n_auto vs $n_fixed)"
# The modes stay: motor bounce 42.1 Hz (m06; data-samples/README.md) and the 8th-order line
# 8 V/(pi D) = 82.36 Hz at 85 km/h.
for f in 42.1 82.36; do
    checks=$((checks + 1))
    awk -F, -v f=$f 'NR > 1 && $3 > f - 0.3 && $3 < f + 0.3 { ok = 1 } END { exit !ok }' p4.csv ||
        fail "mode $f Hz kept by the default threshold"
done

summary
