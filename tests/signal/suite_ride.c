/*
 * suite_ride.c — Sperling ride index: weighting values, pure sines against (a B(f))^0.3 for
 * both weightings and both aggregations (on- and off-bin), band edges, sums of sines (powers
 * add for rms, cubes for lines), window/step bookkeeping, chunking invariance, white noise of
 * known PSD against the numerically integrated formula, error paths.
 */
#include "pw_check.h"
#include "pw_test_common.h"
#include "polywear/signal.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int suite_ride(void);

#define PI 3.14159265358979323846

/* splitmix64 + Box-Muller: deterministic Gaussian noise. */
static uint64_t rng_state;
static uint64_t splitmix64(void)
{
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}
static double uniform01(void)
{
    return ((double)(splitmix64() >> 11) + 0.5) / 9007199254740992.0;
}
static double gauss(void)
{
    double u = uniform01(), v = uniform01();
    return sqrt(-2.0 * log(u)) * cos(2.0 * PI * v);
}

static void sine(double *x, size_t n, double fs, double amp, double f, double phase)
{
    for (size_t i = 0; i < n; i++) {
        x[i] = amp * sin(2.0 * PI * f * (double)i / fs + phase);
    }
}

static double wz_of(pw_context *ctx, pw_sperling_weighting w, pw_sperling_method m,
                    pw_ride_direction d, double fs, const double *x, size_t n)
{
    pw_sperling_config cfg;
    pw_sperling_config_init(&cfg);
    cfg.weighting = w;
    cfg.method = m;
    double wz = NAN;
    pw_status st = pw_sperling_wz(ctx, &cfg, d, fs, x, n, &wz);
    PW_CHECK(st == PW_OK, "pw_sperling_wz: %s", pw_context_message(ctx));
    return wz;
}

/* Reference B values computed independently (Python/numpy, the formulas of docs/ride.md). */
static void check_weights(void)
{
    static const struct {
        double f, rv, rl, tv, tl;
    } ref[] = {
        {1.0, 0.4891251062806939, 0.6114063828508673, 0.4767834287811047, 0.6437590704212102},
        {3.37, 0.7265343774921263, 0.908167971865158, 0.714821795711387, 0.9651615113814119},
        {5.0, 0.8128360938175386, 1.0160451172719234, 0.8152881949897309, 1.1008125258752193},
        {7.5, 0.6817448069751852, 0.8521810087189816, 0.6812692170671328, 0.8009459708831559},
        {11.9, 0.3968253270370463, 0.4960316587963079, 0.42937135529441145, 0.5047978808087117},
        {22.7, 0.18578734428245483, 0.23223418035306853, 0.24491651992033742, 0.26462972606271673},
    };
    for (size_t i = 0; i < sizeof ref / sizeof ref[0]; i++) {
        double f = ref[i].f;
        PW_CHECK_TOL(pw_sperling_weight(PW_SPERLING_RATIONAL, PW_RIDE_VERTICAL, f), ref[i].rv,
                     1e-14, 0, "B_v rational at %g Hz", f);
        PW_CHECK_TOL(pw_sperling_weight(PW_SPERLING_RATIONAL, PW_RIDE_LATERAL, f), ref[i].rl, 1e-14,
                     0, "B_l rational at %g Hz", f);
        PW_CHECK_TOL(pw_sperling_weight(PW_SPERLING_TABLE, PW_RIDE_VERTICAL, f), ref[i].tv, 1e-14,
                     0, "B_v table at %g Hz", f);
        PW_CHECK_TOL(pw_sperling_weight(PW_SPERLING_TABLE, PW_RIDE_LATERAL, f), ref[i].tl, 1e-14, 0,
                     "B_l table at %g Hz", f);
    }
    PW_CHECK(pw_sperling_weight(PW_SPERLING_RATIONAL, PW_RIDE_VERTICAL, 0.0) == 0.0, "B(0)");
    PW_CHECK(isnan(pw_sperling_weight(PW_SPERLING_RATIONAL, PW_RIDE_VERTICAL, -1.0)), "B(-1)");
    PW_CHECK(isnan(pw_sperling_weight((pw_sperling_weighting)7, PW_RIDE_VERTICAL, 2.0)),
             "unknown weighting");
    /* Sperling's table is continuous to within its printed precision at the breakpoints. */
    double below = pw_sperling_weight(PW_SPERLING_TABLE, PW_RIDE_VERTICAL, 5.9 - 1e-9);
    double above = pw_sperling_weight(PW_SPERLING_TABLE, PW_RIDE_VERTICAL, 5.9 + 1e-9);
    PW_CHECK_TOL(above, below, 0.01, 0, "table B_v continuity at 5.9 Hz");
    PW_CHECK(strcmp(pw_sperling_class(2.49), "excellent") == 0, "class 2.49");
    PW_CHECK(strcmp(pw_sperling_class(2.5), "tolerable") == 0, "class 2.5");
    PW_CHECK(strcmp(pw_sperling_class(2.99), "tolerable") == 0, "class 2.99");
    PW_CHECK(strcmp(pw_sperling_class(3.0), "poor") == 0, "class 3.0");
    PW_CHECK(strcmp(pw_sperling_class(NAN), "invalid") == 0, "class NaN");
}

