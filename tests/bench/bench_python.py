#!/usr/bin/python3
"""Python reference for the ingest benchmark: the same work as `polywear psd` + `polywear ride`.

    bench_python.py run CSV --nperseg N --psd-out FILE --ride-out FILE
        pandas.read_csv of the whole file, scipy.signal.welch per channel (defaults + nperseg),
        a vectorised numpy Sperling Wz of 5 s windows (rational weighting, rms aggregation,
        0.5-30 Hz, Hann periodogram of the mean-removed window). Prints phase timings as
        "phase NAME SECONDS" lines on stdout.
    bench_python.py compare PY_PSD POLYWEAR_PSD PY_RIDE POLYWEAR_RIDE
        Agreement of the polywear outputs with the Python ones (informational, not timed).

Columns are those of data-samples/campaign (made by polywear synth; the large benchmark CSV by
gen_campaign --bench-mb, the same columns); acc_motor_z_g is in g.
Run with /usr/bin/python3 (Debian's numpy/scipy/pandas).
"""
import argparse
import sys
import time

import numpy as np

G0 = 9.80665
FS = 500.0
CHANNELS = [  # CSV column, campaign channel name, factor to m/s^2, Sperling direction
    ("acc_carbody_z", "carbody_z", 1.0, "vertical"),
    ("acc_carbody_y", "carbody_y", 1.0, "lateral"),
    ("acc_bogie_z", "bogie_z", 1.0, "vertical"),
    ("acc_bogie_y", "bogie_y", 1.0, "lateral"),
    ("acc_motor_z_g", "motor_z", G0, "vertical"),
]


def sperling_weight(f, direction):
    """Sperling rational weighting B_v (docs/ride.md); B_l = 1.25 B_v."""
    f2 = f * f
    num = 1.911 * f2 + (0.25 * f2) ** 2
    den = (1.0 - 0.277 * f2) ** 2 + (1.563 * f - 0.0368 * f2 * f) ** 2
    b = 0.588 * np.sqrt(num / den)
    return 1.25 * b if direction == "lateral" else b


def sperling_windows(x, fs, window_s=5.0, band=(0.5, 30.0), direction="vertical"):
    """Wz per non-overlapping window: (2e4 * sum B^2 G df)^0.15, G the one-sided Hann
    periodogram (scipy.signal.periodogram(window='hann') normalisation) of the window."""
    n = int(round(window_s * fs))
    m = len(x) // n
    seg = x[: m * n].reshape(m, n)
    seg = seg - seg.mean(axis=1, keepdims=True)
    w = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)  # periodic Hann, as scipy
    spec = np.fft.rfft(seg * w, axis=1)
    g = (np.abs(spec) ** 2) / (fs * np.sum(w * w))
    g[:, 1:] *= 2.0
    if n % 2 == 0:
        g[:, -1] /= 2.0
    f = np.fft.rfftfreq(n, 1.0 / fs)
    sel = (f >= band[0]) & (f <= band[1])
    b2 = sperling_weight(f[sel], direction) ** 2
    integral = (g[:, sel] * b2).sum(axis=1) * (fs / n)
    return (2e4 * integral) ** 0.15, n


def cmd_run(args):
    import pandas as pd
    from scipy import signal

    t0 = time.perf_counter()
    df = pd.read_csv(args.csv)
    t1 = time.perf_counter()
    fs = FS
    if "time_s" in df:
        t = df["time_s"].to_numpy()
        fs = (len(t) - 1) / (t[-1] - t[0])
    psd = {}
    for col, name, k, _ in CHANNELS:
        f, p = signal.welch(df[col].to_numpy() * k, fs=fs, nperseg=args.nperseg)
        psd[name] = p
    t2 = time.perf_counter()
    ride = {}
    n = None
    for col, name, k, direction in CHANNELS:
        ride[name], n = sperling_windows(df[col].to_numpy() * k, fs, direction=direction)
    v = df["speed_kmh"].to_numpy()
    m = len(v) // n
    speed = v[: m * n].reshape(m, n).mean(axis=1)
    t3 = time.perf_counter()
    print(f"phase read_csv {t1 - t0:.3f}")
    print(f"phase welch {t2 - t1:.3f}")
    print(f"phase sperling {t3 - t2:.3f}")
    print(f"phase total {t3 - t0:.3f}")
    print(f"rows {len(df)}")
    if args.psd_out:
        out = pd.DataFrame({"frequency_hz": f, **psd})
        out.to_csv(args.psd_out, index=False, float_format="%.17g")
    if args.ride_out:
        t_start = np.arange(m) * n / fs + df["time_s"].iloc[0]
        out = pd.DataFrame({"t_start_s": t_start, "t_end_s": t_start + n / fs,
                            "speed_kmh": speed, **{k + "_wz": w for k, w in ride.items()}})
        out.to_csv(args.ride_out, index=False, float_format="%.17g")
    return 0


def find_column(columns, name):
    """Column of a polywear CSV for channel `name` (plain, run-prefixed "run:name", or _wz)."""
    for c in columns:
        base = c.split(":")[-1]
        if base == name:
            return c
    return None


def cmd_compare(args):
    import pandas as pd

    ok = True
    py = pd.read_csv(args.py_psd)
    pw = pd.read_csv(args.pw_psd)
    if len(py) != len(pw):
        print(f"psd: different number of bins (python {len(py)}, polywear {len(pw)})")
        ok = False
    else:
        df = np.max(np.abs(py["frequency_hz"].to_numpy() - pw["frequency_hz"].to_numpy()))
        print(f"psd: {len(py)} bins, max |df| {df:.3g} Hz")
        for name in py.columns[1:]:
            c = find_column(pw.columns, name)
            if c is None:
                print(f"psd: {name}: no such column in polywear output")
                ok = False
                continue
            a, b = py[name].to_numpy(), pw[c].to_numpy()
            err = np.abs(a - b)
            rel = np.max(err / (np.abs(a) * 1e-12 + 1e-14 * np.max(a)))
            print(f"psd: {name}: max |dP|/(1e-12|P| + 1e-14 max P) = {rel:.3g}, "
                  f"max rel {np.max(err / np.maximum(np.abs(a), 1e-300)):.3g}")
    py = pd.read_csv(args.py_ride)
    pw = pd.read_csv(args.pw_ride)
    if len(py) != len(pw):
        print(f"ride: different number of windows (python {len(py)}, polywear {len(pw)})")
        ok = False
    else:
        for name in [c for c in py.columns if c.endswith("_wz")]:
            c = find_column(pw.columns, name)
            if c is None:
                print(f"ride: {name}: no such column in polywear output")
                ok = False
                continue
            d = np.abs(py[name].to_numpy() - pw[c].to_numpy())
            print(f"ride: {name}: {len(py)} windows, max |dWz| {d.max():.3g}, "
                  f"mean Wz {py[name].mean():.4f} (python) {pw[c].mean():.4f} (polywear)")
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("csv")
    r.add_argument("--nperseg", type=int, default=2048)
    r.add_argument("--psd-out")
    r.add_argument("--ride-out")
    c = sub.add_parser("compare")
    c.add_argument("py_psd")
    c.add_argument("pw_psd")
    c.add_argument("py_ride")
    c.add_argument("pw_ride")
    args = ap.parse_args()
    return cmd_run(args) if args.cmd == "run" else cmd_compare(args)


if __name__ == "__main__":
    sys.exit(main())
