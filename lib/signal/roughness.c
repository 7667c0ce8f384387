/*
 * roughness.c — per-order amplitudes and one-third-octave band levels of a wheel
 * circumferential profile (radius deviation against angle).
 *
 * Per order n the Fourier coefficients of the 2π-periodic deviation r(θ) =
 * a_0 + Σ a_n cos nθ + b_n sin nθ give the polygon amplitude d_n = sqrt(a_n² + b_n²) and the
 * level L_n = 20 log10(d_n / 1 µm) of Fu, Bruni & Luo ("Study on wheel polygonization of a
 * metro vehicle based on polygonal wear simulation", Eq. 6–7; peak amplitude). Band levels
 * follow the one-third-octave wavelength bands of EN 15610 (centres 10^(k/10) m, edges
 * ×10^(±1/20)) with the rms power Σ d_n²/2 of the orders whose wavelength πD/n falls in the
 * band.
 *
 * The harmonics come from the periodic-profile core (harmonics.c), in its one convention:
 * pw_harmonics_direct (the direct DFT on a table of the exact grid angles, indexed by
 * k·n mod N, so a polygon sampled on the grid is recovered to rounding; O(N x orders), a few ms
 * for N = 3600, and no FFT plan for a grid size known only per profile), pw_harmonics_rotate
 * for a grid that does not start at θ = 0, and pw_harmonic_polar for d_n and φ_n. This file
 * keeps what is particular to measured profiles: closure, uniformity, resampling, levels and
 * bands.
 */
#include "signal_impl.h"

#include <math.h>
#include <string.h>

#define ROUGH_REF_M 1e-6 /* 1 µm: reference of the roughness levels (EN 15610, the paper) */
#define TWO_PI      (2.0 * PW_PI)

struct pw_roughness {
    pw_context *ctx;
    pw_roughness_config cfg;
    size_t max_input;
    size_t max_grid;
    double *grid;  /* deviation on the uniform grid [m] */
    double *table; /* cos and sin of the grid angles for the direct sum (2 max_grid) */
    double *a, *b; /* harmonics 0..(max_grid - 1)/2 [m] */
    double *steps; /* scratch for the median step (max_input values) */
};

void pw_roughness_config_init(pw_roughness_config *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->wheel_diameter_m = NAN;
    cfg->grid_points = 0;
    cfg->max_order = 0;
    cfg->closure_tolerance_m = 5e-6;
    cfg->data_file = NULL;
    cfg->first_line = 2;
    cfg->angle_column = 0;
    cfg->deviation_column = 0;
    cfg->angle_field = NULL;
    cfg->deviation_field = NULL;
}

pw_status pw_roughness_create(pw_context *ctx, const pw_roughness_config *cfg, size_t max_input,
                              pw_roughness **out)
{
    *out = NULL;
    if (!(cfg->wheel_diameter_m >= 0.2 && cfg->wheel_diameter_m <= 2.0)) {
        return PW_FAIL(ctx, PW_EINVAL, "wheel diameter %g m is outside 0.2..2 m",
                       cfg->wheel_diameter_m);
    }
    if (max_input < 8) {
        return PW_FAIL(ctx, PW_EINVAL, "a profile needs at least 8 points, got capacity %zu",
                       max_input);
    }
    if (cfg->grid_points != 0 && cfg->grid_points < 8) {
        return PW_FAIL(ctx, PW_EINVAL, "grid_points %zu < 8", cfg->grid_points);
    }
    if (!(cfg->closure_tolerance_m >= 0)) {
        return PW_FAIL(ctx, PW_EINVAL, "closure tolerance %g m must be >= 0",
                       cfg->closure_tolerance_m);
    }
    pw_roughness *r = pw_calloc(ctx, 1, sizeof *r);
    if (!r) {
        return PW_ENOMEM;
    }
    r->ctx = ctx;
    r->cfg = *cfg;
    r->max_input = max_input;
    r->max_grid = cfg->grid_points ? cfg->grid_points : max_input;
    r->grid = pw_calloc(ctx, r->max_grid, sizeof *r->grid);
    r->table = pw_calloc(ctx, 2 * r->max_grid, sizeof *r->table);
    /* a and b share one block (b = a + max_grid/2 + 1). */
    r->a = pw_calloc(ctx, 2 * (r->max_grid / 2 + 1), sizeof *r->a);
    r->b = r->a ? r->a + r->max_grid / 2 + 1 : NULL;
    r->steps = pw_calloc(ctx, max_input, sizeof *r->steps);
    if (!r->grid || !r->table || !r->a || !r->steps) {
        pw_roughness_destroy(r);
        return PW_ENOMEM;
    }
    *out = r;
    return PW_OK;
}

