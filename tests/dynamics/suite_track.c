/*
 * suite_track.c — track irregularity (lib/dynamics/track.c) and the real inverse FFT
 * (lib/signal/irfft.c) through the public API:
 *   - pw_irfft against a direct cosine sum (1e-12 of the amplitude sum), odd and even n;
 *   - the spectra against the German formulas typed in here (Zhai 2020), the alignment
 *     coefficient that goes with the vertical one;
 *   - each component's variance over one period = sum S(Omega_k) dOmega (discrete
 *     orthogonality makes it exact to rounding), and the amplitude of single harmonics from a
 *     DFT of the realisation = sqrt(2 S dOmega);
 *   - the three components uncorrelated (normalised cross-covariance within 4 sigma of its
 *     random-phase distribution, which is narrow enough that equal phases would fail);
 *   - the vertical realisation bit for bit the direct cosine sum (a copy of it here);
 *   - the single-harmonic validation input, names, errors;
 *   - in the simulation: the rails at z_v +- b_c theta_c (cross-level antisymmetric), rail_y,
 *     a wheelset with a lateral DOF following a long sinusoidal alignment quasi-statically, and
 *     nothing lateral moving without alignment.
 */
#include "polywear/dynamics.h"
#include "polywear/model.h"
#include "polywear/signal.h"

#include "dynamics_test.h"
#include "pw_check.h"
#include "pw_test_common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* pw_sim_create followed by pw_sim_set_sample_fn (the callback is installed on the object). */
static pw_status sim_create_with(pw_context *ctx, const pw_model *m, const pw_sim_config *cfg,
                                 pw_sim **out, pw_sim_sample_fn fn, void *user)
{
    pw_status st = pw_sim_create(ctx, m, cfg, out);
    if (st == PW_OK) {
        pw_sim_set_sample_fn(*out, fn, user);
    }
    return st;
}

#define PI         3.14159265358979323846
#define MODEL_PATH PW_TEST_METRO_LIM

/* The German spectra, typed from the source (Zhai, Vehicle-Track Coupled Dynamics, 2020). */
static double s_vert(double av, double om)
{
    const double oc = 0.8246, orr = 0.0206;
    return av * oc * oc / ((om * om + orr * orr) * (om * om + oc * oc));
}

static double s_cross(double av, double om)
{
    const double oc = 0.8246, orr = 0.0206, os = 0.4380, b = 0.75;
    return av / (b * b) * oc * oc * om * om /
           ((om * om + orr * orr) * (om * om + oc * oc) * (om * om + os * os));
}

/* ---- a copy of the direct-sum vertical generator (the reference of bit identity) ---- */

