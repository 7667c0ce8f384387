/*
 * suite_roughness.c — wheel roughness spectra: exact recovery of synthetic polygons (orders,
 * amplitudes, phases; any grid origin; open or closed profiles), Parseval, the 3.01 dB
 * peak/rms relation, one-third-octave band membership and power sums, resampling of
 * non-uniform profiles, error locations and allocation-failure injection.
 */
#include "pw_check.h"
#include "pw_test_common.h"

#include "polywear/signal.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TWO_PI 6.283185307179586
#define PI     3.141592653589793

typedef struct {
    size_t order;
    double amp_m, phase_rad;
} harmonic;

/* A realistic 9th-order polygon with a 4th and an eccentricity, plus a short-wave ripple. */
static const harmonic poly[] = {
    {1, 12.3e-6, 0.3}, {4, 37.1e-6, 1.234}, {9, 87.3e-6, -2.1}, {23, 3.7e-6, 2.9}};
#define NPOLY (sizeof poly / sizeof poly[0])

static double poly_eval(double theta)
{
    double r = 4.56e-6; /* offset: must not leak into the orders */
    for (size_t i = 0; i < NPOLY; i++) {
        r += poly[i].amp_m * cos((double)poly[i].order * theta - poly[i].phase_rad);
    }
    return r;
}

static double wrap_pi(double a)
{
    while (a > PI) {
        a -= TWO_PI;
    }
    while (a <= -PI) {
        a += TWO_PI;
    }
    return a;
}

static void check_poly(const pw_roughness_order *o, size_t n_orders, double rtol, double atol,
                       const char *what)
{
    for (size_t k = 1; k <= n_orders; k++) {
        double want = 0, phase = 0;
        for (size_t i = 0; i < NPOLY; i++) {
            if (poly[i].order == k) {
                want = poly[i].amp_m;
                phase = poly[i].phase_rad;
            }
        }
        PW_CHECK(o[k - 1].order == k, "%s: order field %zu", what, o[k - 1].order);
        PW_CHECK_TOL(o[k - 1].amplitude_m, want, rtol, atol, "%s: amplitude of order %zu", what, k);
        if (want > 0) {
            PW_CHECK_TOL(wrap_pi(o[k - 1].phase_rad - phase), 0.0, 0, rtol * 10 + 1e-10,
                         "%s: phase of order %zu", what, k);
            PW_CHECK_TOL(o[k - 1].a_m, want * cos(phase), rtol, atol, "%s: a_%zu", what, k);
            PW_CHECK_TOL(o[k - 1].b_m, want * sin(phase), rtol, atol, "%s: b_%zu", what, k);
        }
    }
}