/* Pure sines: both methods, both weightings, both directions, on-bin and off-bin. */
static void check_sines(pw_context *ctx)
{
    const double fs = 500.0;
    const size_t n = 2500; /* 5 s: bins every 0.2 Hz */
    double *x = malloc(n * sizeof *x);
    static const double freqs[] = {1.3, 3.37, 5.0, 7.5, 11.9, 22.7, 28.13};
    static const double amps[] = {0.2385, 0.04117, 1.7321};
    double worst_rms = 0, worst_lines = 0;
    for (size_t fi = 0; fi < sizeof freqs / sizeof freqs[0]; fi++) {
        for (size_t ai = 0; ai < 3; ai++) {
            double f = freqs[fi], a = amps[ai];
            sine(x, n, fs, a, f, 0.3 + 0.7 * (double)fi);
            for (int w = 0; w < 2; w++) {
                for (int d = 0; d < 2; d++) {
                    double ref = pow(
                        100.0 * a *
                            pw_sperling_weight((pw_sperling_weighting)w, (pw_ride_direction)d, f),
                        0.3);
                    double wr = wz_of(ctx, (pw_sperling_weighting)w, PW_SPERLING_RMS,
                                      (pw_ride_direction)d, fs, x, n);
                    double wl = wz_of(ctx, (pw_sperling_weighting)w, PW_SPERLING_LINES,
                                      (pw_ride_direction)d, fs, x, n);
                    /* rms: the Hann lobe averages B^2 over +-2 bins (bias ~ (B^2)''/B^2
                     * df^2/6, largest at low f and at the table's kinks); lines: exact up to
                     * the negative-frequency image. */
                    PW_CHECK_TOL(wr, ref, 2e-3, 0, "rms sine %g Hz a=%g w=%d d=%d", f, a, w, d);
                    PW_CHECK_TOL(wl, ref, 2e-4, 0, "lines sine %g Hz a=%g w=%d d=%d", f, a, w, d);
                    if (fabs(wr / ref - 1) > worst_rms) {
                        worst_rms = fabs(wr / ref - 1);
                    }
                    if (fabs(wl / ref - 1) > worst_lines) {
                        worst_lines = fabs(wl / ref - 1);
                    }
                }
            }
        }
    }
    fprintf(stderr, "ride: sine Wz max rel. error: rms %.2e, lines %.2e\n", worst_rms, worst_lines);
    free(x);
}

