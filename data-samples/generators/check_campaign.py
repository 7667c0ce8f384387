#!/usr/bin/python3
"""Independent look at the generated sample campaign (numpy/scipy; not part of ctest).

Prints per run and channel the rms at cruise, the Welch PSD peaks, the 5 s Sperling ride
index (rational weighting, rms aggregation, 0.5-30 Hz, Hann periodogram of the mean-removed
window) binned by speed, and optionally draws an overview PNG (needs matplotlib).

    /usr/bin/python3 data-samples/generators/check_campaign.py data-samples/campaign [out.png]
"""
import sys
import os

import numpy as np
import pandas as pd
from scipy import signal

D = 0.73  # wheel diameter [m]
FS = 500.0
G0 = 9.80665
CHANNELS = [  # column, to m/s^2, direction
    ("acc_carbody_z", 1.0, "v"),
    ("acc_carbody_y", 1.0, "l"),
    ("acc_bogie_z", 1.0, "v"),
    ("acc_bogie_y", 1.0, "l"),
    ("acc_motor_z_g", G0, "v"),
]
RUNS = [("m01", "run-m01.csv"), ("m02", "run-m02.csv"), ("m06", "run-m06.csv")]


def b_v(f):
    """Sperling rational weighting, vertical (docs/ride.md)."""
    f2 = f * f
    num = 1.911 * f2 + (0.25 * f2) ** 2
    den = (1 - 0.277 * f2) ** 2 + (1.563 * f - 0.0368 * f2 * f) ** 2
    return 0.588 * np.sqrt(num / den)


def sperling(x, direction, fs=FS, band=(0.5, 30.0)):
    """Wz = (2e4 * int B^2 G df)^0.15 over one window (rms aggregation)."""
    f, g = signal.periodogram(x, fs=fs, window="hann", detrend="constant")
    b = b_v(f) * (1.25 if direction == "l" else 1.0)
    m = (f >= band[0]) & (f <= band[1])
    integral = np.sum(b[m] ** 2 * g[m]) * (f[1] - f[0])
    return (2e4 * integral) ** 0.15


def windows(n, length, step):
    i = 0
    while i + length <= n:
        yield i, i + length
        i += step


def main():
    folder = sys.argv[1]
    png = sys.argv[2] if len(sys.argv) > 2 else None
    data = {}
    for run, name in RUNS:
        df = pd.read_csv(os.path.join(folder, name))
        data[run] = df
        v = df["speed_kmh"].to_numpy()
        cruise = v > 80.0
        print(f"== {run}: {len(df)} rows, {df['time_s'].iloc[-1]:.3f} s, "
              f"v max {v.max():.2f} km/h, cruise {cruise.sum() / FS:.1f} s")
        for col, k, dirn in CHANNELS:
            x = df[col].to_numpy() * k
            rms = np.sqrt(np.mean((x[cruise] - x[cruise].mean()) ** 2))
            f, p = signal.welch(x, fs=FS, nperseg=2048)
            pk, _ = signal.find_peaks(10 * np.log10(p), prominence=6.0)
            top = pk[np.argsort(p[pk])[::-1][:6]]
            peaks = ", ".join(f"{f[i]:.1f}" for i in sorted(top))
            # 5 s Sperling windows, step 1 s, binned by mean speed (5 km/h).
            wz, vm = [], []
            for a, b in windows(len(x), int(5 * FS), int(1 * FS)):
                wz.append(sperling(x[a:b], dirn))
                vm.append(v[a:b].mean())
            wz, vm = np.array(wz), np.array(vm)
            bins = np.arange(0, 90, 5.0)
            idx = np.digitize(vm, bins)
            binned = [(bins[i - 1], wz[idx == i].max()) for i in np.unique(idx)]
            best = max(binned[1:], key=lambda t: t[1])
            print(f"  {col:15s} rms(cruise) {rms:8.4f} m/s^2  peaks [Hz] {peaks}")
            print(f"  {'':15s} Wz max {wz.max():.2f}; binned max at {best[0]:.0f}-"
                  f"{best[0] + 5:.0f} km/h: {best[1]:.2f}; at cruise "
                  f"{wz[vm > 80].mean():.2f}")
    if png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(3, 2, figsize=(13, 11))
        for r, (run, _) in enumerate(RUNS):
            df = data[run]
            v = df["speed_kmh"].to_numpy()
            x = df["acc_bogie_z"].to_numpy()
            f, t, s = signal.spectrogram(x, fs=FS, nperseg=512, noverlap=384)
            vt = np.interp(t, df["time_s"].to_numpy(), v)
            a = ax[r, 0]
            a.pcolormesh(t, f, 10 * np.log10(s), shading="auto", vmin=-60, vmax=0)
            for n in (4, 8, 9):
                a.plot(t, n * vt / 3.6 / (np.pi * D), "w--", lw=0.8)
            a.set_ylim(0, 100)
            a.set_title(f"{run}: acc_bogie_z spectrogram, orders 4/8/9 dashed")
            a.set_ylabel("frequency [Hz]")
            a2 = ax[r, 1]
            for col, k, dirn in CHANNELS[:3]:
                xx = df[col].to_numpy() * k
                wz, tm = [], []
                for i0, i1 in windows(len(xx), int(5 * FS), int(5 * FS)):
                    wz.append(sperling(xx[i0:i1], dirn))
                    tm.append((i0 + i1) / 2 / FS)
                a2.step(tm, wz, where="mid", label=col)
            a3 = a2.twinx()
            a3.plot(df["time_s"], v, "k:", lw=0.8)
            a3.set_ylabel("speed [km/h]")
            a2.axhline(2.5, color="gray", lw=0.5)
            a2.set_ylabel("Wz (5 s)")
            a2.legend(fontsize=7, loc="upper left")
            a2.set_title(f"{run}: Sperling Wz per 5 s window")
        ax[2, 0].set_xlabel("time [s]")
        ax[2, 1].set_xlabel("time [s]")
        fig.tight_layout()
        fig.savefig(png, dpi=80)
        print("wrote", png)


if __name__ == "__main__":
    main()