static void test_exact_polygon(void)
{
    const double D = 0.7342;
    const size_t n = 720;
    double *th = malloc((n + 1) * sizeof *th), *r = malloc((n + 1) * sizeof *r);
    pw_roughness_order *o = malloc(400 * sizeof *o);
    pw_context *ctx = pw_context_create();
    pw_roughness_config cfg;
    pw_roughness_config_init(&cfg);
    cfg.wheel_diameter_m = D;
    cfg.max_order = 60;
    pw_roughness *rg = NULL;
    PW_CHECK(pw_roughness_create(ctx, &cfg, n + 1, &rg) == PW_OK, "create");
    pw_roughness_summary s;
    /* Three grids: origin 0 open, origin 17.3° open, origin −31.7° closed (n + 1 points). */
    const double origins[3] = {0.0, 17.3 * PI / 180, -31.7 * PI / 180};
    for (int g = 0; g < 3; g++) {
        size_t m = g == 2 ? n + 1 : n;
        for (size_t i = 0; i < m; i++) {
            th[i] = origins[g] + TWO_PI * (double)i / (double)n;
            r[i] = poly_eval(th[i]);
        }
        if (g == 2) {
            th[n] = origins[g] + TWO_PI; /* exactly one revolution later */
            r[n] = r[0];
        }
        pw_status st = pw_roughness_execute(rg, th, r, m, o, 400, &s);
        PW_CHECK(st == PW_OK, "execute grid %d: %s", g, pw_context_message(ctx));
        PW_CHECK(s.n_orders == 60 && s.grid_points == n && !s.resampled, "grid %d summary", g);
        PW_CHECK(s.closed == (g == 2), "grid %d closed flag %d", g, s.closed);
        char what[64];
        snprintf(what, sizeof what, "polygon grid %d", g);
        check_poly(o, s.n_orders, 1e-11, 1e-17, what);
        PW_CHECK_TOL(s.mean_m, 4.56e-6, 1e-10, 1e-18, "mean a_0");
        PW_CHECK_TOL(o[8].wavelength_m, PI * D / 9, 1e-15, 0, "wavelength of order 9");
        /* Levels: L = 20 log10(d / 1 µm), rms variant 20 log10(√2) = 3.0103 dB lower. */
        PW_CHECK_TOL(o[8].level_db, 20 * log10(87.3), 1e-12, 1e-12, "level of order 9");
        PW_CHECK_TOL(o[8].level_db - o[8].level_rms_db, 3.010299956639812, 0, 1e-12,
                     "peak - rms = 3.0103 dB");
        /* Parseval on the truncated polygon: all its power lies below order 60. */
        double ref = 0;
        for (size_t i = 0; i < NPOLY; i++) {
            ref += 0.5 * poly[i].amp_m * poly[i].amp_m;
        }
        PW_CHECK_TOL(s.orders_power_m2, ref, 1e-11, 0, "Σ d²/2");
        PW_CHECK_TOL(s.mean_square_m2, ref, 1e-11, 0, "mean square = Σ d²/2 (Parseval)");
    }
    fprintf(stderr, "roughness: polygon recovered, order 9 amplitude %.15g m (true 8.73e-05)\n",
            o[8].amplitude_m);
    pw_roughness_destroy(rg);
    pw_context_destroy(ctx);
    free(th);
    free(r);
    free(o);
}

static uint64_t rs;
static double urand(void)
{
    uint64_t z = (rs += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) / 9007199254740992.0;
}

