/*
 * suite_harmonics.c — the periodic-profile core (lib/signal/harmonics.c, periodic_spline.c):
 *   - forward/inverse round trips and Parseval (odd, even, tiny and large grids), the FFT
 *     against the direct sum;
 *   - one convention: a polygon depth cos(nθ − φ) gives d_n = depth, φ_n = φ through
 *     pw_harmonics, pw_roughness and pw_polygon_profile (and back through pw_irfft);
 *   - the smoothing spline against an independent dense least-squares solution on the
 *     B-spline basis (tests/reference/gen_smoothing_spline.py, scipy), its gain properties
 *     (λ = 0 identity, constants pass, monotone in the order, cut-off at 1/2, continuous limit)
 *     and truncation;
 *   - the periodic cubic spline: reproduces a periodic cubic spline exactly, agrees with
 *     scipy's periodic CubicSpline (value, slope, curvature, far from [0, 2π)), C² across 0/2π;
 *   - error paths (code and message), allocation-failure injection, no allocation in execute.
 */
#include "pw_check.h"
#include "pw_test_common.h"

#include "polywear/dynamics.h"
#include "polywear/signal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TWO_PI 6.283185307179586
#define PI     3.141592653589793

static unsigned long long rng_state = 0x2385ULL;

/* splitmix64 uniform in [-1, 1). */
static double urand(void)
{
    unsigned long long z = (rng_state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-52 - 1.0;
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

static double max_abs(const double *x, size_t n)
{
    double m = 0;
    for (size_t i = 0; i < n; i++) {
        m = fmax(m, fabs(x[i]));
    }
    return m;
}

/* ---- transforms ---------------------------------------------------------------------------- */

static void test_round_trip(pw_context *ctx)
{
    const size_t sizes[] = {2, 3, 4, 45, 64, 1000, 777, 4096};
    double worst_rt = 0, worst_parseval = 0, worst_direct = 0, worst_coef = 0;
    for (size_t t = 0; t < sizeof sizes / sizeof *sizes; t++) {
        size_t n = sizes[t], m = n / 2;
        double *r = malloc(n * sizeof *r), *r2 = malloc(n * sizeof *r2);
        double *a = malloc((m + 1) * sizeof *a), *b = malloc((m + 1) * sizeof *b);
        double *a2 = malloc((m + 1) * sizeof *a2), *b2 = malloc((m + 1) * sizeof *b2);
        double *work = malloc(2 * n * sizeof *work);
        for (size_t k = 0; k < n; k++) {
            r[k] = 2.385e-4 * urand() + 0.713e-4;
        }
        pw_harmonics *h = NULL;
        PW_CHECK(pw_harmonics_create(ctx, n, &h) == PW_OK && h, "create %zu", n);
        PW_CHECK(pw_harmonics_size(h) == n, "size %zu", n);
        PW_CHECK(pw_harmonics_forward(h, r, m, a, b) == PW_OK, "forward %zu", n);
        PW_CHECK(b[0] == 0.0 && (n % 2 || b[m] == 0.0), "b_0 and the Nyquist sine are 0");
        PW_CHECK(pw_harmonics_inverse(h, a, b, m, r2) == PW_OK, "inverse %zu", n);
        double scale = max_abs(r, n), err = 0;
        for (size_t k = 0; k < n; k++) {
            err = fmax(err, fabs(r2[k] - r[k]));
        }
        worst_rt = fmax(worst_rt, err / scale);
        PW_CHECK(err <= 1e-13 * scale, "round trip n = %zu: %g of %g", n, err, scale);
        /* Parseval: mean square on the grid = a_0² + Σ (a_i² + b_i²)/2, the Nyquist cosine
         * counted once in full. */
        double ms = 0, ps = a[0] * a[0];
        for (size_t k = 0; k < n; k++) {
            ms += r[k] * r[k];
        }
        ms /= (double)n;
        for (size_t i = 1; i <= m; i++) {
            ps += 2 * i == n ? a[i] * a[i] : 0.5 * (a[i] * a[i] + b[i] * b[i]);
        }
        worst_parseval = fmax(worst_parseval, fabs(ps - ms) / ms);
        PW_CHECK_TOL(ps, ms, 1e-13, 0, "Parseval n = %zu", n);
        /* The direct sum gives the same harmonics to rounding. */
        PW_CHECK(pw_harmonics_direct(ctx, r, n, m, work, a2, b2) == PW_OK, "direct %zu", n);
        double derr = 0;
        for (size_t i = 0; i <= m; i++) {
            derr = fmax(derr, fmax(fabs(a2[i] - a[i]), fabs(b2[i] - b[i])));
        }
        worst_direct = fmax(worst_direct, derr / scale);
        PW_CHECK(derr <= 1e-13 * scale, "FFT vs direct n = %zu: %g", n, derr);
        /* Coefficients -> grid -> coefficients. */
        for (size_t i = 0; i <= m; i++) {
            a[i] = 1.3e-5 * urand();
            b[i] = i == 0 || 2 * i == n ? 0.0 : 0.9e-5 * urand();
        }
        PW_CHECK(pw_harmonics_inverse(h, a, b, m, r) == PW_OK, "inverse");
        PW_CHECK(pw_harmonics_forward(h, r, m, a2, b2) == PW_OK, "forward");
        double cerr = 0;
        for (size_t i = 0; i <= m; i++) {
            cerr = fmax(cerr, fmax(fabs(a2[i] - a[i]), fabs(b2[i] - b[i])));
        }
        worst_coef = fmax(worst_coef, cerr / 1.3e-5);
        PW_CHECK(cerr <= 1e-13 * 1.3e-5, "coefficient round trip n = %zu: %g", n, cerr);
        pw_harmonics_destroy(h);
        free(r);
        free(r2);
        free(a);
        free(b);
        free(a2);
        free(b2);
        free(work);
    }
    fprintf(stderr,
            "harmonics: round trip %.2g, Parseval %.2g, FFT vs direct %.2g, coefficients %.2g "
            "(worst relative, n = 2..4096)\n",
            worst_rt, worst_parseval, worst_direct, worst_coef);
}

/* ---- one convention ------------------------------------------------------------------------ */

static void test_convention(pw_context *ctx)
{
    const pw_polygon poly[] = {
        {1, 12.3e-6, 0.3}, {4, 37.1e-6, 1.234}, {9, 87.3e-6, -2.1}, {23, 3.7e-6, 2.9}};
    const size_t np = sizeof poly / sizeof *poly, n = 720, m = 60;
    double *r = calloc(n, sizeof *r), *r2 = calloc(n, sizeof *r2), *th = calloc(n, sizeof *th);
    double a[61], b[61];
    PW_CHECK(pw_polygon_profile(ctx, poly, np, n, r) == PW_OK, "polygon profile");
    /* pw_polygon_profile is the core's pw_harmonic_add, term by term: the same bits. */
    for (size_t i = 0; i < np; i++) {
        pw_harmonic_add(n, poly[i].order, poly[i].depth, poly[i].phase, r2);
    }
    PW_CHECK(memcmp(r, r2, n * sizeof *r) == 0, "pw_polygon_profile = pw_harmonic_add");
    /* The phase is where the crest is: order 9 with φ = 9 θ_40 peaks on grid point 40. */
    {
        pw_polygon one = {9, 87.3e-6, 9.0 * TWO_PI * 40.0 / (double)n};
        PW_CHECK(pw_polygon_profile(ctx, &one, 1, n, r2) == PW_OK, "single order");
        size_t kmax = 0;
        for (size_t k = 1; k < n; k++) {
            kmax = r2[k] > r2[kmax] ? k : kmax;
        }
        PW_CHECK(kmax % 80 == 40 && fabs(r2[40] - 87.3e-6) <= 1e-18, "crest at θ = φ/n: k = %zu",
                 kmax);
    }
    pw_harmonics *h = NULL;
    PW_CHECK(pw_harmonics_create(ctx, n, &h) == PW_OK, "create");
    PW_CHECK(pw_harmonics_forward(h, r, m, a, b) == PW_OK, "forward");
    pw_roughness_config cfg;
    pw_roughness_config_init(&cfg);
    cfg.wheel_diameter_m = 0.73;
    cfg.max_order = m;
    pw_roughness *rg = NULL;
    pw_roughness_order o[60];
    pw_roughness_summary s;
    for (size_t k = 0; k < n; k++) {
        th[k] = TWO_PI * (double)k / (double)n;
    }
    PW_CHECK(pw_roughness_create(ctx, &cfg, n, &rg) == PW_OK, "roughness create");
    PW_CHECK(pw_roughness_execute(rg, th, r, n, o, m, &s) == PW_OK, "roughness");
    double worst_d = 0, worst_phi = 0;
    for (size_t i = 1; i <= m; i++) {
        double want = 0, phase = 0;
        for (size_t p = 0; p < np; p++) {
            if ((size_t)poly[p].order == i) {
                want = poly[p].depth;
                phase = poly[p].phase;
            }
        }
        double d, phi;
        pw_harmonic_polar(a[i], b[i], &d, &phi);
        PW_CHECK_TOL(d, want, 0, 1e-12 * 87.3e-6, "pw_harmonics d_%zu", i);
        PW_CHECK_TOL(o[i - 1].amplitude_m, want, 0, 1e-12 * 87.3e-6, "pw_roughness d_%zu", i);
        PW_CHECK_TOL(o[i - 1].a_m, a[i], 0, 1e-13 * 87.3e-6, "a_%zu agree", i);
        PW_CHECK_TOL(o[i - 1].b_m, b[i], 0, 1e-13 * 87.3e-6, "b_%zu agree", i);
        worst_d = fmax(worst_d, fmax(fabs(d - want), fabs(o[i - 1].amplitude_m - want)));
        if (want > 0) {
            double e1 = fabs(wrap_pi(phi - phase)), e2 = fabs(wrap_pi(o[i - 1].phase_rad - phase));
            worst_phi = fmax(worst_phi, fmax(e1, e2));
            PW_CHECK(e1 <= 1e-12, "pw_harmonics phase %zu: %.17g vs %.17g", i, phi, phase);
            PW_CHECK(e2 <= 1e-12, "pw_roughness phase %zu: %.17g vs %.17g", i, o[i - 1].phase_rad,
                     phase);
            /* And back: (a, b) = rect(d, φ) is the same harmonic. */
            double ra, rb;
            pw_harmonic_rect(want, phase, &ra, &rb);
            PW_CHECK_TOL(ra, a[i], 0, 1e-12 * 87.3e-6, "rect a_%zu", i);
            PW_CHECK_TOL(rb, b[i], 0, 1e-12 * 87.3e-6, "rect b_%zu", i);
        }
    }
    fprintf(stderr,
            "harmonics: polygon through pw_harmonics and pw_roughness: |Δd| <= %.2g m, |Δφ| <= "
            "%.2g rad\n",
            worst_d, worst_phi);
    /* pw_irfft (interleaved, same convention) rebuilds the polygon. */
    size_t bins = n / 2 + 1;
    double *c = calloc(2 * bins, sizeof *c), *x = calloc(n, sizeof *x);
    for (size_t p = 0; p < np; p++) {
        size_t k = (size_t)poly[p].order;
        pw_harmonic_rect(poly[p].depth, poly[p].phase, &c[2 * k], &c[2 * k + 1]);
    }
    PW_CHECK(pw_irfft_once(ctx, n, c, x) == PW_OK, "irfft");
    double err = 0;
    for (size_t k = 0; k < n; k++) {
        err = fmax(err, fabs(x[k] - r[k]));
    }
    PW_CHECK(err <= 1e-13 * 87.3e-6 * 4, "pw_irfft rebuilds the polygon: %g", err);
    /* A grid that starts at θ0: rotate moves the origin back to θ = 0. */
    double theta0 = 0.3017;
    double *rs = calloc(n, sizeof *rs), *work = calloc(2 * n, sizeof *work);
    for (size_t p = 0; p < np; p++) {
        /* r(θ0 + ψ) on the grid ψ_k: order·θ0 folded into the phase. */
        pw_harmonic_add(n, poly[p].order, poly[p].depth, poly[p].phase - poly[p].order * theta0,
                        rs);
    }
    double a3[61], b3[61];
    PW_CHECK(pw_harmonics_direct(ctx, rs, n, m, work, a3, b3) == PW_OK, "direct");
    pw_harmonics_rotate(m, theta0, a3, b3);
    double rerr = 0;
    for (size_t i = 1; i <= m; i++) {
        rerr = fmax(rerr, fmax(fabs(a3[i] - a[i]), fabs(b3[i] - b[i])));
    }
    PW_CHECK(rerr <= 1e-12 * 87.3e-6, "rotate: origin θ0 back to 0: %g", rerr);
    memcpy(a3, a, sizeof a3);
    pw_harmonics_rotate(m, 0.0, a3, b3);
    PW_CHECK(memcmp(a3, a, sizeof a3) == 0, "rotate by 0 leaves the bits");
    pw_roughness_destroy(rg);
    pw_harmonics_destroy(h);
    free(r);
    free(r2);
    free(th);
    free(c);
    free(x);
    free(rs);
    free(work);
}

/* ---- smoothing spline ---------------------------------------------------------------------- */

/* Reference rows of tests/reference/harmonics/smoothing_spline.csv, one (case, λ) group at a
 * time. */
static void test_smoothing_reference(pw_context *ctx)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/reference/harmonics/smoothing_spline.csv", PW_TEST_DIR);
    FILE *f = fopen(path, "r");
    PW_CHECK(f != NULL, "open %s", path);
    if (!f) {
        return;
    }
    char line[512];
    if (!fgets(line, sizeof line, f)) {
        fclose(f);
        return;
    }
    enum { CAP = 256 };
    double y[CAP], s[CAP], mid[CAP], smid[CAP], out[CAP], m[CAP], work[2 * CAP];
    char cas[32] = "", cur[32] = "";
    size_t n = 0, rows = 0, groups = 0;
    double lam = -1, cur_lam = -1, worst_knot = 0, worst_mid = 0;
    int more = 1;
    while (more) {
        size_t gn = 0, k = 0;
        double th = 0, yy = 0, ss = 0, tm = 0, sm = 0;
        more = fgets(line, sizeof line, f) != NULL;
        int ok = more && sscanf(line, "%31[^,],%zu,%lf,%zu,%lf,%lf,%lf,%lf,%lf", cas, &gn, &lam, &k,
                                &th, &yy, &ss, &tm, &sm) == 9;
        PW_CHECK(!more || ok, "parse %s", line);
        int new_group = !more || strcmp(cas, cur) != 0 || lam != cur_lam;
        if (new_group && rows > 0) {
            /* Evaluate the finished group. */
            pw_harmonics *h = NULL;
            PW_CHECK(pw_harmonics_create(ctx, n, &h) == PW_OK, "create %zu", n);
            PW_CHECK(pw_harmonics_smooth(h, y, cur_lam, n / 2, out) == PW_OK, "smooth");
            double scale = max_abs(y, n), ek = 0, em = 0;
            for (size_t i = 0; i < n; i++) {
                ek = fmax(ek, fabs(out[i] - s[i]));
            }
            /* Between the knots the smoothing spline is the periodic cubic spline through its
             * knot values. */
            PW_CHECK(pw_periodic_spline_fit(ctx, out, n, m, work) == PW_OK, "fit");
            for (size_t i = 0; i < n; i++) {
                em = fmax(em, fabs(pw_periodic_spline_eval(out, m, n, mid[i]) - smid[i]));
            }
            PW_CHECK(ek <= 1e-10 * scale, "%s λ = %g: knots differ by %g (scale %g)", cur, cur_lam,
                     ek, scale);
            PW_CHECK(em <= 1e-10 * scale, "%s λ = %g: mid-interval values differ by %g", cur,
                     cur_lam, em);
            worst_knot = fmax(worst_knot, ek / scale);
            worst_mid = fmax(worst_mid, em / scale);
            pw_harmonics_destroy(h);
            groups++;
            rows = 0;
        }
        if (!more) {
            break;
        }
        if (new_group) {
            snprintf(cur, sizeof cur, "%s", cas);
            cur_lam = lam;
            n = gn;
        }
        PW_CHECK(gn <= CAP && k == rows && gn == n, "row order in %s", path);
        if (gn > CAP || k != rows) {
            break;
        }
        y[k] = yy;
        s[k] = ss;
        mid[k] = tm;
        smid[k] = sm;
        rows++;
    }
    fclose(f);
    PW_CHECK(groups == 15, "15 reference groups (3 grids x 5 λ), got %zu", groups);
    fprintf(stderr,
            "harmonics: smoothing spline vs dense B-spline least squares (scipy): knots %.2g, "
            "mid-interval %.2g of max|y| (%zu groups)\n",
            worst_knot, worst_mid, groups);
}

static void test_smoothing_properties(pw_context *ctx)
{
    const size_t n = 256, half = n / 2;
    double r[256], out[256], a[129], b[129], a2[129], b2[129];
    for (size_t k = 0; k < n; k++) {
        double t = TWO_PI * (double)k / (double)n;
        r[k] = 2.385e-5 * cos(3 * t - 0.4) + 1.1e-5 * sin(17 * t) + 0.7e-5 * urand();
    }
    pw_harmonics *h = NULL;
    PW_CHECK(pw_harmonics_create(ctx, n, &h) == PW_OK, "create");
    /* λ = 0 without truncation: the identity. */
    PW_CHECK(pw_harmonics_smooth(h, r, 0.0, half, out) == PW_OK, "smooth λ = 0");
    double err = 0;
    for (size_t k = 0; k < n; k++) {
        err = fmax(err, fabs(out[k] - r[k]));
    }
    PW_CHECK(err <= 1e-15 * 4e-5 * 10, "λ = 0 is the identity: %g", err);
    /* A constant passes any smoothing unchanged. */
    double cst[256];
    for (size_t k = 0; k < n; k++) {
        cst[k] = 2.385e-4;
    }
    PW_CHECK(pw_harmonics_smooth(h, cst, 7.13, 10, out) == PW_OK, "smooth constant");
    err = 0;
    for (size_t k = 0; k < n; k++) {
        err = fmax(err, fabs(out[k] - cst[k]));
    }
    PW_CHECK(err <= 1e-15 * 2.385e-4 * 4, "a constant passes: %g", err);
    /* Gains: 1 at order 0, strictly decreasing, 1/2 at the cut-off; continuous limit. */
    double lam = NAN;
    PW_CHECK(pw_harmonics_smoothing_lambda(ctx, n, 12.5, &lam) == PW_OK && lam > 0, "λ(12.5)");
    double g12 = pw_harmonics_smoothing_gain(n, lam, 12),
           g13 = pw_harmonics_smoothing_gain(n, lam, 13);
    PW_CHECK(g12 > 0.5 && g13 < 0.5, "gain crosses 1/2 between 12 and 13: %g %g", g12, g13);
    PW_CHECK(pw_harmonics_smoothing_gain(n, lam, 0) == 1.0, "gain 1 at order 0");
    int monotone = 1;
    for (size_t i = 1; i <= half; i++) {
        monotone &=
            pw_harmonics_smoothing_gain(n, lam, i) < pw_harmonics_smoothing_gain(n, lam, i - 1);
    }
    PW_CHECK(monotone, "gain strictly decreasing in the order up to n/2");
    double lam_half = NAN;
    PW_CHECK(pw_harmonics_smoothing_lambda(ctx, n, 20.0, &lam_half) == PW_OK, "λ(20)");
    PW_CHECK_TOL(pw_harmonics_smoothing_gain(n, lam_half, 20), 0.5, 1e-14, 0, "1/2 at the cut-off");
    /* Far below the grid's resolution the exact gain is the continuous 1/(1 + λ i^4). */
    size_t nbig = 1 << 16;
    double lam_c = 1.0 / pow(40.0, 4.0);
    PW_CHECK_TOL(pw_harmonics_smoothing_gain(nbig, lam_c, 40), 0.5, 1e-5, 0,
                 "continuous limit at order 40 of 65536");
    PW_CHECK_TOL(pw_harmonics_smoothing_gain(nbig, lam_c, 7), 1.0 / (1.0 + lam_c * pow(7.0, 4.0)),
                 1e-6, 0, "continuous limit at order 7");
    /* The filter is exactly diagonal: harmonics of the output = gain x harmonics of the input,
     * and above the truncation order nothing is left. */
    const size_t keep = 40;
    PW_CHECK(pw_harmonics_forward(h, r, half, a, b) == PW_OK, "forward");
    PW_CHECK(pw_harmonics_smooth(h, r, lam, keep, out) == PW_OK, "smooth + truncate");
    PW_CHECK(pw_harmonics_forward(h, out, half, a2, b2) == PW_OK, "forward of smoothed");
    double derr = 0, above = 0;
    for (size_t i = 0; i <= half; i++) {
        double g = i <= keep ? pw_harmonics_smoothing_gain(n, lam, i) : 0.0;
        derr = fmax(derr, fmax(fabs(a2[i] - g * a[i]), fabs(b2[i] - g * b[i])));
        if (i > keep) {
            above = fmax(above, fmax(fabs(a2[i]), fabs(b2[i])));
        }
    }
    PW_CHECK(derr <= 1e-13 * 2.385e-5, "diagonal filter: %g", derr);
    PW_CHECK(above <= 1e-15 * 2.385e-5 * 10, "nothing above order %zu: %g", keep, above);
    /* Truncation alone (λ = 0) keeps exactly orders 0..keep. */
    PW_CHECK(pw_harmonics_smooth(h, r, 0.0, keep, out) == PW_OK, "truncate");
    PW_CHECK(pw_harmonics_forward(h, out, half, a2, b2) == PW_OK, "forward of truncated");
    derr = 0;
    above = 0;
    for (size_t i = 0; i <= half; i++) {
        if (i <= keep) {
            derr = fmax(derr, fmax(fabs(a2[i] - a[i]), fabs(b2[i] - b[i])));
        } else {
            above = fmax(above, fmax(fabs(a2[i]), fabs(b2[i])));
        }
    }
    PW_CHECK(derr <= 1e-13 * 2.385e-5, "truncation keeps orders 0..%zu: %g", keep, derr);
    PW_CHECK(above <= 1e-15 * 2.385e-5 * 10, "truncation removes orders > %zu: %g", keep, above);
    /* In place (out == r). */
    memcpy(out, r, sizeof r);
    double ref[256];
    PW_CHECK(pw_harmonics_smooth(h, r, lam, keep, ref) == PW_OK, "smooth");
    PW_CHECK(pw_harmonics_smooth(h, out, lam, keep, out) == PW_OK, "smooth in place");
    PW_CHECK(memcmp(out, ref, sizeof ref) == 0, "in place = out of place");
    /* Odd grid: no Nyquist order, gains to (n-1)/2. */
    PW_CHECK(!isnan(pw_harmonics_smoothing_gain(45, 1e-3, 22)) &&
                 isnan(pw_harmonics_smoothing_gain(45, 1e-3, 23)),
             "order range of an odd grid");
    pw_harmonics_destroy(h);
}

/* ---- periodic spline ----------------------------------------------------------------------- */

/* The cardinal cubic B-spline on the knots -2..2. */
static double bspline3(double x)
{
    x = fabs(x);
    if (x >= 2) {
        return 0;
    }
    if (x >= 1) {
        double u = 2 - x;
        return u * u * u / 6;
    }
    return (4 - 6 * x * x + 3 * x * x * x) / 6;
}

static void test_periodic_spline(pw_context *ctx)
{
    /* A periodic cubic spline built from B-spline coefficients: its knot samples give back the
     * same spline everywhere (the interpolant of a spline is the spline). */
    enum { N = 37 };
    double c[N], y[N], m[N], work[2 * N];
    for (size_t j = 0; j < N; j++) {
        c[j] = 1e-4 * urand();
    }
    const double h = TWO_PI / N;
    for (size_t k = 0; k < N; k++) {
        y[k] = (c[(k + N - 1) % N] + 4 * c[k] + c[(k + 1) % N]) / 6;
    }
    PW_CHECK(pw_periodic_spline_fit(ctx, y, N, m, work) == PW_OK, "fit");
    double err = 0;
    for (int p = -3; p < 4 * N + 3; p++) {
        double theta = (p + 0.3713 + 0.1 * (p % 3)) * h;
        double u = theta / h, want = 0;
        long base = (long)floor(u);
        for (long j = base - 2; j <= base + 2; j++) {
            long jj = ((j % N) + N) % N;
            want += c[jj] * bspline3(u - (double)j);
        }
        err = fmax(err, fabs(pw_periodic_spline_eval(y, m, N, theta) - want));
    }
    PW_CHECK(err <= 1e-14 * 1e-4 * 10, "reproduces a periodic cubic spline: %g", err);
    fprintf(stderr, "harmonics: periodic spline reproduces a periodic cubic to %.2g (of 1e-4)\n",
            err);
    /* Knots are interpolated; C² across 0/2π and across an inner knot. */
    for (size_t k = 0; k < N; k++) {
        PW_CHECK_TOL(pw_periodic_spline_eval(y, m, N, (double)k * h), y[k], 0, 1e-18, "knot %zu",
                     k);
    }
    const double eps = 1e-9;
    double dl, d2l, dr, d2r, d0, d20;
    double vl = pw_periodic_spline_eval_d2(y, m, N, TWO_PI - eps, &dl, &d2l);
    double vr = pw_periodic_spline_eval_d2(y, m, N, TWO_PI + eps, &dr, &d2r);
    double v0 = pw_periodic_spline_eval_d2(y, m, N, 0.0, &d0, &d20);
    double scale1 = 1e-4 / h, scale2 = 1e-4 / (h * h);
    PW_CHECK_TOL(vl, vr, 0, 1e-4 * 1e-8, "value continuous across 2π");
    PW_CHECK_TOL(dl, dr, 0, scale1 * 1e-7, "slope continuous across 2π");
    PW_CHECK_TOL(d2l, d2r, 0, scale2 * 1e-7, "curvature continuous across 2π");
    PW_CHECK_TOL(v0, y[0], 0, 1e-19, "value at 0");
    PW_CHECK_TOL(d20, m[0], 0, 1e-12 * scale2, "curvature at 0 = m_0");
    double dq;
    double vd = pw_periodic_spline_eval_d(y, m, N, 0.77, &dq), dq2, d2q;
    PW_CHECK(vd == pw_periodic_spline_eval(y, m, N, 0.77) &&
                 vd == pw_periodic_spline_eval_d2(y, m, N, 0.77, &dq2, &d2q) && dq == dq2,
             "the three evaluators agree bit for bit");
    /* Against scipy's CubicSpline(bc_type='periodic'). */
    char path[1024];
    snprintf(path, sizeof path, "%s/reference/harmonics/periodic_spline.csv", PW_TEST_DIR);
    FILE *f = fopen(path, "r");
    PW_CHECK(f != NULL, "open %s", path);
    if (!f) {
        return;
    }
    char line[512];
    enum { CAP = 256 };
    double ys[CAP], th[CAP], val[CAP], sl[CAP], cu[CAP], ms[CAP], ws[2 * CAP];
    char cas[32] = "", cur[32] = "";
    size_t n = 0, rows = 0, groups = 0;
    double worst[3] = {0, 0, 0};
    int more = fgets(line, sizeof line, f) != NULL;
    while (more) {
        size_t gn = 0, k = 0;
        double yy = 0, tt = 0, vv = 0, ss = 0, cc = 0;
        more = fgets(line, sizeof line, f) != NULL;
        int ok = more && sscanf(line, "%31[^,],%zu,%zu,%lf,%lf,%lf,%lf,%lf", cas, &gn, &k, &yy, &tt,
                                &vv, &ss, &cc) == 8;
        PW_CHECK(!more || ok, "parse %s", line);
        if ((!more || strcmp(cas, cur) != 0) && rows > 0) {
            PW_CHECK(pw_periodic_spline_fit(ctx, ys, n, ms, ws) == PW_OK, "fit %s", cur);
            double sv = max_abs(ys, n), hh = TWO_PI / (double)n, e[3] = {0, 0, 0};
            for (size_t i = 0; i < n; i++) {
                double d1, d2;
                double v = pw_periodic_spline_eval_d2(ys, ms, n, th[i], &d1, &d2);
                e[0] = fmax(e[0], fabs(v - val[i]) / sv);
                e[1] = fmax(e[1], fabs(d1 - sl[i]) / (sv / hh));
                e[2] = fmax(e[2], fabs(d2 - cu[i]) / (sv / (hh * hh)));
            }
            for (int q = 0; q < 3; q++) {
                worst[q] = fmax(worst[q], e[q]);
            }
            PW_CHECK(e[0] <= 1e-12 && e[1] <= 1e-12 && e[2] <= 1e-12,
                     "%s vs scipy: value %g, slope %g, curvature %g", cur, e[0], e[1], e[2]);
            groups++;
            rows = 0;
        }
        if (!more) {
            break;
        }
        if (rows == 0) {
            snprintf(cur, sizeof cur, "%s", cas);
            n = gn;
        }
        if (gn > CAP || k != rows) {
            PW_CHECK(0, "row order in %s", path);
            break;
        }
        ys[k] = yy;
        th[k] = tt;
        val[k] = vv;
        sl[k] = ss;
        cu[k] = cc;
        rows++;
    }
    fclose(f);
    PW_CHECK(groups == 3, "3 spline reference grids, got %zu", groups);
    fprintf(stderr,
            "harmonics: periodic spline vs scipy CubicSpline(periodic): value %.2g, slope %.2g, "
            "curvature %.2g (relative to max|y|/h^p)\n",
            worst[0], worst[1], worst[2]);
}

/* ---- errors and allocation ----------------------------------------------------------------- */

static int has_message(pw_context *ctx, const char *word)
{
    const char *msg = pw_context_message(ctx);
    return msg && strstr(msg, word) != NULL;
}

static void test_errors(pw_context *ctx)
{
    pw_harmonics *h = (pw_harmonics *)&h; /* must be reset to NULL on failure */
    PW_CHECK(pw_harmonics_create(ctx, 1, &h) == PW_EINVAL && h == NULL && has_message(ctx, "1"),
             "n = 1 rejected: %s", pw_context_message(ctx));
    PW_CHECK(pw_harmonics_create(ctx, 0, &h) == PW_EINVAL && h == NULL, "n = 0 rejected");
    PW_CHECK(pw_harmonics_create(ctx, 16, NULL) == PW_EINVAL && has_message(ctx, "NULL"),
             "NULL out: %s", pw_context_message(ctx));
    PW_CHECK(pw_harmonics_create(ctx, 16, &h) == PW_OK, "create 16");
    double r[16] = {0}, a[9], b[9];
    PW_CHECK(pw_harmonics_forward(h, r, 9, a, b) == PW_EINVAL && has_message(ctx, "order 9"),
             "forward above n/2: %s", pw_context_message(ctx));
    PW_CHECK(pw_harmonics_forward(h, NULL, 8, a, b) == PW_EINVAL && has_message(ctx, "NULL"),
             "forward NULL");
    PW_CHECK(pw_harmonics_inverse(h, a, NULL, 8, r) == PW_EINVAL && has_message(ctx, "NULL"),
             "inverse NULL");
    PW_CHECK(pw_harmonics_inverse(h, a, b, 9, r) == PW_EINVAL, "inverse above n/2");
    PW_CHECK(pw_harmonics_forward(NULL, r, 8, a, b) == PW_EINVAL, "NULL plan");
    const double bad[] = {-1e-3, NAN, INFINITY};
    for (size_t i = 0; i < 3; i++) {
        pw_context_clear(ctx);
        PW_CHECK(pw_harmonics_smooth(h, r, bad[i], 8, r) == PW_EINVAL && has_message(ctx, "lambda"),
                 "bad λ %g: %s", bad[i], pw_context_message(ctx));
    }
    PW_CHECK(pw_harmonics_smooth(h, r, 1e-3, 9, r) == PW_EINVAL, "smooth above n/2");
    PW_CHECK(pw_harmonics_smooth(h, NULL, 1e-3, 8, r) == PW_EINVAL, "smooth NULL");
    double lam = 0;
    PW_CHECK(pw_harmonics_smoothing_lambda(ctx, 16, 0.0, &lam) == PW_EINVAL && isnan(lam) &&
                 has_message(ctx, "cut-off"),
             "cut-off 0: %s", pw_context_message(ctx));
    PW_CHECK(pw_harmonics_smoothing_lambda(ctx, 16, 8.5, &lam) == PW_EINVAL, "cut-off > n/2");
    PW_CHECK(pw_harmonics_smoothing_lambda(ctx, 16, NAN, &lam) == PW_EINVAL, "cut-off NaN");
    PW_CHECK(pw_harmonics_smoothing_lambda(ctx, 1, 0.5, &lam) == PW_EINVAL, "n = 1");
    PW_CHECK(pw_harmonics_smoothing_lambda(ctx, 16, 3, NULL) == PW_EINVAL, "NULL λ");
    PW_CHECK(isnan(pw_harmonics_smoothing_gain(16, -1, 2)) &&
                 isnan(pw_harmonics_smoothing_gain(16, 1, 9)) &&
                 isnan(pw_harmonics_smoothing_gain(1, 1, 0)) &&
                 isnan(pw_harmonics_smoothing_gain(16, INFINITY, 1)),
             "gain NaN outside its domain");
    double work[32];
    PW_CHECK(pw_harmonics_direct(ctx, r, 1, 0, work, a, b) == PW_EINVAL &&
                 has_message(ctx, "1 points"),
             "direct n = 1: %s", pw_context_message(ctx));
    PW_CHECK(pw_harmonics_direct(ctx, r, 16, 9, work, a, b) == PW_EINVAL, "direct above n/2");
    PW_CHECK(pw_harmonics_direct(ctx, r, 16, 8, NULL, a, b) == PW_EINVAL, "direct NULL work");
    double m[16];
    PW_CHECK(pw_periodic_spline_fit(ctx, r, 2, m, work) == PW_EINVAL && has_message(ctx, "2 knots"),
             "spline n = 2: %s", pw_context_message(ctx));
    PW_CHECK(pw_periodic_spline_fit(ctx, r, 16, NULL, work) == PW_EINVAL, "spline NULL");
    pw_harmonics_destroy(h);
    pw_harmonics_destroy(NULL);
    PW_CHECK(pw_harmonics_size(NULL) == 0, "size(NULL)");
}

static void test_alloc(void)
{
    int failures = 0;
    for (int k = 0; k < 4; k++) {
        pw_context *ctx = pw_context_create();
        pw_test_alloc st;
        pw_test_alloc_use(ctx, &st, k, 0);
        pw_harmonics *h = NULL;
        pw_status s = pw_harmonics_create(ctx, 100, &h);
        if (s == PW_ENOMEM) {
            failures++;
            PW_CHECK(h == NULL && st.live == 0, "allocation %d failed: %ld blocks leaked", k,
                     st.live);
        } else {
            PW_CHECK(s == PW_OK, "create with countdown %d", k);
            /* Execute never allocates. */
            long before = st.calls;
            double r[100], a[51], b[51];
            for (size_t i = 0; i < 100; i++) {
                r[i] = urand();
            }
            pw_harmonics_forward(h, r, 50, a, b);
            pw_harmonics_inverse(h, a, b, 50, r);
            pw_harmonics_smooth(h, r, 1e-4, 30, r);
            PW_CHECK(st.calls == before, "execute allocated %ld blocks", st.calls - before);
            pw_harmonics_destroy(h);
            PW_CHECK(st.live == 0, "no leak after destroy: %ld", st.live);
        }
        pw_context_set_allocator(ctx, NULL);
        pw_context_destroy(ctx);
    }
    PW_CHECK(failures == 1, "1 context allocation in create, got %d failures", failures);
}

int suite_harmonics(void);
int suite_harmonics(void)
{
    pw_context *ctx = pw_context_create();
    test_round_trip(ctx);
    test_convention(ctx);
    test_smoothing_reference(ctx);
    test_smoothing_properties(ctx);
    test_periodic_spline(ctx);
    test_errors(ctx);
    pw_context_destroy(ctx);
    test_alloc();
    return pw_check_summary("harmonics");
}