void pw_roughness_destroy(pw_roughness *r)
{
    if (!r) {
        return;
    }
    pw_free(r->ctx, r->grid);
    pw_free(r->ctx, r->table);
    pw_free(r->ctx, r->a); /* b lives in the same block */
    pw_free(r->ctx, r->steps);
    pw_free(r->ctx, r);
}

/* Raise a data error at sample i (angle column when `angle` is set, else deviation). */
static pw_status data_error(const pw_roughness *r, size_t i, int angle, const char *what,
                            double value)
{
    const pw_roughness_config *c = &r->cfg;
    size_t line = c->data_file ? c->first_line + i : 0;
    size_t col = angle ? c->angle_column : c->deviation_column;
    const char *field = angle ? c->angle_field : c->deviation_field;
    return PW_FAIL_AT(r->ctx, PW_EDATA, c->data_file, line, col, field, "%s (sample %zu: %.10g)",
                      what, i + 1, value);
}

/* Median of v[0..n) by insertion sort on a scratch copy (profiles are small; called once per
 * profile, outside any inner loop). */
static double median_inplace(double *v, size_t n)
{
    for (size_t i = 1; i < n; i++) {
        double x = v[i];
        size_t j = i;
        while (j > 0 && v[j - 1] > x) {
            v[j] = v[j - 1];
            j--;
        }
        v[j] = x;
    }
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

pw_status pw_roughness_execute(pw_roughness *r, const double *angle_rad, const double *deviation_m,
                               size_t n, pw_roughness_order *orders, size_t max_orders,
                               pw_roughness_summary *summary)
{
    pw_context *ctx = r->ctx;
    memset(summary, 0, sizeof *summary);
    if (n < 8) {
        return PW_FAIL_AT(ctx, PW_EDATA, r->cfg.data_file, 0, 0, NULL,
                          "a wheel profile needs at least 8 points, got %zu", n);
    }
    if (n > r->max_input) {
        return PW_FAIL(ctx, PW_EINVAL, "profile of %zu points exceeds the capacity %zu", n,
                       r->max_input);
    }
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(angle_rad[i])) {
            return data_error(r, i, 1, "angle is not finite", angle_rad[i]);
        }
        if (!isfinite(deviation_m[i])) {
            return data_error(r, i, 0, "deviation is not finite", deviation_m[i]);
        }
        if (i > 0 && !(angle_rad[i] > angle_rad[i - 1])) {
            return data_error(r, i, 1, "angles must increase strictly", angle_rad[i]);
        }
    }
    const double theta0 = angle_rad[0];
    const double span = angle_rad[n - 1] - theta0;
    for (size_t i = 0; i + 1 < n; i++) {
        r->steps[i] = angle_rad[i + 1] - angle_rad[i];
    }
    const double median_step = median_inplace(r->steps, n - 1);
    /* Closure: a closed profile repeats its first point one revolution later (within a
     * hundredth of a step); an open one stops short of it by about one step. */
    const double tol_angle = 0.01 * median_step;
    int closed = 0;
    size_t m = n; /* distinct points */
    if (span > TWO_PI + tol_angle) {
        return data_error(r, n - 1, 1, "profile spans more than one revolution",
                          span * 180.0 / PW_PI);
    }
    if (fabs(span - TWO_PI) <= tol_angle) {
        closed = 1;
        m = n - 1;
        double closure = deviation_m[n - 1] - deviation_m[0];
        summary->closure_m = closure;
        if (fabs(closure) > r->cfg.closure_tolerance_m) {
            return PW_FAIL_AT(ctx, PW_EDATA, r->cfg.data_file,
                              r->cfg.data_file ? r->cfg.first_line + n - 1 : 0,
                              r->cfg.deviation_column, r->cfg.deviation_field,
                              "profile does not close: r(θ0+360°) − r(θ0) = %.4g µm exceeds the "
                              "closure tolerance %.4g µm",
                              closure * 1e6, r->cfg.closure_tolerance_m * 1e6);
        }
    } else {
        double wrap = theta0 + TWO_PI - angle_rad[n - 1];
        if (wrap > 4.0 * median_step) {
            return data_error(r, n - 1, 1,
                              "profile does not cover one revolution (the gap to θ0+360° is "
                              "longer than 4 median steps)",
                              span * 180.0 / PW_PI);
        }
    }
    /* Uniform input: every angle on θ0 + 2π i / m within 1e-6 of a step. */
    int uniform = 1;
    const double step = TWO_PI / (double)m;
    for (size_t i = 0; i < n && uniform; i++) {
        if (fabs(angle_rad[i] - (theta0 + step * (double)i)) > 1e-6 * step) {
            uniform = 0;
        }
    }
    size_t N = r->cfg.grid_points ? r->cfg.grid_points : m;
    if (N > r->max_grid) {
        return PW_FAIL(ctx, PW_EINVAL, "grid of %zu points exceeds the capacity %zu", N,
                       r->max_grid);
    }
    size_t max_order = r->cfg.max_order ? r->cfg.max_order : (N - 1) / 2;
    if (!r->cfg.max_order && max_order > 200) {
        max_order = 200;
    }
    if (max_order > (N - 1) / 2) {
        return PW_FAIL(ctx, PW_EINVAL,
                       "max_order %zu is above (grid - 1)/2 = %zu for a grid of %zu points",
                       max_order, (N - 1) / 2, N);
    }
    if (max_order > max_orders) {
        return PW_FAIL(ctx, PW_EINVAL, "room for %zu orders, %zu requested", max_orders, max_order);
    }
    const int resample = !(uniform && N == m);
    if (!resample) {
        memcpy(r->grid, deviation_m, m * sizeof *r->grid);
    } else {
        /* Periodic linear interpolation onto θ0 + 2π j / N. The wrap interval joins the last
         * distinct point to the first point one revolution later. */
        size_t i = 0;
        const double dgrid = TWO_PI / (double)N;
        for (size_t j = 0; j < N; j++) {
            double t = theta0 + dgrid * (double)j;
            while (i + 1 < m && angle_rad[i + 1] <= t) {
                i++;
            }
            double t0 = angle_rad[i], y0 = deviation_m[i];
            double t1, y1;
            if (i + 1 < m) {
                t1 = angle_rad[i + 1];
                y1 = deviation_m[i + 1];
            } else {
                t1 = theta0 + TWO_PI;
                y1 = deviation_m[0];
            }
            double w = (t - t0) / (t1 - t0);
            r->grid[j] = y0 + w * (y1 - y0);
        }
    }
    /* Mean a_0 and the orders 1..max_order against the grid angle φ = θ − θ0, then turned to
     * the origin θ = 0. */
    pw_status st = pw_harmonics_direct(ctx, r->grid, N, max_order, r->table, r->a, r->b);
    if (st != PW_OK) {
        return st;
    }
    pw_harmonics_rotate(max_order, theta0, r->a, r->b);
    const double mean = r->a[0];
    double vmin = r->grid[0], vmax = r->grid[0];
    for (size_t j = 0; j < N; j++) {
        vmin = r->grid[j] < vmin ? r->grid[j] : vmin;
        vmax = r->grid[j] > vmax ? r->grid[j] : vmax;
    }
    double ms = 0;
    for (size_t j = 0; j < N; j++) {
        double d = r->grid[j] - mean;
        ms += d * d;
    }
    ms /= (double)N;
    double power = 0;
    for (size_t k = 1; k <= max_order; k++) {
        pw_roughness_order *o = &orders[k - 1];
        o->order = k;
        o->wavelength_m = PW_PI * r->cfg.wheel_diameter_m / (double)k;
        o->a_m = r->a[k];
        o->b_m = r->b[k];
        pw_harmonic_polar(o->a_m, o->b_m, &o->amplitude_m, &o->phase_rad);
        o->level_db = 20.0 * log10(o->amplitude_m / ROUGH_REF_M);
        o->level_rms_db = 20.0 * log10(o->amplitude_m / (sqrt(2.0) * ROUGH_REF_M));
        power += 0.5 * o->amplitude_m * o->amplitude_m;
    }
    summary->grid_points = N;
    summary->resampled = resample;
    summary->closed = closed;
    summary->mean_m = mean;
    summary->mean_square_m2 = ms;
    summary->orders_power_m2 = power;
    summary->depth_m = 0.5 * (vmax - vmin);
    summary->n_orders = max_order;
    return PW_OK;
}