/* Parseval on a random (white) profile with an odd grid: every order up to (N-1)/2. */
static void test_parseval_random(void)
{
    const size_t n = 721;
    double *th = malloc(n * sizeof *th), *r = malloc(n * sizeof *r);
    rs = 2385;
    for (size_t i = 0; i < n; i++) {
        th[i] = TWO_PI * (double)i / (double)n;
        r[i] = 1e-5 * (urand() - 0.5) + 3.3e-6;
    }
    pw_context *ctx = pw_context_create();
    pw_roughness_config cfg;
    pw_roughness_config_init(&cfg);
    cfg.wheel_diameter_m = 0.84;
    cfg.max_order = 360;
    pw_roughness *rg = NULL;
    pw_roughness_order *o = malloc(360 * sizeof *o);
    pw_roughness_summary s;
    PW_CHECK(pw_roughness_create(ctx, &cfg, n, &rg) == PW_OK, "create");
    PW_CHECK(pw_roughness_execute(rg, th, r, n, o, 360, &s) == PW_OK, "execute: %s",
             pw_context_message(ctx));
    PW_CHECK_TOL(s.orders_power_m2, s.mean_square_m2, 1e-12, 0, "Parseval on white profile");
    fprintf(stderr, "roughness: Parseval mean square %.15g vs Σ d²/2 %.15g m²\n", s.mean_square_m2,
            s.orders_power_m2);
    /* Bands: every order in exactly one band, inside its edges; band powers add up. */
    pw_roughness_band b[64];
    size_t nb = 0;
    PW_CHECK(pw_roughness_bands(ctx, o, 360, b, 64, &nb) == PW_OK && nb > 10, "bands: %zu", nb);
    double psum = 0;
    size_t ocount = 0, next_order = 1;
    for (size_t i = 0; i < nb; i++) {
        PW_CHECK_TOL(b[i].centre_m, pow(10.0, b[i].k / 10.0), 1e-15, 0, "centre 10^(k/10)");
        PW_CHECK_TOL(b[i].upper_m / b[i].lower_m, pow(10.0, 0.1), 1e-14, 0, "third octave");
        PW_CHECK(b[i].order_min == next_order, "band %d starts at order %zu, want %zu", b[i].k,
                 b[i].order_min, next_order);
        double p = 0;
        for (size_t k = b[i].order_min; k <= b[i].order_max; k++) {
            double lam = PI * 0.84 / (double)k;
            PW_CHECK(lam >= b[i].lower_m && lam < b[i].upper_m, "order %zu (%g m) in band %d", k,
                     lam, b[i].k);
            p += 0.5 * o[k - 1].amplitude_m * o[k - 1].amplitude_m;
        }
        /* Edges are exclusive on the other side: the neighbours are outside. */
        if (b[i].order_min > 1) {
            PW_CHECK(PI * 0.84 / (double)(b[i].order_min - 1) >= b[i].upper_m,
                     "order below band %d is outside", b[i].k);
        }
        PW_CHECK_TOL(b[i].rms_m * b[i].rms_m, p, 1e-12, 0, "band %d power", b[i].k);
        PW_CHECK_TOL(b[i].level_db, 10 * log10(p / 1e-12), 1e-12, 1e-12, "band %d level", b[i].k);
        if (i > 0) {
            PW_CHECK(b[i].k < b[i - 1].k, "bands from long to short wavelength");
        }
        psum += p;
        ocount += b[i].n_orders;
        next_order = b[i].order_max + 1;
    }
    PW_CHECK(ocount == 360, "all 360 orders banded, got %zu", ocount);
    PW_CHECK_TOL(psum, s.orders_power_m2, 1e-12, 0, "Σ band power = Σ order power");
    PW_CHECK(pw_roughness_bands(ctx, o, 360, b, 3, &nb) == PW_EINVAL, "band capacity checked");
    pw_roughness_destroy(rg);
    pw_context_destroy(ctx);
    free(th);
    free(r);
    free(o);
}

/* Single 9th-order polygon on D = 0.8123 m: λ = 0.28354 m, band k = −5 (0.2818..0.3548 m)
 * holds orders 8 and 9 only, its level is the rms level of order 9. */
static void test_band_by_hand(void)
{
    const size_t n = 360;
    double th[360], r[360];
    for (size_t i = 0; i < n; i++) {
        th[i] = TWO_PI * (double)i / (double)n;
        r[i] = 63.7e-6 * sin(9 * th[i]);
    }
    pw_context *ctx = pw_context_create();
    pw_roughness_config cfg;
    pw_roughness_config_init(&cfg);
    cfg.wheel_diameter_m = 0.8123;
    pw_roughness *rg = NULL;
    pw_roughness_order o[200];
    pw_roughness_summary s;
    PW_CHECK(pw_roughness_create(ctx, &cfg, n, &rg) == PW_OK, "create");
    PW_CHECK(pw_roughness_execute(rg, th, r, n, o, 200, &s) == PW_OK, "execute");
    PW_CHECK(s.n_orders == 179, "default max order (N-1)/2 = 179, got %zu", s.n_orders);
    PW_CHECK_TOL(s.depth_m, 63.7e-6, 1e-12, 0, "depth (max-min)/2 of a sine");
    PW_CHECK_TOL(o[8].phase_rad, PI / 2, 0, 1e-12, "sin(9θ) has phase π/2");
    pw_roughness_band b[64];
    size_t nb = 0;
    PW_CHECK(pw_roughness_bands(ctx, o, s.n_orders, b, 64, &nb) == PW_OK, "bands");
    int found = 0;
    for (size_t i = 0; i < nb; i++) {
        if (b[i].k == -5) {
            found = 1;
            PW_CHECK(b[i].order_min == 8 && b[i].order_max == 9, "band -5 holds %zu..%zu",
                     b[i].order_min, b[i].order_max);
            PW_CHECK_TOL(b[i].level_db, 20 * log10(63.7 / sqrt(2.0)), 1e-9, 1e-9,
                         "band level = rms level of order 9");
            PW_CHECK_TOL(b[i].level_db, o[8].level_db - 3.010299956639812, 1e-9, 1e-9,
                         "band level = peak level - 3.01 dB");
        }
    }
    PW_CHECK(found, "band k = -5 present");
    pw_roughness_destroy(rg);
    pw_context_destroy(ctx);
}