static void check_band_and_sums(pw_context *ctx)
{
    const double fs = 400.0;
    const size_t n = 2000;
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y), *s = malloc(n * sizeof *s);
    pw_sperling_config cfg;
    pw_sperling_config_init(&cfg);
    double w1, w2, w12, w33;

    /* Two sines: rms powers Wz^(1/0.15) add, lines cubes Wz^10 add. */
    sine(x, n, fs, 0.3127, 2.63, 0.1);
    sine(y, n, fs, 0.1913, 9.77, 1.9);
    for (size_t i = 0; i < n; i++) {
        s[i] = x[i] + y[i];
    }
    for (int m = 0; m < 2; m++) {
        cfg.method = (pw_sperling_method)m;
        pw_sperling_wz(ctx, &cfg, PW_RIDE_LATERAL, fs, x, n, &w1);
        pw_sperling_wz(ctx, &cfg, PW_RIDE_LATERAL, fs, y, n, &w2);
        pw_sperling_wz(ctx, &cfg, PW_RIDE_LATERAL, fs, s, n, &w12);
        double e = m == PW_SPERLING_RMS ? 1.0 / 0.15 : 10.0;
        PW_CHECK_TOL(pow(w12, e), pow(w1, e) + pow(w2, e), 1e-3, 0,
                     "two sines, method %d: sum of Wz^%g", m, e);
    }

    /* Upper edge: a 33 Hz line is outside the default band (0.5-30 Hz): adding it to the
     * 9.77 Hz line changes nothing; a band up to 40 Hz includes it. */
    sine(x, n, fs, 0.8231, 33.0, 0.4);
    for (size_t i = 0; i < n; i++) {
        s[i] = x[i] + y[i];
    }
    for (int m = 0; m < 2; m++) {
        cfg.method = (pw_sperling_method)m;
        cfg.band_hi_hz = 30.0;
        pw_sperling_wz(ctx, &cfg, PW_RIDE_VERTICAL, fs, y, n, &w2);
        pw_sperling_wz(ctx, &cfg, PW_RIDE_VERTICAL, fs, s, n, &w12);
        PW_CHECK_TOL(w12, w2, 1e-6, 0, "33 Hz outside the band, method %d", m);
        cfg.band_hi_hz = 40.0;
        pw_sperling_wz(ctx, &cfg, PW_RIDE_VERTICAL, fs, s, n, &w12);
        pw_sperling_wz(ctx, &cfg, PW_RIDE_VERTICAL, fs, x, n, &w33);
        double ref33 =
            pow(82.31 * pw_sperling_weight(PW_SPERLING_RATIONAL, PW_RIDE_VERTICAL, 33.0), 0.3);
        PW_CHECK_TOL(w33, ref33, 1e-3, 0, "33 Hz inside a 40 Hz band, method %d", m);
        double e = m == PW_SPERLING_RMS ? 1.0 / 0.15 : 10.0;
        PW_CHECK_TOL(pow(w12, e), pow(w2, e) + pow(w33, e), 2e-3, 0,
                     "33 + 9.77 Hz in a 40 Hz band, method %d", m);
    }
    cfg.band_hi_hz = 30.0;

    /* Lower edge, lines: a 0.4 Hz line is out of a 0.5 Hz band, a 0.6 Hz one is in. */
    cfg.method = PW_SPERLING_LINES;
    sine(x, n, fs, 0.5521, 0.4, 0.2);
    pw_sperling_wz(ctx, &cfg, PW_RIDE_VERTICAL, fs, x, n, &w1);
    PW_CHECK(w1 < 0.05, "0.4 Hz line below the band: Wz = %g", w1);
    sine(x, n, fs, 0.5521, 0.6, 0.2);
    pw_sperling_wz(ctx, &cfg, PW_RIDE_VERTICAL, fs, x, n, &w1);
    PW_CHECK_TOL(w1,
                 pow(55.21 * pw_sperling_weight(PW_SPERLING_RATIONAL, PW_RIDE_VERTICAL, 0.6), 0.3),
                 3e-3, 0, "0.6 Hz line inside the band");
    /* Scaling: Wz(k x) = k^0.3 Wz(x) for both methods. */
    for (int m = 0; m < 2; m++) {
        cfg.method = (pw_sperling_method)m;
        sine(x, n, fs, 0.2, 4.41, 0.0);
        for (size_t i = 0; i < n; i++) {
            x[i] += 0.1 * sin(0.37 * (double)i) + 0.05 * cos(1.91 * (double)i);
            y[i] = 3.7 * x[i];
        }
        pw_sperling_wz(ctx, &cfg, PW_RIDE_VERTICAL, fs, x, n, &w1);
        pw_sperling_wz(ctx, &cfg, PW_RIDE_VERTICAL, fs, y, n, &w2);
        PW_CHECK_TOL(w2, pow(3.7, 0.3) * w1, 1e-12, 0, "homogeneity, method %d", m);
    }
    free(x);
    free(y);
    free(s);
}

