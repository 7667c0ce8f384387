/*
 * suite_comfort.c — EN 12299 comfort: Wd against the published ISO 2631-1 Table 3 values,
 * analog and digital Wb/Wd against scipy (tests/reference/gen_comfort.py: one polynomial
 * ratio with scipy.signal.freqs; per-section scipy.signal.bilinear + sosfilt), digital vs
 * analog tolerance bands, continuous comfort and N_MV by hand on synthetic signals, errors.
 */
#include "pw_check.h"
#include "pw_test_common.h"
#include "polywear/signal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int suite_comfort(void);

#define PI 3.14159265358979323846

/* Read a numeric CSV with one header row into rows x cols (at most max_rows). */
static size_t read_csv(const char *path, double *data, size_t cols, size_t max_rows)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        return 0;
    }
    char line[4096];
    size_t rows = 0;
    if (!fgets(line, sizeof line, f)) {
        fclose(f);
        return 0;
    }
    while (rows < max_rows && fgets(line, sizeof line, f)) {
        char *p = line;
        for (size_t c = 0; c < cols; c++) {
            char *end;
            data[rows * cols + c] = strtod(p, &end);
            p = end + (*end == ',');
        }
        rows++;
    }
    fclose(f);
    return rows;
}

/* ISO 2631-1:1997 Table 3, Wd weighting factors x 1000 at the nominal one-third-octave
 * centre frequencies. */
static void check_iso_table(void)
{
    static const double f[] = {0.5, 0.63, 0.8,  1.0,  1.25, 1.6,  2.0,  2.5,  3.15, 4.0,  5.0, 6.3,
                               8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0};
    static const double wd[] = {853, 944, 992, 1011, 1008, 968,  890,  776,  642,  512,  409, 323,
                                253, 202, 161, 125,  100,  80.0, 63.2, 49.4, 38.8, 29.5, 21.1};
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++) {
        /* Half a unit of the table's last printed digit. */
        double half = wd[i] >= 100 ? 0.5 : 0.05;
        PW_CHECK_TOL(1000 * pw_comfort_weighting_analog(PW_WEIGHTING_WD, f[i]), wd[i], 0,
                     half + 1e-9, "Wd at %g Hz vs ISO 2631-1 Table 3", f[i]);
    }
    PW_CHECK(isnan(pw_comfort_weighting_analog((pw_comfort_weighting)5, 1.0)), "unknown");
    PW_CHECK(pw_comfort_weighting_analog(PW_WEIGHTING_WB, 0.0) == 0.0, "Wb(0) = 0");
}