/* Non-uniform (jittered) angles, resampled onto a 3600-point grid by linear interpolation:
 * amplitudes within the interpolation error (~(nΔ)²/12 relative, < 1e-3 here). */
static void test_nonuniform(void)
{
    const size_t n = 900;
    double *th = malloc(n * sizeof *th), *r = malloc(n * sizeof *r);
    rs = 777;
    for (size_t i = 0; i < n; i++) {
        th[i] = 0.05 + TWO_PI * ((double)i + 0.3 * (urand() - 0.5)) / (double)n;
        r[i] = poly_eval(th[i]);
    }
    pw_context *ctx = pw_context_create();
    pw_roughness_config cfg;
    pw_roughness_config_init(&cfg);
    cfg.wheel_diameter_m = 0.73;
    cfg.grid_points = 3600;
    cfg.max_order = 30;
    pw_roughness *rg = NULL;
    pw_roughness_order o[30];
    pw_roughness_summary s;
    PW_CHECK(pw_roughness_create(ctx, &cfg, n, &rg) == PW_OK, "create");
    PW_CHECK(pw_roughness_execute(rg, th, r, n, o, 30, &s) == PW_OK, "execute: %s",
             pw_context_message(ctx));
    PW_CHECK(s.resampled && s.grid_points == 3600, "resampled onto 3600 points");
    check_poly(o, 30, 2e-3, 2e-8, "jittered");
    fprintf(stderr, "roughness: jittered profile, order 9 %.6g m (true 8.73e-05, %+.2g rel)\n",
            o[8].amplitude_m, o[8].amplitude_m / 87.3e-6 - 1);
    pw_roughness_destroy(rg);
    pw_context_destroy(ctx);
    free(th);
    free(r);
}

