/*
 * suite_resonance.c — speed-binned ride index: bin bookkeeping (count, mean, max, skipped,
 * out of range), the documented peak/prominence rule on hand-made sequences, dominant
 * frequency and suspect order n = f pi D / V, mode matching, and a twin experiment: a
 * polygonal wheel of order 8 (D = 0.7312 m) exciting a 20.9 Hz mode during a speed ramp must
 * flag the speed where 8 V / (pi D) = 20.9 Hz and report order 8.
 */
#include "pw_check.h"
#include "pw_test_common.h"
#include "polywear/signal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int suite_resonance(void);

#define PI 3.14159265358979323846
#define NF 128

/* A fake window with one channel: weighted spectrum a Gaussian bump at f_peak. */
static void fake_window(pw_sperling_window *w, double *wz, double *freq, double *wpsd, double v,
                        double wz_value, double f_peak)
{
    for (size_t k = 0; k < NF; k++) {
        freq[k] = 0.5 * (double)k;
        double d = (freq[k] - f_peak) / 0.7;
        wpsd[k] = exp(-0.5 * d * d);
    }
    wz[0] = wz_value;
    memset(w, 0, sizeof *w);
    w->speed_mps = v;
    w->n_channels = 1;
    w->wz = wz;
    w->n_bins = NF;
    w->freq_hz = freq;
    w->weighted_psd = wpsd;
}