static void check_against_scipy(pw_context *ctx)
{
    double ref[40 * 5];
    size_t n = read_csv(PW_TEST_DIR "/reference/comfort_weighting.csv", ref, 5, 40);
    PW_CHECK(n == 27, "comfort_weighting.csv rows: %zu", n);
    pw_weighting_filter *wb = NULL, *wd = NULL;
    PW_CHECK(pw_weighting_filter_create(ctx, PW_WEIGHTING_WB, 500.0, &wb) == PW_OK, "Wb");
    PW_CHECK(pw_weighting_filter_create(ctx, PW_WEIGHTING_WD, 500.0, &wd) == PW_OK, "Wd");
    if (!wb || !wd) {
        return;
    }
    PW_CHECK(pw_weighting_filter_sections(wb) == 4, "Wb has 4 biquads");
    PW_CHECK(pw_weighting_filter_sections(wd) == 3, "Wd has 3 biquads");
    double worst[2][3] = {{0}};
    for (size_t i = 0; i < n; i++) {
        double f = ref[i * 5];
        PW_CHECK_TOL(pw_comfort_weighting_analog(PW_WEIGHTING_WB, f), ref[i * 5 + 1], 1e-12, 0,
                     "Wb analog at %g Hz vs scipy", f);
        PW_CHECK_TOL(pw_comfort_weighting_analog(PW_WEIGHTING_WD, f), ref[i * 5 + 2], 1e-12, 0,
                     "Wd analog at %g Hz vs scipy", f);
        PW_CHECK_TOL(pw_weighting_filter_response(wb, f), ref[i * 5 + 3], 1e-9, 0,
                     "Wb digital at %g Hz vs scipy", f);
        PW_CHECK_TOL(pw_weighting_filter_response(wd, f), ref[i * 5 + 4], 1e-9, 0,
                     "Wd digital at %g Hz vs scipy", f);
        /* Digital vs analog at 500 Hz: bilinear warping of the 1/f^2 and 1/f asymptotes.
         * Stated tolerances: 0.5 % to 16 Hz, 1.5 % to 31.5 Hz, 6.5 % (0.6 dB) to 80 Hz. */
        double tol = f <= 16 ? 0.005 : (f <= 31.5 ? 0.015 : 0.065);
        if (f > 80) {
            continue;
        }
        for (int w = 0; w < 2; w++) {
            double an = pw_comfort_weighting_analog(w ? PW_WEIGHTING_WD : PW_WEIGHTING_WB, f);
            double dg = pw_weighting_filter_response(w ? wd : wb, f);
            PW_CHECK_TOL(dg, an, tol, 0, "weighting %d: digital vs analog at %g Hz", w, f);
            int band = f <= 16 ? 0 : (f <= 31.5 ? 1 : 2);
            if (fabs(dg / an - 1) > worst[w][band]) {
                worst[w][band] = fabs(dg / an - 1);
            }
        }
    }
    fprintf(stderr,
            "comfort: digital/analog at fs 500 Hz, max rel. error <=16 / <=31.5 / <=80 Hz: "
            "Wb %.1e %.1e %.1e, Wd %.1e %.1e %.1e\n",
            worst[0][0], worst[0][1], worst[0][2], worst[1][0], worst[1][1], worst[1][2]);

    /* Time domain: the deterministic 4-sine signal of gen_comfort.py through both filters. */
    static double sig[2000 * 4];
    size_t m = read_csv(PW_TEST_DIR "/reference/comfort_filtered.csv", sig, 4, 2000);
    PW_CHECK(m == 2000, "comfort_filtered.csv rows: %zu", m);
    double x[2000], yb[2000], yd[2000], maxdiff = 0;
    for (size_t i = 0; i < m; i++) {
        double t = (double)i / 500.0;
        x[i] = 0.7311 * sin(2 * PI * 1.37 * t + 0.3) + 0.4127 * sin(2 * PI * 6.91 * t + 1.1) +
               0.2219 * sin(2 * PI * 23.3 * t + 2.0) + 0.1 * sin(2 * PI * 71.7 * t);
    }
    pw_weighting_filter_reset(wb);
    pw_weighting_filter_reset(wd);
    /* In two calls: the state carries over. */
    pw_weighting_filter_apply(wb, x, yb, 777);
    pw_weighting_filter_apply(wb, x + 777, yb + 777, m - 777);
    memcpy(yd, x, sizeof x);
    pw_weighting_filter_apply(wd, yd, yd, m); /* in place */
    for (size_t i = 0; i < m; i++) {
        PW_CHECK_TOL(x[i], sig[i * 4 + 1], 1e-12, 1e-14, "input sample %zu", i);
        PW_CHECK_TOL(yb[i], sig[i * 4 + 2], 0, 1e-10, "Wb output sample %zu vs sosfilt", i);
        PW_CHECK_TOL(yd[i], sig[i * 4 + 3], 0, 1e-10, "Wd output sample %zu vs sosfilt", i);
        if (fabs(yb[i] - sig[i * 4 + 2]) > maxdiff) {
            maxdiff = fabs(yb[i] - sig[i * 4 + 2]);
        }
    }
    fprintf(stderr, "comfort: Wb filter output vs scipy sosfilt: max |diff| %.2e m/s^2\n", maxdiff);
    pw_weighting_filter_destroy(wb);
    pw_weighting_filter_destroy(wd);

    /* Higher sample rate: warping falls as fs^-2; at 2 kHz within 0.5 % up to 80 Hz. */
    pw_weighting_filter_create(ctx, PW_WEIGHTING_WB, 2000.0, &wb);
    pw_weighting_filter_create(ctx, PW_WEIGHTING_WD, 2000.0, &wd);
    for (double f = 0.5; f <= 80.0; f *= 1.2589254117941673) {
        PW_CHECK_TOL(pw_weighting_filter_response(wb, f),
                     pw_comfort_weighting_analog(PW_WEIGHTING_WB, f), 0.005, 0,
                     "Wb at 2 kHz, %g Hz", f);
        PW_CHECK_TOL(pw_weighting_filter_response(wd, f),
                     pw_comfort_weighting_analog(PW_WEIGHTING_WD, f), 0.005, 0,
                     "Wd at 2 kHz, %g Hz", f);
    }
    pw_weighting_filter_destroy(wb);
    pw_weighting_filter_destroy(wd);
}