static void test_errors(void)
{
    pw_context *ctx = pw_context_create();
    pw_roughness_config cfg;
    pw_roughness_config_init(&cfg);
    pw_roughness *rg = NULL;
    PW_CHECK(pw_roughness_create(ctx, &cfg, 100, &rg) == PW_EINVAL && !rg, "diameter must be set");
    cfg.wheel_diameter_m = 0.73;
    cfg.data_file = "wheel7.csv";
    cfg.first_line = 2;
    cfg.angle_column = 1;
    cfg.angle_field = "angle_deg";
    cfg.deviation_column = 2;
    cfg.deviation_field = "deviation_mm";
    PW_CHECK(pw_roughness_create(ctx, &cfg, 100, &rg) == PW_OK, "create");
    double th[101], r[101];
    pw_roughness_order o[60];
    pw_roughness_summary s;
    for (size_t i = 0; i <= 100; i++) {
        th[i] = TWO_PI * (double)i / 100.0;
        r[i] = 1e-5 * cos(3 * th[i]);
    }
    /* Closed profile that does not close: 20 µm step at 360°. */
    r[100] = r[0] + 20e-6;
    PW_CHECK(pw_roughness_execute(rg, th, r, 101, o, 60, &s) == PW_EINVAL,
             "101 points exceed the capacity 100");
    pw_roughness_destroy(rg);
    PW_CHECK(pw_roughness_create(ctx, &cfg, 101, &rg) == PW_OK, "create 101");
    PW_CHECK(pw_roughness_execute(rg, th, r, 101, o, 60, &s) == PW_EDATA, "closure failure");
    PW_CHECK(pw_context_data_line(ctx) == 102 && pw_context_data_column(ctx) == 2,
             "closure error at line 102 col 2, got %zu:%zu", pw_context_data_line(ctx),
             pw_context_data_column(ctx));
    PW_CHECK(strcmp(pw_context_data_field(ctx), "deviation_mm") == 0 &&
                 strcmp(pw_context_data_file(ctx), "wheel7.csv") == 0,
             "field %s file %s", pw_context_data_field(ctx), pw_context_data_file(ctx));
    r[100] = r[0] + 2e-6; /* within the 5 µm tolerance */
    PW_CHECK(pw_roughness_execute(rg, th, r, 101, o, 60, &s) == PW_OK && s.closed,
             "closes within tolerance");
    PW_CHECK_TOL(s.closure_m, 2e-6, 1e-9, 0, "closure recorded");
    /* Angles not increasing at sample 38 (line 39, column 1). */
    double keep = th[37];
    th[37] = th[36];
    PW_CHECK(pw_roughness_execute(rg, th, r, 100, o, 60, &s) == PW_EDATA, "repeated angle");
    PW_CHECK(pw_context_data_line(ctx) == 39 && pw_context_data_column(ctx) == 1,
             "repeated angle at 39:1, got %zu:%zu", pw_context_data_line(ctx),
             pw_context_data_column(ctx));
    th[37] = keep;
    /* A NaN deviation at sample 12 → line 13, column 2. */
    double keepr = r[11];
    r[11] = NAN;
    PW_CHECK(pw_roughness_execute(rg, th, r, 100, o, 60, &s) == PW_EDATA, "NaN deviation");
    PW_CHECK(pw_context_data_line(ctx) == 13 && pw_context_data_column(ctx) == 2,
             "NaN at 13:2, got %zu:%zu", pw_context_data_line(ctx), pw_context_data_column(ctx));
    r[11] = keepr;
    /* Half a revolution only. */
    PW_CHECK(pw_roughness_execute(rg, th, r, 50, o, 60, &s) == PW_EDATA, "half revolution");
    PW_CHECK(strstr(pw_context_message(ctx), "revolution") != NULL, "message: %s",
             pw_context_message(ctx));
    /* More than one revolution. */
    th[99] = TWO_PI * 1.2;
    PW_CHECK(pw_roughness_execute(rg, th, r, 100, o, 60, &s) == PW_EDATA, "1.2 revolutions");
    th[99] = TWO_PI * 0.99;
    /* Room for too few orders. */
    PW_CHECK(pw_roughness_execute(rg, th, r, 100, o, 10, &s) == PW_EINVAL, "order capacity");
    pw_roughness_destroy(rg);
    cfg.max_order = 60;
    PW_CHECK(pw_roughness_create(ctx, &cfg, 101, &rg) == PW_OK, "create");
    PW_CHECK(pw_roughness_execute(rg, th, r, 100, o, 60, &s) == PW_EINVAL,
             "max order 60 above (100-1)/2");
    pw_roughness_destroy(rg);
    pw_roughness_destroy(NULL);
    pw_context_destroy(ctx);
}

/* Allocation-failure injection: failing the k-th allocation of create must return
 * PW_ENOMEM and free everything already allocated. */