typedef struct {
    size_t n;
    double t0[64], t1[64], v[64], wz[64][2];
    int stop_at;
} collect;

static pw_status collect_cb(void *user, const pw_sperling_window *w)
{
    collect *c = user;
    if (c->stop_at >= 0 && (int)w->index == c->stop_at) {
        return PW_EDATA;
    }
    if (c->n < 64) {
        c->t0[c->n] = w->t_start_s;
        c->t1[c->n] = w->t_end_s;
        c->v[c->n] = w->speed_mps;
        for (size_t k = 0; k < w->n_channels && k < 2; k++) {
            c->wz[c->n][k] = w->wz[k];
        }
    }
    c->n++;
    return PW_OK;
}

static void check_bookkeeping(pw_context *ctx)
{
    const double fs = 200.0;
    const size_t n = 4741; /* 23.705 s */
    double *acc = malloc(2 * n * sizeof *acc), *v = malloc(n * sizeof *v),
           *t = malloc(n * sizeof *t);
    rng_state = 12345;
    for (size_t i = 0; i < n; i++) {
        acc[2 * i] = 0.3 * gauss();
        acc[2 * i + 1] = 0.2 * sin(2 * PI * 1.77 * (double)i / fs) + 0.05 * gauss();
        v[i] = 3.1 + 0.8 * (double)i / fs; /* speed ramp [m/s] */
        t[i] = 100.25 + (double)i / fs;
    }
    pw_ride_direction dirs[2] = {PW_RIDE_VERTICAL, PW_RIDE_LATERAL};
    const double steps[] = {2.0, 5.0, 7.0};
    for (size_t si = 0; si < 3; si++) {
        pw_sperling_config cfg;
        pw_sperling_config_init(&cfg);
        cfg.step_s = steps[si];
        collect a = {.stop_at = -1}, b = {.stop_at = -1};
        pw_sperling *sp = NULL;
        PW_CHECK(pw_sperling_create(ctx, &cfg, fs, 2, dirs, collect_cb, &a, &sp) == PW_OK,
                 "create");
        PW_CHECK(pw_sperling_window_samples(sp) == 1000, "window samples");
        PW_CHECK(pw_sperling_step_samples(sp) == (size_t)(steps[si] * fs), "step samples");
        PW_CHECK(pw_sperling_push(sp, acc, v, t, n) == PW_OK, "push all");
        /* Same data in uneven chunks, after a reset: identical windows bit for bit. */
        pw_sperling_destroy(sp);
        PW_CHECK(pw_sperling_create(ctx, &cfg, fs, 2, dirs, collect_cb, &b, &sp) == PW_OK,
                 "create");
        size_t off = 0, chunk = 1;
        while (off < n) {
            size_t m = chunk < n - off ? chunk : n - off;
            PW_CHECK(pw_sperling_push(sp, acc + 2 * off, v + off, t + off, m) == PW_OK, "push");
            off += m;
            chunk = chunk * 3 + 7;
        }
        pw_sperling_destroy(sp);
        size_t step = (size_t)(steps[si] * fs);
        size_t expect = (n - 1000) / step + 1;
        PW_CHECK(a.n == expect, "step %g s: %zu windows, expected %zu", steps[si], a.n, expect);
        PW_CHECK(b.n == a.n, "chunked: %zu windows vs %zu", b.n, a.n);
        for (size_t k = 0; k < a.n && k < b.n && k < 64; k++) {
            double ts = 100.25 + (double)(k * step) / fs;
            PW_CHECK_TOL(a.t0[k], ts, 0, 1e-9, "t_start of window %zu", k);
            PW_CHECK_TOL(a.t1[k], ts + 5.0, 0, 1e-9, "t_end of window %zu", k);
            /* Mean of the linear ramp over the window = its value at the mid sample. */
            double vm = 3.1 + 0.8 * ((double)(k * step) + 499.5) / fs;
            PW_CHECK_TOL(a.v[k], vm, 1e-12, 0, "mean speed of window %zu", k);
            PW_CHECK(a.wz[k][0] == b.wz[k][0] && a.wz[k][1] == b.wz[k][1],
                     "chunking changed Wz of window %zu", k);
        }
    }
    /* Without time/speed: t = index / fs, speed NaN. */
    {
        collect a = {.stop_at = -1};
        pw_sperling *sp = NULL;
        pw_sperling_create(ctx, NULL, fs, 2, dirs, collect_cb, &a, &sp);
        pw_sperling_push(sp, acc, NULL, NULL, 2500);
        PW_CHECK(a.n == 2, "windows without time: %zu", a.n);
        PW_CHECK_TOL(a.t0[1], 5.0, 0, 1e-12, "default time axis");
        PW_CHECK(isnan(a.v[0]), "speed NaN without a speed trace");
        /* Callback failure stops the push with its status. */
        pw_sperling_reset(sp);
        a.n = 0;
        a.stop_at = 1;
        PW_CHECK(pw_sperling_push(sp, acc, NULL, NULL, n) == PW_EDATA, "callback status");
        PW_CHECK(a.n == 1, "push stopped at the failing window (%zu)", a.n);
        /* Non-finite data. */
        acc[2 * 7 + 1] = NAN;
        pw_sperling_reset(sp);
        PW_CHECK(pw_sperling_push(sp, acc, NULL, NULL, 10) == PW_EDATA, "NaN sample");
        PW_CHECK(strstr(pw_context_message(ctx), "channel 1") != NULL, "message: %s",
                 pw_context_message(ctx));
        pw_sperling_destroy(sp);
    }
    free(acc);
    free(v);
    free(t);
}