static void check_binning(pw_context *ctx)
{
    double freq[NF], wpsd[NF], wz[1];
    for (size_t k = 0; k < NF; k++) {
        freq[k] = 0.5 * (double)k;
    }
    pw_ride_bins_config cfg;
    pw_ride_bins_config_init(&cfg);
    PW_CHECK_TOL(cfg.bin_width_mps, 5.0 / 3.6, 1e-15, 0, "default 5 km/h");
    cfg.max_speed_mps = 100.0 / 3.6;
    pw_ride_bins *rb = NULL;
    PW_CHECK(pw_ride_bins_create(ctx, &cfg, 1, NF, freq, 0.5, 60.0, &rb) == PW_OK, "create");
    if (!rb) {
        return;
    }
    PW_CHECK(pw_ride_bins_count(rb) == 20, "20 bins of 5 km/h up to 100 km/h (%zu)",
             pw_ride_bins_count(rb));
    /* Bin means of Wz per 5 km/h: a hand-made profile with a clear peak at bin 8
     * (40-45 km/h) and a smaller one at bin 13; bins 0-1 and 17+ empty. */
    static const double profile[20] = {0,    0,    1.20, 1.25, 1.31, 1.40, 1.52, 1.80, 2.60, 1.90,
                                       1.70, 1.65, 1.72, 1.79, 1.70, 1.75, 1.85, 0,    0,    0};
    pw_sperling_window w;
    for (size_t b = 2; b < 17; b++) {
        for (int j = 0; j < 3; j++) {
            double v = ((double)b + 0.2 + 0.3 * j) * cfg.bin_width_mps;
            /* Three windows: mean = profile, spread +-0.05, max = profile + 0.05. */
            fake_window(&w, wz, freq, wpsd, v, profile[b] + 0.05 * (j - 1),
                        8.0 * v / (PI * 0.7312));
            PW_CHECK(pw_ride_bins_add(rb, &w) == PW_OK, "add");
        }
    }
    fake_window(&w, wz, freq, wpsd, NAN, 9.0, 10.0);
    pw_ride_bins_add(rb, &w);
    fake_window(&w, wz, freq, wpsd, 101.0 / 3.6, 9.0, 10.0);
    pw_ride_bins_add(rb, &w);
    PW_CHECK(pw_ride_bins_windows(rb) == 47, "windows %zu", pw_ride_bins_windows(rb));
    PW_CHECK(pw_ride_bins_skipped(rb) == 1, "skipped");
    PW_CHECK(pw_ride_bins_out_of_range(rb) == 1, "out of range");
    pw_ride_bin bin;
    PW_CHECK(pw_ride_bins_get(rb, 8, &bin) == PW_OK, "get");
    PW_CHECK(bin.n_windows == 3, "count");
    PW_CHECK_TOL(bin.wz_mean[0], 2.60, 1e-14, 0, "mean Wz");
    PW_CHECK_TOL(bin.wz_max[0], 2.65, 1e-14, 0, "max Wz");
    PW_CHECK_TOL(bin.v_mean_mps, 8.5 * cfg.bin_width_mps, 1e-14, 0, "mean speed");
    PW_CHECK_TOL(bin.v_lo_mps, 40 / 3.6, 1e-14, 0, "bin edge");
    PW_CHECK_TOL(bin.v_hi_mps, 45 / 3.6, 1e-14, 0, "bin edge");
    /* Dominant frequency: the mean of three equal-width Gaussians is refined to within a
     * small fraction of the 0.5 Hz bin of 8 V_mean / (pi D). */
    double f8 = 8.0 * bin.v_mean_mps / (PI * 0.7312);
    PW_CHECK_TOL(bin.f_dominant_hz[0], f8, 0, 0.05, "dominant frequency");
    PW_CHECK(pw_ride_bins_get(rb, 0, &bin) == PW_OK && bin.n_windows == 0 &&
                 isnan(bin.wz_mean[0]) && isnan(bin.v_mean_mps),
             "empty bin is NaN");
    PW_CHECK(pw_ride_bins_get(rb, 20, &bin) == PW_EINVAL, "bin out of range");

    /* Peaks on the populated bins 2..16: bin 8 (2.60) with prominence 2.60 - max(1.20 left
     * base, 1.65 right base up to the higher... none higher: right base min(1.90..1.85) =
     * 1.65) = 0.95; bin 13 (1.79 > 1.72, >= 1.70) with bases 1.65 (left, up to 1.90) and 1.70
     * (right, up to 1.85): prominence 0.09 < 0.1, not flagged; bin 16 is the last populated
     * bin (edge, excluded). */
    pw_resonance res[8];
    size_t nres = 0;
    double modes[3] = {10.4, 20.9, 41.4};
    PW_CHECK(pw_ride_bins_resonances(rb, 0.7312, modes, 3, res, 8, &nres) == PW_OK, "flag");
    PW_CHECK(nres == 1, "one resonance flagged (%zu)", nres);
    if (nres >= 1) {
        PW_CHECK(res[0].bin == 8, "at bin 8 (%zu)", res[0].bin);
        PW_CHECK_TOL(res[0].prominence, 0.95, 1e-12, 0, "prominence");
        PW_CHECK_TOL(res[0].order, 8.0, 0, 0.02, "suspect order");
        PW_CHECK(res[0].order_nearest == 8, "nearest order %ld", res[0].order_nearest);
        /* f8 at 42.5 km/h is 41.1 Hz: the nearest mode is 41.4 Hz, order 41.4 pi D / V. */
        PW_CHECK_TOL(res[0].mode_hz, 41.4, 0, 0, "nearest mode");
        PW_CHECK_TOL(res[0].mode_order, 41.4 * PI * 0.7312 / res[0].speed_weighted_mps, 1e-12, 0,
                     "mode order");
        PW_CHECK(res[0].mode_order_nearest == 8, "mode order nearest %ld",
                 res[0].mode_order_nearest);
    }
    /* A lower threshold also flags bin 13 (prominence 0.09). */
    pw_ride_bins_destroy(rb);
    cfg.min_prominence = 0.05;
    pw_ride_bins_create(ctx, &cfg, 1, NF, freq, 0.5, 60.0, &rb);
    for (size_t b = 2; b < 17; b++) {
        for (int j = 0; j < 3; j++) {
            double v = ((double)b + 0.2 + 0.3 * j) * cfg.bin_width_mps;
            fake_window(&w, wz, freq, wpsd, v, profile[b] + 0.05 * (j - 1), 12.0);
            pw_ride_bins_add(rb, &w);
        }
    }
    pw_ride_bins_resonances(rb, 0.7312, NULL, 0, res, 8, &nres);
    PW_CHECK(nres == 2 && res[1].bin == 13, "two resonances (%zu)", nres);
    if (nres == 2) {
        PW_CHECK_TOL(res[1].prominence, 0.09, 1e-12, 0, "prominence of bin 13");
        PW_CHECK(isnan(res[1].mode_hz), "no modes given");
    }
    /* min_windows: with 4 required, no bin takes part. */
    pw_ride_bins_destroy(rb);
    cfg.min_windows = 4;
    pw_ride_bins_create(ctx, &cfg, 1, NF, freq, 0.5, 60.0, &rb);
    for (size_t b = 2; b < 17; b++) {
        fake_window(&w, wz, freq, wpsd, ((double)b + 0.5) * cfg.bin_width_mps, profile[b], 12);
        pw_ride_bins_add(rb, &w);
    }
    pw_ride_bins_resonances(rb, 0.7312, NULL, 0, res, 8, &nres);
    PW_CHECK(nres == 0, "min_windows excludes all (%zu)", nres);
    /* Errors. */
    PW_CHECK(pw_ride_bins_resonances(rb, 0.0, NULL, 0, res, 8, &nres) == PW_EINVAL, "D = 0");
    double badmode = -3;
    PW_CHECK(pw_ride_bins_resonances(rb, 0.73, &badmode, 1, res, 8, &nres) == PW_EINVAL,
             "negative mode");
    w.n_bins = 10;
    PW_CHECK(pw_ride_bins_add(rb, &w) == PW_EINVAL, "mismatched window");
    pw_ride_bins_destroy(rb);
    pw_ride_bins_destroy(NULL);
    cfg.bin_width_mps = 0;
    PW_CHECK(pw_ride_bins_create(ctx, &cfg, 1, NF, freq, 0.5, 60.0, &rb) == PW_EINVAL,
             "zero bin width");
    pw_ride_bins_config_init(&cfg);
    PW_CHECK(pw_ride_bins_create(ctx, &cfg, 1, NF, freq, 70.0, 80.0, &rb) == PW_EINVAL,
             "band outside the spectrum");
}