static void test_alloc_failure(void)
{
    int failures = 0;
    for (int k = 0; k < 8; k++) {
        pw_context *ctx = pw_context_create();
        pw_test_alloc a;
        pw_test_alloc_use(ctx, &a, k, 0);
        pw_roughness_config cfg;
        pw_roughness_config_init(&cfg);
        cfg.wheel_diameter_m = 0.73;
        pw_roughness *rg = NULL;
        pw_status st = pw_roughness_create(ctx, &cfg, 360, &rg);
        if (st == PW_ENOMEM) {
            failures++;
            PW_CHECK(rg == NULL && a.live == 0, "allocation %d failed: %ld blocks leaked", k,
                     a.live);
            PW_CHECK(pw_context_status(ctx) == PW_ENOMEM, "ENOMEM recorded");
        } else {
            PW_CHECK(st == PW_OK, "create with countdown %d", k);
            pw_roughness_destroy(rg);
            PW_CHECK(a.live == 0, "no leak after destroy: %ld", a.live);
        }
        pw_context_set_allocator(ctx, NULL);
        pw_context_destroy(ctx);
    }
    PW_CHECK(failures == 5, "5 allocations in create fail one by one, got %d", failures);
}

/* Everything written to f as a string (caller frees). */
static char *slurp(FILE *f)
{
    long n = ftell(f);
    rewind(f);
    char *s = calloc((size_t)(n > 0 ? n : 0) + 1, 1);
    if (s && n > 0 && fread(s, 1, (size_t)n, f) != (size_t)n) {
        s[0] = '\0';
    }
    return s;
}

/* The order and band tables of `polywear roughness`: header and a hand-made row each. */
static void test_tables(void)
{
    pw_context *ctx = pw_context_create();
    pw_roughness_order o = {.order = 9,
                            .wavelength_m = 0.2548,
                            .a_m = -4.25e-5,
                            .b_m = 7.625e-5,
                            .amplitude_m = 8.73e-5,
                            .phase_rad = 2.0794,
                            .level_db = 38.82,
                            .level_rms_db = 35.8097};
    FILE *f = tmpfile();
    PW_CHECK(pw_roughness_orders_table_write(ctx, f, &o, 1) == PW_OK, "orders");
    char *got = slurp(f);
    const char *want = "order,wavelength_m,amplitude_m,level_db,level_rms_db,a_m,b_m,phase_rad\n"
                       "9,0.2548,8.73e-05,38.82,35.8097,-4.25e-05,7.625e-05,2.0794\n";
    PW_CHECK(got && strcmp(got, want) == 0, "order table\n got  %s want %s", got, want);
    free(got);
    fclose(f);
    pw_roughness_band b = {.k = -6,
                           .centre_m = 0.2511886432,
                           .lower_m = 0.2238721139,
                           .upper_m = 0.2818382931,
                           .order_min = 9,
                           .order_max = 10,
                           .n_orders = 2,
                           .rms_m = 6.25e-5,
                           .level_db = 35.917};
    f = tmpfile();
    PW_CHECK(pw_roughness_bands_table_write(ctx, f, &b, 1) == PW_OK, "bands");
    got = slurp(f);
    want = "wavelength_centre_m,wavelength_lower_m,wavelength_upper_m,order_min,order_max,"
           "n_orders,rms_m,level_db\n"
           "0.2511886432,0.2238721139,0.2818382931,9,10,2,6.25e-05,35.917\n";
    PW_CHECK(got && strcmp(got, want) == 0, "band table\n got  %s want %s", got, want);
    free(got);
    fclose(f);
    PW_CHECK(pw_roughness_orders_table_write(ctx, NULL, &o, 1) == PW_EINVAL, "NULL file");
    PW_CHECK(pw_roughness_bands_table_write(ctx, stdout, NULL, 1) == PW_EINVAL, "NULL bands");
    pw_context_destroy(ctx);
}

int suite_roughness(void);
int suite_roughness(void)
{
    test_tables();
    test_exact_polygon();
    test_parseval_random();
    test_band_by_hand();
    test_nonuniform();
    test_errors();
    test_alloc_failure();
    return pw_check_summary("roughness");
}