/* White noise of variance s^2 at fs has the one-sided PSD G = 2 s^2 / fs. The mean over
 * windows of Wz^(1/0.15) must equal 2e4 * integral of B^2 G over the band, integrated here by
 * Simpson's rule on a fine grid (independent of the FFT grid). */
static void check_white_noise(pw_context *ctx)
{
    const double fs = 256.0, sigma = 0.4123;
    const size_t nwin = 1500, n = 1280 * nwin;
    double *x = malloc(n * sizeof *x);
    rng_state = 20260313;
    for (size_t i = 0; i < n; i++) {
        x[i] = sigma * gauss();
    }
    for (int w = 0; w < 2; w++) {
        for (int d = 0; d < 2; d++) {
            pw_sperling_config cfg;
            pw_sperling_config_init(&cfg);
            cfg.weighting = (pw_sperling_weighting)w;
            double sum = 0;
            for (size_t k = 0; k < nwin; k++) {
                double wz;
                pw_sperling_wz(ctx, &cfg, (pw_ride_direction)d, fs, x + k * 1280, 1280, &wz);
                sum += pow(wz, 1.0 / 0.15);
            }
            double mean = sum / (double)nwin;
            const size_t m = 20000;
            double h = (30.0 - 0.5) / (double)m, integ = 0;
            for (size_t i = 0; i <= m; i++) {
                double f = 0.5 + h * (double)i;
                double b = pw_sperling_weight((pw_sperling_weighting)w, (pw_ride_direction)d, f);
                double c = (i == 0 || i == m) ? 1 : (i % 2 ? 4 : 2);
                integ += c * b * b;
            }
            integ *= h / 3.0;
            double ref = 2e4 * integ * 2.0 * sigma * sigma / fs;
            /* 400 windows of ~150 weighted chi^2 bins: standard error ~0.5 %; the discrete
             * bin sum vs the integral adds < 0.2 % (band-edge half bins). */
            PW_CHECK_TOL(mean, ref, 0.02, 0, "white noise w=%d d=%d", w, d);
            fprintf(stderr,
                    "ride: white noise w=%d d=%d: mean Wz^(1/0.15) %.5g, integral %.5g "
                    "(%+.2f %%)\n",
                    w, d, mean, ref, 100 * (mean / ref - 1));
        }
    }
    free(x);
}