typedef struct {
    size_t nb, nz;
    double cc[100][3], arms[100][3], t0[100], t1[100], v[100];
    pw_comfort_zone zone[4];
} sink;

static pw_status on_block(void *user, const pw_comfort_block *b)
{
    sink *s = user;
    if (s->nb < 100) {
        memcpy(s->cc[s->nb], b->cc, sizeof b->cc);
        memcpy(s->arms[s->nb], b->a_rms, sizeof b->a_rms);
        s->t0[s->nb] = b->t_start_s;
        s->t1[s->nb] = b->t_end_s;
        s->v[s->nb] = b->speed_mps;
    }
    s->nb++;
    return PW_OK;
}

static pw_status on_zone(void *user, const pw_comfort_zone *z)
{
    sink *s = user;
    if (s->nz < 4) {
        s->zone[s->nz] = *z;
    }
    s->nz++;
    return PW_OK;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int warned;
static void count_warning(void *user, pw_message_level level, const char *text)
{
    (void)user;
    (void)text;
    if (level == PW_MSG_WARNING) {
        warned++;
    }
}

/* Continuous comfort and N_MV on a synthetic lateral + vertical record. */
static void check_comfort(pw_context *ctx)
{
    const double fs = 200.0;
    const size_t bn = 1000, nblocks = 70, n = bn * nblocks + 321; /* + partial block */
    double *acc = malloc(2 * n * sizeof *acc), *spd = malloc(n * sizeof *spd);
    const double fy = 1.3, ay = 0.2, fz = 5.7;
    for (size_t i = 0; i < n; i++) {
        double t = (double)i / fs;
        size_t k = i / bn;
        double az = 0.3 + 0.01 * (double)(k % 60); /* rises through each zone */
        acc[2 * i] = ay * sin(2 * PI * fy * t + 0.4);
        acc[2 * i + 1] = az * sin(2 * PI * fz * t);
        spd[i] = 12.5 + 0.001 * (double)i;
    }
    pw_comfort_axis axes[2] = {PW_COMFORT_Y, PW_COMFORT_Z};
    sink s;
    memset(&s, 0, sizeof s);
    pw_comfort *cm = NULL;
    PW_CHECK(pw_comfort_create(ctx, NULL, fs, 2, axes, on_block, on_zone, &s, &cm) == PW_OK,
             "create: %s", pw_context_message(ctx));
    if (!cm) {
        return;
    }
    PW_CHECK(pw_comfort_push(cm, acc, spd, NULL, n) == PW_OK, "push");
    PW_CHECK(pw_comfort_finish(cm) == PW_OK, "finish");
    PW_CHECK(s.nb == nblocks, "%zu blocks, expected %zu", s.nb, nblocks);
    PW_CHECK(s.nz == 2, "%zu zones, expected 2", s.nz);

    /* Independent block rms: the same filters applied here, rms summed here. */
    pw_weighting_filter *wd = NULL, *wb = NULL;
    pw_weighting_filter_create(ctx, PW_WEIGHTING_WD, fs, &wd);
    pw_weighting_filter_create(ctx, PW_WEIGHTING_WB, fs, &wb);
    double *y = malloc(n * sizeof *y), *z = malloc(n * sizeof *z);
    for (size_t i = 0; i < n; i++) {
        y[i] = acc[2 * i];
        z[i] = acc[2 * i + 1];
    }
    /* pw_comfort starts each filter at the steady state of its first sample. */
    pw_weighting_filter_prime(wd, y[0]);
    pw_weighting_filter_prime(wb, z[0]);
    pw_weighting_filter_apply(wd, y, y, n);
    pw_weighting_filter_apply(wb, z, z, n);
    double ry[70], rz[70];
    for (size_t k = 0; k < nblocks; k++) {
        double sy = 0, sz = 0;
        for (size_t i = k * bn; i < (k + 1) * bn; i++) {
            sy += y[i] * y[i];
            sz += z[i] * z[i];
        }
        ry[k] = sqrt(sy / (double)bn);
        rz[k] = sqrt(sz / (double)bn);
        PW_CHECK_TOL(s.arms[k][PW_COMFORT_Y], ry[k], 1e-12, 0, "a_YP block %zu", k);
        PW_CHECK_TOL(s.cc[k][PW_COMFORT_Y], 4 * ry[k], 1e-12, 0, "C_Cy = 4 a_YP, block %zu", k);
        PW_CHECK_TOL(s.cc[k][PW_COMFORT_Z], 2 * rz[k], 1e-12, 0, "C_Cz = 2 a_ZP, block %zu", k);
        PW_CHECK(isnan(s.cc[k][PW_COMFORT_X]), "absent X axis is NaN");
        PW_CHECK_TOL(s.t0[k], 5.0 * (double)k, 0, 1e-9, "block start");
        PW_CHECK_TOL(s.t1[k], 5.0 * (double)(k + 1), 0, 1e-9, "block end");
        PW_CHECK_TOL(s.v[k], 12.5 + 0.001 * ((double)(k * bn) + 499.5), 1e-12, 0, "speed");
        /* By hand for a steady sine away from the start-up transient and the amplitude drop
         * at each zone start: a_P = |W(f)| A / sqrt 2. */
        if (k % 60 != 0) {
            double az = 0.3 + 0.01 * (double)(k % 60);
            PW_CHECK_TOL(rz[k], pw_weighting_filter_response(wb, fz) * az / sqrt(2.0), 2e-3, 0,
                         "Wb rms of a %g Hz sine, block %zu", fz, k);
            PW_CHECK_TOL(ry[k], pw_weighting_filter_response(wd, fy) * ay / sqrt(2.0), 2e-3, 0,
                         "Wd rms of a %g Hz sine, block %zu", fy, k);
        }
    }
    /* N_MV of zone 0 from the 60 block values: P95 by linear interpolation at rank
     * 0.95 * 59 = 56.05 of the sorted values. */
    double sy[60], sz[60];
    memcpy(sy, ry, sizeof sy);
    memcpy(sz, rz, sizeof sz);
    qsort(sy, 60, sizeof sy[0], cmp);
    qsort(sz, 60, sizeof sz[0], cmp);
    double py = sy[56] + 0.05 * (sy[57] - sy[56]), pz = sz[56] + 0.05 * (sz[57] - sz[56]);
    PW_CHECK(s.zone[0].complete == 1 && s.zone[0].n_blocks == 60, "zone 0 complete");
    PW_CHECK_TOL(s.zone[0].a_p95[PW_COMFORT_Y], py, 1e-12, 0, "a_YP95");
    PW_CHECK_TOL(s.zone[0].a_p95[PW_COMFORT_Z], pz, 1e-12, 0, "a_ZP95");
    PW_CHECK(isnan(s.zone[0].a_p95[PW_COMFORT_X]), "a_XP95 absent");
    PW_CHECK_TOL(s.zone[0].n_mv, 6 * sqrt(py * py + pz * pz), 1e-12, 0, "N_MV zone 0");
    /* Fully by hand: the z amplitude at rank 56.05 is 0.3 + 0.01 * 56.05 = 0.8605 m/s^2. */
    double hy = pw_weighting_filter_response(wd, fy) * ay / sqrt(2.0);
    double hz = pw_weighting_filter_response(wb, fz) * 0.8605 / sqrt(2.0);
    PW_CHECK_TOL(s.zone[0].n_mv, 6 * sqrt(hy * hy + hz * hz), 2e-3, 0, "N_MV by hand");
    fprintf(stderr, "comfort: N_MV zone 0 = %.6f, by hand %.6f (%s)\n", s.zone[0].n_mv,
            6 * sqrt(hy * hy + hz * hz), pw_comfort_class(s.zone[0].n_mv));
    /* Zone 1: the final partial zone of 10 blocks (the trailing 321 samples are dropped). */
    PW_CHECK(s.zone[1].complete == 0 && s.zone[1].n_blocks == 10, "zone 1 partial: %d %zu",
             s.zone[1].complete, s.zone[1].n_blocks);
    PW_CHECK_TOL(s.zone[1].t_start_s, 300.0, 0, 1e-9, "zone 1 start");
    PW_CHECK_TOL(s.zone[1].t_end_s, 350.0, 0, 1e-9, "zone 1 end");
    double tz[10];
    memcpy(tz, rz + 60, sizeof tz);
    qsort(tz, 10, sizeof tz[0], cmp);
    /* rank 0.95 * 9 = 8.55 */
    PW_CHECK_TOL(s.zone[1].a_p95[PW_COMFORT_Z], tz[8] + 0.55 * (tz[9] - tz[8]), 1e-12, 0,
                 "a_ZP95 of the partial zone");

    PW_CHECK(strcmp(pw_comfort_class(0.99), "very comfortable") == 0, "class 0.99");
    PW_CHECK(strcmp(pw_comfort_class(1.0), "comfortable") == 0, "class 1");
    PW_CHECK(strcmp(pw_comfort_class(3.9), "medium") == 0, "class 3.9");
    PW_CHECK(strcmp(pw_comfort_class(4.5), "uncomfortable") == 0, "class 4.5");
    PW_CHECK(strcmp(pw_comfort_class(5.0), "very uncomfortable") == 0, "class 5");

    /* NaN input. */
    pw_comfort_reset(cm);
    acc[2 * 3 + 1] = INFINITY;
    PW_CHECK(pw_comfort_push(cm, acc, NULL, NULL, 10) == PW_EDATA, "Inf sample");
    pw_comfort_destroy(cm);
    pw_weighting_filter_destroy(wd);
    pw_weighting_filter_destroy(wb);
    free(acc);
    free(spd);
    free(y);
    free(z);
}

static void check_errors(pw_context *ctx)
{
    pw_comfort *cm = NULL;
    pw_comfort_axis twice[2] = {PW_COMFORT_Z, PW_COMFORT_Z};
    PW_CHECK(pw_comfort_create(ctx, NULL, 500, 2, twice, NULL, NULL, NULL, &cm) == PW_EINVAL,
             "axis twice");
    PW_CHECK(strstr(pw_context_message(ctx), "twice") != NULL, "msg %s", pw_context_message(ctx));
    pw_comfort_axis z = PW_COMFORT_Z;
    PW_CHECK(pw_comfort_create(ctx, NULL, -1, 1, &z, NULL, NULL, NULL, &cm) == PW_EINVAL, "fs");
    PW_CHECK(pw_comfort_create(ctx, NULL, 500, 0, &z, NULL, NULL, NULL, &cm) == PW_EINVAL,
             "no channel");
    pw_comfort_config cfg;
    pw_comfort_config_init(&cfg);
    cfg.percentile = 120;
    PW_CHECK(pw_comfort_create(ctx, &cfg, 500, 1, &z, NULL, NULL, NULL, &cm) == PW_EINVAL,
             "percentile");
    pw_comfort_config_init(&cfg);
    cfg.zone_s = 2;
    PW_CHECK(pw_comfort_create(ctx, &cfg, 500, 1, &z, NULL, NULL, NULL, &cm) == PW_EINVAL,
             "zone shorter than a block");
    PW_CHECK(cm == NULL, "no object on failure");
    pw_weighting_filter *f = NULL;
    PW_CHECK(pw_weighting_filter_create(ctx, PW_WEIGHTING_WB, 2.0, &f) == PW_EINVAL, "fs 2 Hz");
    PW_CHECK(pw_weighting_filter_create(ctx, (pw_comfort_weighting)3, 500, &f) == PW_EINVAL,
             "bad weighting");
    /* 200 Hz: the 100 Hz low-pass cannot be digitised; it is dropped with a warning. */
    warned = 0;
    pw_context_set_message_handler(ctx, count_warning, NULL);
    PW_CHECK(pw_weighting_filter_create(ctx, PW_WEIGHTING_WB, 200.0, &f) == PW_OK, "Wb 200 Hz");
    PW_CHECK(f && pw_weighting_filter_sections(f) == 3, "3 sections at 200 Hz");
    PW_CHECK(warned == 1, "one warning (%d)", warned);
    pw_context_set_message_handler(ctx, NULL, NULL);
    pw_weighting_filter_destroy(f);
    pw_weighting_filter_destroy(NULL);
    pw_comfort_destroy(NULL);
}

/* The n-th allocation of pw_comfort_create fails: PW_ENOMEM, nothing leaked (ASan build). */
static void check_alloc_failures(void)
{
    pw_comfort_axis axes[3] = {PW_COMFORT_X, PW_COMFORT_Y, PW_COMFORT_Z};
    int failures = 0, succeeded = 0;
    for (long k = 0; k < 64 && !succeeded; k++) {
        pw_context *ctx = pw_context_create();
        pw_test_alloc fa;
        pw_test_alloc_use(ctx, &fa, k, 0);
        pw_comfort *cm = NULL;
        pw_status st = pw_comfort_create(ctx, NULL, 500.0, 3, axes, NULL, NULL, NULL, &cm);
        if (st == PW_OK) {
            succeeded = 1;
            pw_comfort_destroy(cm);
        } else {
            failures++;
            PW_CHECK(st == PW_ENOMEM && cm == NULL, "allocation %ld: status %d", k, (int)st);
        }
        pw_context_destroy(ctx);
    }
    PW_CHECK(succeeded && failures >= 5, "every allocation failed once (%d)", failures);
}

static pw_status first_block(void *user, const pw_comfort_block *b)
{
    double *out = user;
    if (b->index == 0) {
        out[0] = b->a_rms[PW_COMFORT_Z];
    }
    return PW_OK;
}

/* A constant offset (gravity in an IMU's z axis) must not change the weighted rms: the
 * filters start at the steady state of the first sample, and their high-pass removes DC. */
static void check_offset_no_transient(pw_context *ctx)
{
    const double fs = 250.0;
    const size_t n = 5 * 250 * 3;
    double *x = malloc(n * sizeof *x), *xo = malloc(n * sizeof *xo);
    for (size_t i = 0; i < n; i++) {
        double t = (double)i / fs;
        x[i] = 0.385 * sin(2 * PI * 4.3 * t);
        xo[i] = x[i] + 9.80665;
    }
    pw_comfort_axis axis = PW_COMFORT_Z;
    double bare[1] = {NAN}, offset[1] = {NAN};
    pw_comfort *a = NULL, *b = NULL;
    PW_CHECK(pw_comfort_create(ctx, NULL, fs, 1, &axis, first_block, NULL, bare, &a) == PW_OK &&
                 pw_comfort_create(ctx, NULL, fs, 1, &axis, first_block, NULL, offset, &b) == PW_OK,
             "create: %s", pw_context_message(ctx));
    if (a && b) {
        PW_CHECK(pw_comfort_push(a, x, NULL, NULL, n) == PW_OK, "push bare");
        PW_CHECK(pw_comfort_push(b, xo, NULL, NULL, n) == PW_OK, "push offset");
        PW_CHECK_TOL(offset[0], bare[0], 1e-9, 1e-12, "block 0 with a 1 g offset");
        /* Without priming the offset's step response would dominate block 0. */
        PW_CHECK(bare[0] > 0.1 && bare[0] < 0.385, "plausible weighted rms %g", bare[0]);
    }
    pw_comfort_destroy(a);
    pw_comfort_destroy(b);
    free(x);
    free(xo);
}

int suite_comfort(void)
{
    pw_context *ctx = pw_context_create();
    check_iso_table();
    check_against_scipy(ctx);
    check_comfort(ctx);
    check_offset_no_transient(ctx);
    check_errors(ctx);
    check_alloc_failures();
    pw_context_destroy(ctx);
    return pw_check_summary("comfort");
}