typedef struct {
    pw_ride_bins *rb;
    pw_status st;
} twin_ctx;

static pw_status twin_cb(void *user, const pw_sperling_window *w)
{
    twin_ctx *t = user;
    return pw_ride_bins_add(t->rb, w);
}

/* Twin experiment through the streaming Sperling computer. */
static void check_twin(pw_context *ctx)
{
    const double fs = 200.0, D = 0.7312, fmode = 20.9, zeta = 0.05, order = 8.0;
    const double duration = 600.0, v0 = 8.0 / 3.6, v1 = 48.0 / 3.6;
    const size_t n = (size_t)(duration * fs);
    double *acc = malloc(n * sizeof *acc), *v = malloc(n * sizeof *v);
    double phase = 0;
    for (size_t i = 0; i < n; i++) {
        double t = (double)i / fs;
        v[i] = v0 + (v1 - v0) * t / duration;
        double f = order * v[i] / (PI * D);
        /* Steady-state SDOF acceleration response to a unit harmonic force. */
        double r = f / fmode;
        double h = r * r / sqrt((1 - r * r) * (1 - r * r) + (2 * zeta * r) * (2 * zeta * r));
        acc[i] = 0.05 * h * sin(phase) + 0.01 * sin(2 * PI * 1.13 * t);
        phase += 2 * PI * f / fs;
    }
    pw_sperling_config scfg;
    pw_sperling_config_init(&scfg);
    pw_ride_direction dir = PW_RIDE_VERTICAL;
    twin_ctx tc = {NULL, PW_OK};
    pw_sperling *sp = NULL;
    PW_CHECK(pw_sperling_create(ctx, &scfg, fs, 1, &dir, twin_cb, &tc, &sp) == PW_OK, "sp");
    /* Frequencies of the window spectrum: k fs / N. */
    size_t nw = pw_sperling_window_samples(sp), nb = nw / 2 + 1;
    double *freq = malloc(nb * sizeof *freq);
    for (size_t k = 0; k < nb; k++) {
        freq[k] = (double)k * fs / (double)nw;
    }
    pw_ride_bins_config cfg;
    pw_ride_bins_config_init(&cfg);
    PW_CHECK(pw_ride_bins_create(ctx, &cfg, 1, nb, freq, scfg.band_lo_hz, scfg.band_hi_hz,
                                 &tc.rb) == PW_OK,
             "bins");
    PW_CHECK(pw_sperling_push(sp, acc, v, NULL, n) == PW_OK, "push");
    pw_resonance res[4];
    size_t nres = 0;
    double modes[2] = {10.4, 20.9};
    pw_ride_bins_resonances(tc.rb, D, modes, 2, res, 4, &nres);
    /* 8 V / (pi D) = 20.9 Hz at V = 6.000 m/s = 21.6 km/h: bin 20-25 km/h. */
    double vres = fmode * PI * D / order;
    PW_CHECK(nres == 1, "twin: one resonance (%zu)", nres);
    if (nres >= 1) {
        PW_CHECK(res[0].bin == (size_t)(vres / cfg.bin_width_mps), "twin: bin %zu (%g km/h)",
                 res[0].bin, 3.6 * res[0].speed_mps);
        PW_CHECK(res[0].order_nearest == 8, "twin: suspect order %ld (%.3f)", res[0].order_nearest,
                 res[0].order);
        PW_CHECK(fabs(res[0].order_distance) < 0.02, "twin: order distance %.3f",
                 res[0].order_distance);
        PW_CHECK_TOL(res[0].mode_hz, 20.9, 0, 0, "twin: mode");
        PW_CHECK(res[0].mode_order_nearest == 8, "twin: mode order %.3f", res[0].mode_order);
        fprintf(stderr,
                "resonance: twin experiment: flagged %.2f km/h (true %.2f), Wz %.3f, "
                "prominence %.3f, f_dom %.2f Hz, order %.3f, mode %.1f Hz -> order %.3f\n",
                3.6 * res[0].speed_mps, 3.6 * vres, res[0].wz_mean, res[0].prominence,
                res[0].f_dominant_hz, res[0].order, res[0].mode_hz, res[0].mode_order);
    }
    pw_sperling_destroy(sp);
    pw_ride_bins_destroy(tc.rb);
    free(acc);
    free(v);
    free(freq);
}