static unsigned long long ref_splitmix64(unsigned long long *state)
{
    unsigned long long z = (*state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static void ref_vertical(double av, double length, double lambda_min, double lambda_max,
                         unsigned long long seed, size_t n, double *z)
{
    for (size_t j = 0; j < n; j++) {
        z[j] = 0.0;
    }
    double dom = 2.0 * PI / length;
    size_t k0 = (size_t)ceil(length / lambda_max - 1e-9);
    size_t k1 = (size_t)floor(length / lambda_min + 1e-9);
    if (k0 < 1) {
        k0 = 1;
    }
    unsigned long long state = seed;
    for (size_t k = k0; k <= k1; k++) {
        double om = dom * (double)k;
        double amp = sqrt(
            2.0 *
            (av * 0.8246 * 0.8246 / ((om * om + 0.0206 * 0.0206) * (om * om + 0.8246 * 0.8246))) *
            dom);
        double phase = 2.0 * PI * (double)(ref_splitmix64(&state) >> 11) * 0x1.0p-53;
        for (size_t j = 0; j < n; j++) {
            size_t kj = (k * j) % n;
            z[j] += amp * cos(2.0 * PI * (double)kj / (double)n + phase);
        }
    }
}

/* ---- inverse FFT ---------------------------------------------------------------------------- */

static void test_irfft(pw_context *ctx)
{
    const size_t sizes[] = {1000, 777, 2, 3, 4096};
    for (size_t t = 0; t < sizeof sizes / sizeof *sizes; t++) {
        size_t n = sizes[t], bins = n / 2 + 1;
        double *c = calloc(2 * bins, sizeof *c), *x = calloc(n, sizeof *x);
        unsigned long long st = 0x2385u + n;
        double asum = 0;
        for (size_t k = 0; k < bins; k++) {
            c[2 * k] = (double)(ref_splitmix64(&st) >> 11) * 0x1.0p-53 * 2.385 - 1.1925;
            c[2 * k + 1] = (double)(ref_splitmix64(&st) >> 11) * 0x1.0p-53 * 1.713 - 0.8565;
            asum += hypot(c[2 * k], c[2 * k + 1]);
        }
        pw_irfft *p = NULL;
        PW_CHECK(pw_irfft_create(ctx, n, &p) == PW_OK, "create %zu", n);
        PW_CHECK(pw_irfft_size(p) == n, "size");
        pw_irfft_execute(p, c, x);
        double err = 0;
        for (size_t j = 0; j < n; j++) {
            double d = 0;
            for (size_t k = 0; k < bins; k++) {
                double th = 2.0 * PI * (double)((k * j) % n) / (double)n;
                /* The sines of c_0 and the Nyquist term vanish on the grid. */
                int real_only = k == 0 || (n % 2 == 0 && k == n / 2);
                d += c[2 * k] * cos(th) + (real_only ? 0.0 : c[2 * k + 1] * sin(th));
            }
            err = fmax(err, fabs(x[j] - d));
        }
        if (n == 1000) {
            fprintf(stderr, "irfft n = %zu: max |fft - direct| = %.3g (amplitude sum %.4g)\n", n,
                    err, asum);
        }
        PW_CHECK(err <= 1e-12 * asum, "irfft n = %zu vs direct sum: %g (sum |c| %g)", n, err, asum);
        /* The one-shot call gives the same bits as the plan. */
        double *x2 = calloc(n, sizeof *x2);
        PW_CHECK(pw_irfft_once(ctx, n, c, x2) == PW_OK, "once");
        PW_CHECK(memcmp(x, x2, n * sizeof *x) == 0, "one-shot = planned, n = %zu", n);
        pw_irfft_destroy(p);
        free(c);
        free(x);
        free(x2);
    }
    pw_irfft *p = NULL;
    PW_CHECK(pw_irfft_create(ctx, 1, &p) == PW_EINVAL && !p, "n = 1 rejected");
    pw_irfft_destroy(NULL);
    PW_CHECK(pw_irfft_size(NULL) == 0, "size(NULL)");
}

/* ---- spectra and realisations -------------------------------------------------------------- */

static void test_spectra(pw_context *ctx)
{
    (void)ctx;
    const double oms[] = {0.0123, 0.2385, 0.8246, 3.217};
    for (size_t i = 0; i < 4; i++) {
        double om = oms[i];
        PW_CHECK_TOL(pw_track_psd(PW_TRACK_VERTICAL, 1.080e-6, 0, om), s_vert(1.080e-6, om), 1e-15,
                     0, "vertical S at %g", om);
        PW_CHECK_TOL(pw_track_psd(PW_TRACK_ALIGNMENT, 1.080e-6, 6.125e-7, om), s_vert(6.125e-7, om),
                     1e-15, 0, "alignment S at %g", om);
        PW_CHECK_TOL(pw_track_psd(PW_TRACK_CROSS_LEVEL, 4.032e-7, 0, om), s_cross(4.032e-7, om),
                     1e-15, 0, "cross-level S at %g", om);
    }
    PW_CHECK(isnan(pw_track_psd(3u, 1e-6, 1e-6, 0.5)), "two bits: NaN");
    PW_CHECK(pw_track_psd(PW_TRACK_CROSS_LEVEL, 1e-6, 0, 0.0) == 0.0, "cross-level S(0) = 0");
    PW_CHECK(pw_track_german_aa(4.032e-7) == 2.119e-7, "A_a low exact");
    PW_CHECK(pw_track_german_aa(1.080e-6) == 6.125e-7, "A_a high exact");
    PW_CHECK(pw_track_german_aa(0.0) == 0.0, "A_a(0) = 0");
    /* Between the levels: on the log-log line through both (geometric mean -> geometric mean). */
    double gm = sqrt(4.032e-7 * 1.080e-6);
    PW_CHECK_TOL(pw_track_german_aa(gm), sqrt(2.119e-7 * 6.125e-7), 1e-12, 0, "A_a log-log");
}

/* Variance over one period vs sum S dOmega; DFT amplitudes of a few harmonics. */
static void check_component(pw_context *ctx, const pw_sim_config *cfg, unsigned comp,
                            const char *name, double *x, size_t n)
{
    PW_CHECK(pw_track_realise(ctx, &cfg->track, comp, n, x) == PW_OK, "realise %s", name);
    double L = cfg->track.length_m, dom = 2 * PI / L;
    size_t k0 = (size_t)ceil(L / cfg->track.lambda_max_m - 1e-9);
    size_t k1 = (size_t)floor(L / cfg->track.lambda_min_m + 1e-9);
    double aa = isnan(cfg->track.aa) ? pw_track_german_aa(cfg->track.av) : cfg->track.aa;
    double ref = 0;
    for (size_t k = k0; k <= k1; k++) {
        double om = dom * (double)k;
        ref += (comp == PW_TRACK_VERTICAL    ? s_vert(cfg->track.av, om)
                : comp == PW_TRACK_ALIGNMENT ? s_vert(aa, om)
                                             : s_cross(cfg->track.av, om)) *
               dom;
    }
    double mean = 0, var = 0;
    for (size_t j = 0; j < n; j++) {
        mean += x[j];
    }
    mean /= (double)n;
    for (size_t j = 0; j < n; j++) {
        var += (x[j] - mean) * (x[j] - mean);
    }
    var /= (double)n;
    fprintf(stderr, "%s: rms %.4g (spectrum %.4g), var/ref - 1 = %.2g\n", name, sqrt(var),
            sqrt(ref), var / ref - 1);
    PW_CHECK_TOL(var, ref, 1e-10, 0, "%s: variance over one period = sum S dOmega", name);
    PW_CHECK(fabs(mean) < 1e-12 * sqrt(ref), "%s: zero mean (%g)", name, mean);
    /* Harmonic amplitudes: |2/n sum x_j e^{-i 2 pi k j/n}| = sqrt(2 S(Omega_k) dOmega). */
    const size_t ks[] = {k0, (k0 + k1) / 3, k1};
    for (size_t i = 0; i < 3; i++) {
        size_t k = ks[i];
        double re = 0, im = 0;
        for (size_t j = 0; j < n; j++) {
            double th = 2 * PI * (double)((k * j) % n) / (double)n;
            re += x[j] * cos(th);
            im -= x[j] * sin(th);
        }
        double om = dom * (double)k;
        double S = comp == PW_TRACK_VERTICAL    ? s_vert(cfg->track.av, om)
                   : comp == PW_TRACK_ALIGNMENT ? s_vert(aa, om)
                                                : s_cross(cfg->track.av, om);
        PW_CHECK_TOL(2.0 / (double)n * hypot(re, im), sqrt(2 * S * dom), 1e-9, 0,
                     "%s: amplitude of harmonic %zu", name, k);
    }
    /* Nothing outside the band (one harmonic below and above). */
    for (size_t k = k0 - 1; k <= k1 + 1; k += k1 - k0 + 2) {
        if (k == 0) {
            continue;
        }
        double re = 0, im = 0;
        for (size_t j = 0; j < n; j++) {
            double th = 2 * PI * (double)((k * j) % n) / (double)n;
            re += x[j] * cos(th);
            im -= x[j] * sin(th);
        }
        PW_CHECK(2.0 / (double)n * hypot(re, im) < 1e-12 * sqrt(ref), "%s: harmonic %zu empty",
                 name, k);
    }
}

/* Normalised cross-covariance of x and y and its standard deviation over random phases: with
 * x = sum A_k cos(. + a_k), y = sum B_k cos(. + b_k), rho = sum A_k B_k cos(a_k - b_k) / 2 /
 * sqrt(sum A^2/2 sum B^2/2), E rho = 0, E rho^2 = sum A_k^2 B_k^2 / 8 / (sum A^2/2 sum B^2/2). */
static double corr(const double *x, const double *y, size_t n)
{
    double sxy = 0, sxx = 0, syy = 0;
    for (size_t j = 0; j < n; j++) {
        sxy += x[j] * y[j];
        sxx += x[j] * x[j];
        syy += y[j] * y[j];
    }
    return sxy / sqrt(sxx * syy);
}

static void test_realisations(pw_context *ctx)
{
    pw_sim_config cfg;
    pw_sim_config_init(&cfg);
    cfg.track.av = 1.080e-6;
    cfg.track.aa = NAN;
    cfg.track.length_m = 400.0;
    cfg.track.lambda_min_m = 1.3;
    cfg.track.lambda_max_m = 60.0;
    cfg.track.seed = 20261213;
    size_t n = pw_track_grid_points(&cfg.track);
    PW_CHECK(n == (size_t)ceil(8 * 400.0 / 1.3), "grid points %zu", n);
    double *v = calloc(n, sizeof *v), *a = calloc(n, sizeof *a), *c = calloc(n, sizeof *c);
    double *r = calloc(n, sizeof *r);
    check_component(ctx, &cfg, PW_TRACK_VERTICAL, "vertical", v, n);
    check_component(ctx, &cfg, PW_TRACK_ALIGNMENT, "alignment", a, n);
    check_component(ctx, &cfg, PW_TRACK_CROSS_LEVEL, "cross-level", c, n);

    /* Bit identity of the vertical component with the direct cosine sum. */
    ref_vertical(cfg.track.av, cfg.track.length_m, cfg.track.lambda_min_m, cfg.track.lambda_max_m,
                 cfg.track.seed, n, r);
    PW_CHECK(memcmp(v, r, n * sizeof *v) == 0, "vertical realisation bit-identical");

    /* Independence: rho within 4 sigma of 0, with sigma from the amplitudes (computed from the
     * formulas). Equal phase streams would give rho = 1 for vertical vs alignment (the same
     * spectral shape), so the check can fail. */
    double dom = 2 * PI / cfg.track.length_m;
    size_t k0 = (size_t)ceil(cfg.track.length_m / cfg.track.lambda_max_m - 1e-9);
    size_t k1 = (size_t)floor(cfg.track.length_m / cfg.track.lambda_min_m + 1e-9);
    double aa = pw_track_german_aa(cfg.track.av);
    double sig[3];
    const double *xs[3] = {v, a, c};
    const char *names[3] = {"vertical/alignment", "vertical/cross-level", "alignment/cross-level"};
    for (int p = 0; p < 3; p++) {
        double num = 0, d1 = 0, d2 = 0;
        for (size_t k = k0; k <= k1; k++) {
            double om = dom * (double)k;
            double A2[3] = {2 * s_vert(cfg.track.av, om) * dom, 2 * s_vert(aa, om) * dom,
                            2 * s_cross(cfg.track.av, om) * dom};
            int i = p == 2 ? 1 : 0, j = p == 0 ? 1 : 2;
            num += A2[i] * A2[j] / 8;
            d1 += A2[i] / 2;
            d2 += A2[j] / 2;
        }
        sig[p] = sqrt(num / (d1 * d2));
        int i = p == 2 ? 1 : 0, j = p == 0 ? 1 : 2;
        double rho = corr(xs[i], xs[j], n);
        fprintf(stderr, "%s: rho = %.3g (sigma %.3g)\n", names[p], rho, sig[p]);
        PW_CHECK(sig[p] < 0.2, "%s: the test can discriminate (sigma %g)", names[p], sig[p]);
        PW_CHECK(fabs(rho) < 4 * sig[p], "%s uncorrelated: rho %g, sigma %g", names[p], rho,
                 sig[p]);
    }
    /* Over many seeds the mean of rho goes to 0 and its rms to sigma. */
    double m1 = 0, m2 = 0;
    const int seeds = 40;
    for (int s = 0; s < seeds; s++) {
        cfg.track.seed = 7919u * (unsigned)s + 11u;
        PW_CHECK(pw_track_realise(ctx, &cfg.track, PW_TRACK_VERTICAL, n, v) == PW_OK, "seed %d", s);
        PW_CHECK(pw_track_realise(ctx, &cfg.track, PW_TRACK_ALIGNMENT, n, a) == PW_OK, "seed %d",
                 s);
        double rho = corr(v, a, n);
        m1 += rho / seeds;
        m2 += rho * rho / seeds;
    }
    fprintf(stderr, "vertical/alignment over %d seeds: mean rho %.3g, rms %.3g (sigma %.3g)\n",
            seeds, m1, sqrt(m2), sig[0]);
    PW_CHECK(fabs(m1) < 4 * sig[0] / sqrt(seeds), "mean rho %g", m1);
    PW_CHECK(sqrt(m2) > 0.5 * sig[0] && sqrt(m2) < 1.6 * sig[0], "rms rho %g vs sigma %g", sqrt(m2),
             sig[0]);
    /* A different seed, a different track; the same seed, the same track. */
    cfg.track.seed = 5;
    PW_CHECK(pw_track_realise(ctx, &cfg.track, PW_TRACK_ALIGNMENT, n, a) == PW_OK, "seed 5");
    PW_CHECK(pw_track_realise(ctx, &cfg.track, PW_TRACK_ALIGNMENT, n, r) == PW_OK, "seed 5 again");
    PW_CHECK(memcmp(a, r, n * sizeof *a) == 0, "same seed, same alignment");
    cfg.track.seed = 6;
    PW_CHECK(pw_track_realise(ctx, &cfg.track, PW_TRACK_ALIGNMENT, n, r) == PW_OK, "seed 6");
    PW_CHECK(fabs(corr(a, r, n)) < 4 * sig[0], "seed 6 is another alignment");
    /* An explicit A_a scales the alignment only. */
    cfg.track.aa = 2.0 * aa;
    PW_CHECK(pw_track_realise(ctx, &cfg.track, PW_TRACK_ALIGNMENT, n, a) == PW_OK, "explicit A_a");
    double emax = 0, rmax = 0;
    for (size_t j = 0; j < n; j++) {
        emax = fmax(emax, fabs(a[j] - sqrt(2.0) * r[j]));
        rmax = fmax(rmax, fabs(r[j]));
    }
    PW_CHECK(emax < 1e-12 * rmax, "A_a x 2 -> amplitude x sqrt 2 (%g)", emax);

    /* The single-harmonic validation input. */
    pw_sim_config h;
    pw_sim_config_init(&h);
    h.track.length_m = 400.0;
    h.track.harmonic_wavelength_m = 80.0;
    h.track.harmonic_y_m = 3.217e-3;
    h.track.harmonic_cl_rad = -1.41e-3;
    size_t nh = pw_track_grid_points(&h.track);
    free(a);
    a = calloc(nh > n ? nh : n, sizeof *a);
    PW_CHECK(pw_track_realise(ctx, &h.track, PW_TRACK_ALIGNMENT, nh, a) == PW_OK, "harmonic");
    emax = 0;
    for (size_t j = 0; j < nh; j++) {
        double s = 400.0 * (double)j / (double)nh;
        emax = fmax(emax, fabs(a[j] - 3.217e-3 * cos(2 * PI * s / 80.0)));
    }
    PW_CHECK(emax < 1e-15, "harmonic alignment = y cos(2 pi s / wl): %g", emax);
    PW_CHECK(pw_track_realise(ctx, &h.track, PW_TRACK_CROSS_LEVEL, nh, a) == PW_OK &&
                 a[0] == -1.41e-3,
             "harmonic cross-level");
    PW_CHECK(pw_track_realise(ctx, &h.track, PW_TRACK_VERTICAL, nh, a) == PW_OK && a[0] == 0.0,
             "harmonic vertical of amplitude 0");

    /* Errors. */
    h.track.harmonic_wavelength_m = 70.0; /* does not divide 400 m */
    PW_CHECK(pw_track_realise(ctx, &h.track, PW_TRACK_ALIGNMENT, nh, a) == PW_EINVAL,
             "wl divides L");
    h.track.harmonic_wavelength_m = 80.0;
    h.track.harmonic_y_m = 0.06;
    PW_CHECK(pw_track_realise(ctx, &h.track, PW_TRACK_ALIGNMENT, nh, a) == PW_EINVAL, "amplitude");
    cfg.track.aa = NAN;
    PW_CHECK(pw_track_realise(ctx, &cfg.track, 3u, n, a) == PW_EINVAL, "two components at once");
    PW_CHECK(pw_track_realise(ctx, &cfg.track, PW_TRACK_ALIGNMENT, 600, a) == PW_EINVAL,
             "grid too coarse for the band");
    cfg.track.aa = 2e-3;
    PW_CHECK(pw_track_realise(ctx, &cfg.track, PW_TRACK_ALIGNMENT, n, a) == PW_EINVAL, "A_a range");
    cfg.track.aa = NAN;
    cfg.track.components = 8u;
    PW_CHECK(pw_track_realise(ctx, &cfg.track, PW_TRACK_ALIGNMENT, n, a) == PW_EINVAL, "bits");
    pw_sim_config none;
    pw_sim_config_init(&none);
    PW_CHECK(pw_track_realise(ctx, &none.track, PW_TRACK_VERTICAL, 64, a) == PW_EINVAL, "no track");
    free(v);
    free(a);
    free(c);
    free(r);
}

static void test_names(pw_context *ctx)
{
    unsigned c = 99;
    char buf[64];
    PW_CHECK(pw_track_components_parse(ctx, "vertical,lateral,cross-level", &c) == PW_OK &&
                 c == PW_TRACK_ALL,
             "all three");
    PW_CHECK(strcmp(pw_track_components_name(c, buf, sizeof buf), "vertical,lateral,cross-level") ==
                 0,
             "name %s", buf);
    PW_CHECK(pw_track_components_parse(ctx, "alignment", &c) == PW_OK && c == PW_TRACK_ALIGNMENT,
             "alignment = lateral");
    PW_CHECK(pw_track_components_parse(ctx, "none", &c) == PW_OK && c == 0, "none");
    PW_CHECK(strcmp(pw_track_components_name(0, buf, sizeof buf), "none") == 0, "none name");
    PW_CHECK(pw_track_components_parse(ctx, "all", &c) == PW_OK && c == PW_TRACK_ALL, "all");
    PW_CHECK(pw_track_components_parse(ctx, "vertical,lateal", &c) == PW_EINVAL, "typo");
    char msg[512];
    pw_context_format_error(ctx, msg, sizeof msg);
    PW_CHECK(strstr(msg, "did you mean 'lateral'") != NULL, "suggestion: %s", msg);
    PW_CHECK(pw_track_components_parse(ctx, "vertical,", &c) == PW_EINVAL, "empty word");
    pw_sim_config cfg;
    pw_sim_config_init(&cfg);
    PW_CHECK(cfg.track.components == PW_TRACK_ALL, "default: all three components");
    PW_CHECK(isnan(cfg.track.aa), "default A_a: from A_v");
    PW_CHECK(cfg.track.harmonic_wavelength_m == 0, "default: spectra");
}

/* ---- in the simulation ---------------------------------------------------------------------- */

typedef struct {
    size_t cap, n, n_dof;
    double *t, *z0, *z1, *y0, *y1, *q;
} rec;

static void rec_init(rec *r, size_t cap, size_t n_dof)
{
    memset(r, 0, sizeof *r);
    r->cap = cap;
    r->n_dof = n_dof;
    r->t = calloc(cap, sizeof *r->t);
    r->z0 = calloc(cap, sizeof *r->z0);
    r->z1 = calloc(cap, sizeof *r->z1);
    r->y0 = calloc(cap, sizeof *r->y0);
    r->y1 = calloc(cap, sizeof *r->y1);
    r->q = calloc(cap * n_dof, sizeof *r->q);
}

static void rec_free(rec *r)
{
    free(r->t);
    free(r->z0);
    free(r->z1);
    free(r->y0);
    free(r->y1);
    free(r->q);
}

static pw_status on_rec(void *user, const pw_sim_sample *s)
{
    rec *r = user;
    if (r->n < r->cap) {
        r->t[r->n] = s->t;
        r->z0[r->n] = s->wheels[0].rail_z;
        r->z1[r->n] = s->wheels[1].rail_z;
        r->y0[r->n] = s->wheels[0].rail_y;
        r->y1[r->n] = s->wheels[1].rail_y;
        memcpy(r->q + r->n * r->n_dof, s->q, r->n_dof * sizeof *s->q);
        r->n++;
    }
    return PW_OK;
}

static int run(pw_context *ctx, pw_model *m, pw_sim_config *cfg, double T, rec *r)
{
    pw_sim *sim = NULL;
    if (sim_create_with(ctx, m, cfg, &sim, on_rec, r) != PW_OK) {
        pw_test_report(ctx, "create");
        return 0;
    }
    pw_status st = pw_sim_advance(sim, T);
    if (st != PW_OK) {
        pw_test_report(ctx, "advance");
    }
    pw_sim_destroy(sim);
    return st == PW_OK;
}

static size_t dof_index(const pw_model *m, const char *name)
{
    for (size_t i = 0; i < pw_model_dof_count(m); i++) {
        if (strcmp(pw_model_dof_name(m, i), name) == 0) {
            return i;
        }
    }
    return (size_t)-1;
}

static double variance(const double *x, size_t n)
{
    double mean = 0, var = 0;
    for (size_t k = 0; k < n; k++) {
        mean += x[k] / (double)n;
    }
    for (size_t k = 0; k < n; k++) {
        var += (x[k] - mean) * (x[k] - mean) / (double)n;
    }
    return var;
}

/* The rails under wheelset 1 over one period: the cross-level alone is antisymmetric between
 * the rails, all three together are the sums of the single-component runs, rail_y is the same
 * under both wheels, and the variances are the spectra's (sampled over one period: the spline
 * between grid points, so 2e-3 as in test_dynamics.c). */
static void test_sim_rails(pw_context *ctx)
{
    pw_model *m = pw_test_load_model(ctx, NULL);
    if (!m) {
        PW_CHECK(0, "model");
        return;
    }
    const double L = 50.0, V = 50.0, av = 1.080e-6, bc = 0.7465;
    const size_t ns = 10000;
    pw_sim_config cfg;
    pw_sim_config_init(&cfg);
    cfg.speed.v_mps = V;
    cfg.contact.model = PW_SIM_CONTACT_NONE;
    cfg.contact.output_model = PW_SIM_CONTACT_SAME;
    cfg.profile.ramp_s = 0.0;
    cfg.track.av = av;
    cfg.track.length_m = L;
    cfg.track.lambda_min_m = 1.0;
    cfg.track.lambda_max_m = 25.0;
    cfg.track.seed = 20261213;
    size_t nd = pw_model_dof_count(m);
    rec all, vert, cross, lat;
    rec_init(&all, ns + 1, nd);
    rec_init(&vert, ns + 1, nd);
    rec_init(&cross, ns + 1, nd);
    rec_init(&lat, ns + 1, nd);
    PW_CHECK(cfg.track.components == PW_TRACK_ALL, "default: all three");
    int ok = run(ctx, m, &cfg, L / V, &all);
    cfg.track.components = PW_TRACK_VERTICAL;
    ok = ok && run(ctx, m, &cfg, L / V, &vert);
    cfg.track.components = PW_TRACK_CROSS_LEVEL;
    ok = ok && run(ctx, m, &cfg, L / V, &cross);
    cfg.track.components = PW_TRACK_ALIGNMENT;
    ok = ok && run(ctx, m, &cfg, L / V, &lat);
    PW_CHECK(ok && all.n == ns + 1 && vert.n == ns + 1, "runs");
    if (ok) {
        double e_anti = 0, e_sum = 0, e_dif = 0, e_y = 0, zmax = 0, ymax = 0, yv = 0;
        for (size_t k = 0; k < all.n; k++) {
            e_anti = fmax(e_anti, fabs(cross.z0[k] + cross.z1[k]));
            e_sum = fmax(e_sum, fabs(0.5 * (all.z0[k] + all.z1[k]) - vert.z0[k]));
            e_dif = fmax(e_dif, fabs(0.5 * (all.z0[k] - all.z1[k]) - cross.z0[k]));
            e_y = fmax(e_y, fabs(all.y0[k] - all.y1[k]) + fabs(all.y0[k] - lat.y0[k]));
            zmax = fmax(zmax, fabs(all.z0[k]));
            ymax = fmax(ymax, fabs(all.y0[k]));
            yv = fmax(yv, fabs(vert.y0[k]) + fabs(cross.y0[k]));
        }
        fprintf(stderr,
                "rails: cross-level antisymmetry %.3g, sum - vertical %.3g, difference - "
                "cross-level %.3g (of %.3g m)\n",
                e_anti, e_sum, e_dif, zmax);
        PW_CHECK(e_anti == 0.0, "cross-level alone: right rail = - left rail (%g)", e_anti);
        PW_CHECK(e_sum <= 1e-15 * zmax, "mean of the rails = vertical level (%g)", e_sum);
        PW_CHECK(e_dif <= 1e-15 * zmax, "half difference = b_c theta_c (%g)", e_dif);
        PW_CHECK(e_y == 0.0 && ymax > 0, "rail_y: both rails, as alone (%g, max %g)", e_y, ymax);
        PW_CHECK(yv == 0.0, "no rail_y without alignment");
        /* Variances against the spectra. */
        double dom = 2 * PI / L, rv = 0, ra = 0, rc = 0, aa = pw_track_german_aa(av);
        for (int k = 2; k <= 50; k++) {
            double om = dom * k;
            rv += s_vert(av, om) * dom;
            ra += s_vert(aa, om) * dom;
            rc += s_cross(av, om) * dom;
        }
        double vv = variance(vert.z0, ns), va = variance(lat.y0, ns);
        double vc = variance(cross.z0, ns) / (bc * bc);
        fprintf(stderr,
                "rails: var/ref - 1: vertical %.2g, alignment %.2g, cross-level %.2g (b_c %.4g)\n",
                vv / rv - 1, va / ra - 1, vc / rc - 1, bc);
        PW_CHECK_TOL(vv, rv, 2e-3, 0, "vertical variance under the wheel");
        PW_CHECK_TOL(va, ra, 2e-3, 0, "alignment variance under the wheel");
        PW_CHECK_TOL(vc, rc, 2e-3, 0, "cross-level variance (b_c theta_c)^2 / b_c^2");
    }
    rec_free(&all);
    rec_free(&vert);
    rec_free(&cross);
    rec_free(&lat);
    pw_model_destroy(m);
}

/* Twin: a single long-wavelength alignment y_r = A cos(2 pi s / wl) (wl 200 m >> the
 * kinematic wavelength 2 pi sqrt(R0 l0 / lambda) ~ 15 m), so the creep-guided wheelsets follow
 * the rail quasi-statically: y_w ~ y_r and yaw ~ y_r'. With the alignment off (the same
 * harmonic on the vertical level instead) no lateral coordinate moves. */
static void test_sim_follow(pw_context *ctx)
{
    pw_model *m = pw_test_load_model(ctx, NULL);
    if (!m) {
        PW_CHECK(0, "model");
        return;
    }
    const double V = 25.0, wl = 200.0, A = 4.1e-3, T = 10.0;
    size_t nd = pw_model_dof_count(m);
    size_t iy = dof_index(m, "wheelset_1.y"), ipsi = dof_index(m, "wheelset_1.yaw");
    size_t iy4 = dof_index(m, "wheelset_4.y");
    PW_CHECK(iy != (size_t)-1 && ipsi != (size_t)-1 && iy4 != (size_t)-1,
             "the model's wheelsets have lateral and yaw DOFs");
    if (iy == (size_t)-1 || ipsi == (size_t)-1 || iy4 == (size_t)-1) {
        pw_model_destroy(m);
        return;
    }
    pw_sim_config cfg;
    pw_sim_config_init(&cfg);
    cfg.speed.v_mps = V;
    cfg.output.dt_s = 2e-3;
    cfg.contact.output_model = PW_SIM_CONTACT_SAME;
    cfg.profile.ramp_s = 1.0; /* the rail is faded in: no lateral step at t = 0 */
    cfg.track.length_m = 1000.0;
    cfg.track.harmonic_wavelength_m = wl;
    cfg.track.harmonic_y_m = A;
    cfg.track.harmonic_z_m = 1.3e-3;
    cfg.track.components = PW_TRACK_ALIGNMENT;
    size_t ns = (size_t)(T / cfg.output.dt_s) + 2;
    rec r;
    rec_init(&r, ns, nd);
    PW_CHECK(run(ctx, m, &cfg, T, &r), "alignment run");
    /* After the fade-in: the wheelset's lateral coordinate against the rail under its
     * contacts (the recorded rail_y), its yaw amplitude against the rail direction's A k. */
    double ey = 0, ymax = 0, ey4 = 0, pmax = 0;
    for (size_t k = 0; k < r.n; k++) {
        if (r.t[k] < 2.5) {
            continue;
        }
        const double *q = r.q + k * nd;
        ey = fmax(ey, fabs(q[iy] - r.y0[k]));
        ymax = fmax(ymax, fabs(r.y0[k]));
        ey4 = fmax(ey4, fabs(q[iy4]));
        pmax = fmax(pmax, fabs(q[ipsi]));
    }
    double kk = 2 * PI / wl;
    fprintf(stderr,
            "follow alignment (A %.3g mm, wl %g m, %g m/s): max |y_w - y_r| = %.3g of %.3g mm "
            "(%.2g %%), max yaw %.4g mrad (A k = %.4g), wheelset 4 max |y| %.3g mm\n",
            1e3 * A, wl, V, 1e3 * ey, 1e3 * ymax, 100 * ey / A, 1e3 * pmax, 1e3 * A * kk,
            1e3 * ey4);
    PW_CHECK(ymax > 0.99 * A, "the rail moves by A (%g)", ymax);
    PW_CHECK(ey < 0.05 * A, "wheelset follows the rail: |y_w - y_r| %g of A %g", ey, A);
    PW_CHECK_TOL(pmax, A * kk, 0.1, 0, "yaw follows the rail direction");
    PW_CHECK_TOL(ey4, A, 0.05, 0, "wheelset 4 follows too");
    rec_free(&r);

    /* Alignment off: the same harmonic on the vertical level only. */
    cfg.track.components = PW_TRACK_VERTICAL;
    rec_init(&r, ns, nd);
    PW_CHECK(run(ctx, m, &cfg, 2.0, &r), "vertical run");
    double lat = 0, vert = 0;
    for (size_t k = 0; k < r.n; k++) {
        for (size_t i = 0; i < nd; i++) {
            const char *nm = pw_model_dof_name(m, i);
            size_t l = strlen(nm);
            double v = fabs(r.q[k * nd + i]);
            int lateral = (l > 2 && strcmp(nm + l - 2, ".y") == 0) ||
                          (l > 4 && strcmp(nm + l - 4, ".yaw") == 0) ||
                          (l > 5 && strcmp(nm + l - 5, ".roll") == 0);
            if (lateral) {
                lat = fmax(lat, v);
            } else if (l > 2 && strcmp(nm + l - 2, ".z") == 0) {
                vert = fmax(vert, v);
            }
        }
    }
    fprintf(stderr, "alignment off: max lateral/roll/yaw coordinate %.3g (vertical %.3g m)\n", lat,
            vert);
    PW_CHECK(vert > 1e-4, "the vertical harmonic moves the vehicle (%g)", vert);
    PW_CHECK(lat < 1e-12, "nothing lateral moves without alignment (%g)", lat);
    rec_free(&r);
    pw_model_destroy(m);
}

int suite_track(void)
{
    pw_context *ctx = pw_context_create();
    if (!ctx) {
        fprintf(stderr, "context\n");
        return 1;
    }
    test_irfft(ctx);
    test_spectra(ctx);
    test_realisations(ctx);
    test_names(ctx);
    test_sim_rails(ctx);
    test_sim_follow(ctx);
    pw_context_destroy(ctx);
    return pw_check_summary("dynamics track");
}