pw_status pw_roughness_bands(pw_context *ctx, const pw_roughness_order *orders, size_t n_orders,
                             pw_roughness_band *bands, size_t max_bands, size_t *n_bands)
{
    *n_bands = 0;
    if (n_orders == 0) {
        return PW_OK;
    }
    for (size_t i = 0; i < n_orders; i++) {
        if (!(orders[i].wavelength_m > 0) || !isfinite(orders[i].amplitude_m)) {
            return PW_FAIL(ctx, PW_EINVAL, "order %zu has wavelength %g m, amplitude %g m",
                           orders[i].order, orders[i].wavelength_m, orders[i].amplitude_m);
        }
        if (i > 0 && !(orders[i].wavelength_m < orders[i - 1].wavelength_m)) {
            return PW_FAIL(ctx, PW_EINVAL, "orders must be given by increasing order");
        }
    }
    /* Band k holds λ in [10^((k-0.5)/10), 10^((k+0.5)/10)): k = floor(10 log10 λ + 0.5). The
     * half-open edge keeps every order in exactly one band. */
    size_t i = 0;
    while (i < n_orders) {
        int k = (int)floor(10.0 * log10(orders[i].wavelength_m) + 0.5);
        double centre = pow(10.0, k / 10.0);
        double lower = centre * pow(10.0, -1.0 / 20.0);
        double upper = centre * pow(10.0, 1.0 / 20.0);
        /* Guard the rounding of floor() at an exact edge against the explicit edges. */
        if (orders[i].wavelength_m >= upper) {
            k++;
        } else if (orders[i].wavelength_m < lower) {
            k--;
        }
        centre = pow(10.0, k / 10.0);
        lower = centre * pow(10.0, -1.0 / 20.0);
        upper = centre * pow(10.0, 1.0 / 20.0);
        double power = 0;
        size_t first = i;
        while (i < n_orders && orders[i].wavelength_m >= lower) {
            power += 0.5 * orders[i].amplitude_m * orders[i].amplitude_m;
            i++;
        }
        if (*n_bands >= max_bands) {
            return PW_FAIL(ctx, PW_EINVAL, "more than %zu one-third-octave bands", max_bands);
        }
        pw_roughness_band *b = &bands[(*n_bands)++];
        b->k = k;
        b->centre_m = centre;
        b->lower_m = lower;
        b->upper_m = upper;
        b->order_min = orders[first].order;
        b->order_max = orders[i - 1].order;
        b->n_orders = i - first;
        b->rms_m = sqrt(power);
        b->level_db = 20.0 * log10(b->rms_m / ROUGH_REF_M);
    }
    return PW_OK;
}