static void check_alloc_failures(void)
{
    double freq[NF];
    for (size_t k = 0; k < NF; k++) {
        freq[k] = 0.5 * (double)k;
    }
    int failures = 0, succeeded = 0;
    for (long k = 0; k < 64 && !succeeded; k++) {
        pw_context *ctx = pw_context_create();
        pw_test_alloc fa;
        pw_test_alloc_use(ctx, &fa, k, 0);
        pw_ride_bins *rb = NULL;
        pw_status st = pw_ride_bins_create(ctx, NULL, 2, NF, freq, 0.5, 30.0, &rb);
        if (st == PW_OK) {
            succeeded = 1;
            pw_ride_bins_destroy(rb);
        } else {
            failures++;
            PW_CHECK(st == PW_ENOMEM && rb == NULL, "allocation %ld: status %d", k, (int)st);
        }
        pw_context_destroy(ctx);
    }
    PW_CHECK(succeeded && failures >= 5, "every allocation failed once (%d)", failures);
}

/* Speeds on a bin edge (cruise control holds round values) go to the upper bin, although a
 * window's mean of 60 km/h in m/s, divided by 5 km/h in m/s, can be 11.999... */
static void check_edge_speeds(pw_context *ctx)
{
    double freq[NF], wpsd[NF], wz[1];
    pw_ride_bins_config cfg;
    pw_ride_bins_config_init(&cfg);
    cfg.max_speed_mps = 100.0 / 3.6;
    pw_ride_bins *rb = NULL;
    for (size_t k = 0; k < NF; k++) {
        freq[k] = 0.5 * (double)k;
    }
    PW_CHECK(pw_ride_bins_create(ctx, &cfg, 1, NF, freq, 0.5, 60.0, &rb) == PW_OK, "create");
    if (!rb) {
        return;
    }
    const double edges_kmh[] = {5, 10, 35, 50, 60, 85, 95};
    for (size_t e = 0; e < sizeof edges_kmh / sizeof edges_kmh[0]; e++) {
        pw_sperling_window w;
        /* A window's mean speed carries summation rounding: a few ulps below the edge. */
        double v = nextafter(nextafter(nextafter(edges_kmh[e] * (1.0 / 3.6), 0), 0), 0);
        fake_window(&w, wz, freq, wpsd, v, 1.5, 20.0);
        pw_ride_bins_add(rb, &w);
        size_t want = (size_t)(edges_kmh[e] / 5.0 + 0.5);
        pw_ride_bin bin;
        PW_CHECK(pw_ride_bins_get(rb, want, &bin) == PW_OK && bin.n_windows == 1,
                 "%g km/h belongs to bin %zu (%g-%g km/h)", edges_kmh[e], want, 5.0 * want,
                 5.0 * want + 5);
    }
    pw_ride_bins_destroy(rb);
}

int suite_resonance(void)
{
    pw_context *ctx = pw_context_create();
    check_binning(ctx);
    check_edge_speeds(ctx);
    check_twin(ctx);
    check_alloc_failures();
    pw_context_destroy(ctx);
    return pw_check_summary("resonance");
}