static void check_errors(pw_context *ctx)
{
    pw_sperling *sp = NULL;
    pw_ride_direction d = PW_RIDE_VERTICAL;
    pw_sperling_config cfg;
    pw_sperling_config_init(&cfg);
    PW_CHECK(pw_sperling_create(ctx, &cfg, 0.0, 1, &d, collect_cb, NULL, &sp) == PW_EINVAL, "fs 0");
    PW_CHECK(sp == NULL, "no object on failure");
    PW_CHECK(pw_sperling_create(ctx, &cfg, NAN, 1, &d, collect_cb, NULL, &sp) == PW_EINVAL,
             "fs NaN");
    cfg.window_s = 0.01;
    PW_CHECK(pw_sperling_create(ctx, &cfg, 500, 1, &d, collect_cb, NULL, &sp) == PW_EINVAL,
             "window of 5 samples");
    PW_CHECK(strstr(pw_context_message(ctx), "at least 8") != NULL, "msg: %s",
             pw_context_message(ctx));
    pw_sperling_config_init(&cfg);
    cfg.step_s = -1;
    PW_CHECK(pw_sperling_create(ctx, &cfg, 500, 1, &d, collect_cb, NULL, &sp) == PW_EINVAL,
             "negative step");
    pw_sperling_config_init(&cfg);
    cfg.band_lo_hz = 40;
    cfg.band_hi_hz = 30;
    PW_CHECK(pw_sperling_create(ctx, &cfg, 500, 1, &d, collect_cb, NULL, &sp) == PW_EINVAL,
             "inverted band");
    pw_sperling_config_init(&cfg);
    cfg.band_lo_hz = 300;
    cfg.band_hi_hz = 400;
    PW_CHECK(pw_sperling_create(ctx, &cfg, 500, 1, &d, collect_cb, NULL, &sp) == PW_EINVAL,
             "band above Nyquist");
    pw_sperling_config_init(&cfg);
    cfg.method = (pw_sperling_method)9;
    PW_CHECK(pw_sperling_create(ctx, &cfg, 500, 1, &d, collect_cb, NULL, &sp) == PW_EINVAL,
             "unknown method");
    pw_sperling_config_init(&cfg);
    pw_ride_direction bad = (pw_ride_direction)5;
    PW_CHECK(pw_sperling_create(ctx, &cfg, 500, 1, &bad, collect_cb, NULL, &sp) == PW_EINVAL,
             "bad direction");
    PW_CHECK(pw_sperling_create(ctx, &cfg, 500, 0, &d, collect_cb, NULL, &sp) == PW_EINVAL,
             "zero channels");
    PW_CHECK(pw_sperling_create(ctx, &cfg, 500, 1, &d, NULL, NULL, &sp) == PW_EINVAL,
             "no callback");
    double x[4] = {0};
    double wz;
    PW_CHECK(pw_sperling_wz(ctx, NULL, d, 500, x, 4, &wz) == PW_EINVAL, "4 samples");
    pw_sperling_destroy(NULL);
}

/* Allocation-failure injection: the n-th allocation fails. */
static void check_alloc_failures(void)
{
    pw_ride_direction dirs[2] = {PW_RIDE_VERTICAL, PW_RIDE_LATERAL};
    int failures = 0, succeeded = 0;
    for (long k = 0; k < 64 && !succeeded; k++) {
        pw_context *ctx = pw_context_create();
        pw_test_alloc fa;
        pw_test_alloc_use(ctx, &fa, k, 0);
        pw_sperling *sp = NULL;
        pw_status st = pw_sperling_create(ctx, NULL, 100.0, 2, dirs, collect_cb, NULL, &sp);
        if (st == PW_OK) {
            succeeded = 1;
            pw_sperling_destroy(sp);
        } else {
            failures++;
            PW_CHECK(st == PW_ENOMEM && sp == NULL, "allocation %ld: status %d", k, (int)st);
        }
        pw_context_destroy(ctx);
    }
    PW_CHECK(succeeded && failures >= 5, "every allocation of create failed once (%d)", failures);
}

int suite_ride(void)
{
    pw_context *ctx = pw_context_create();
    check_weights();
    check_sines(ctx);
    check_band_and_sums(ctx);
    check_bookkeeping(ctx);
    check_white_noise(ctx);
    check_errors(ctx);
    check_alloc_failures();
    pw_context_destroy(ctx);
    return pw_check_summary("ride");
}
