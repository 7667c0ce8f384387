/*
 * track.c — seeded track irregularity from the German spectra: vertical level, alignment
 * (lateral rail displacement) and cross-level, on a rigid track.
 *
 * Spectra (one-sided, in the spatial angular frequency Omega [rad/m]), the German high-speed
 * track spectra as tabulated e.g. in Zhai, Vehicle-Track Coupled Dynamics (Springer 2020),
 * ch. 2 (constants cross-checked against independent published implementations):
 *   vertical    S_v(Omega) = A_v Oc^2 / ((Omega^2 + Or^2)(Omega^2 + Oc^2))         [m^2/(rad/m)]
 *   alignment   S_a(Omega) = A_a Oc^2 / ((Omega^2 + Or^2)(Omega^2 + Oc^2))         [m^2/(rad/m)]
 *   cross-level S_c(Omega) = (A_v / b^2) Oc^2 Omega^2
 *                            / ((Omega^2 + Or^2)(Omega^2 + Oc^2)(Omega^2 + Os^2))   [rad^2/(rad/m)]
 *   Oc = 0.8246, Or = 0.0206, Os = 0.4380 rad/m, b = 0.75 m;
 *   low disturbance  A_a = 2.119e-7, A_v = 4.032e-7 m rad,
 *   high disturbance A_a = 6.125e-7, A_v = 1.080e-6 m rad.
 * The cross-level is an angle theta_c: the height difference between the rails is 2 b theta_c
 * (b the spectrum's half distance); the simulation puts the rails at z_v +- b_c theta_c with
 * its model's contact half gauge b_c.
 *
 * Realisation (Shinozuka & Jan 1972, spectral representation): on a track of period L the
 * harmonics Omega_k = 2 pi k / L inside [2 pi/lambda_max, 2 pi/lambda_min] get amplitude
 * sqrt(2 S(Omega_k) dOmega), dOmega = 2 pi / L, and independent uniform phases, so the
 * variance over one period is exactly sum S(Omega_k) dOmega. The phases come from splitmix64
 * streams (no global state): the vertical stream starts at the seed itself (its values are
 * those of the versions before the lateral components existed, bit for bit), the alignment and
 * cross-level streams start at a splitmix64 hash of the seed and the component, so the three
 * components are independent and each is reproducible on its own: same seed, same track.
 * Vertical: a direct cosine sum (kept, although O(n K): an FFT gives the same numbers only to
 * rounding, and the committed sample data and tests were made from the direct sum). Alignment
 * and cross-level: one real inverse FFT each (pw_irfft of lib/signal: FFTW stays in
 * lib/signal). The simulation interpolates the grids with the periodic cubic spline of
 * lib/signal (pw_periodic_spline_*), and takes the first and second derivatives of the alignment
 * spline for the rail direction and curvature in the creepages (sim.c).
 */
#include "dynamics_impl.h"

#include <math.h>
#include <string.h>

#define OMEGA_C 0.8246
#define OMEGA_R 0.0206
#define OMEGA_S 0.4380
#define B_SPEC  0.75

double pw_track_german_psd_(double av, double om)
{
    return av * OMEGA_C * OMEGA_C / ((om * om + OMEGA_R * OMEGA_R) * (om * om + OMEGA_C * OMEGA_C));
}

double pw_track_psd(unsigned component, double av, double aa, double om)
{
    switch (component) {
    case PW_TRACK_VERTICAL:
        return pw_track_german_psd_(av, om);
    case PW_TRACK_ALIGNMENT:
        return pw_track_german_psd_(aa, om);
    case PW_TRACK_CROSS_LEVEL:
        return av / (B_SPEC * B_SPEC) * OMEGA_C * OMEGA_C * om * om /
               ((om * om + OMEGA_R * OMEGA_R) * (om * om + OMEGA_C * OMEGA_C) *
                (om * om + OMEGA_S * OMEGA_S));
    default:
        return NAN;
    }
}

double pw_track_german_aa(double av)
{
    if (!(av > 0)) {
        return 0.0;
    }
    if (av == PW_TRACK_AV_LOW) {
        return PW_TRACK_AA_LOW;
    }
    if (av == PW_TRACK_AV_HIGH) {
        return PW_TRACK_AA_HIGH;
    }
    double p = log(PW_TRACK_AA_HIGH / PW_TRACK_AA_LOW) / log(PW_TRACK_AV_HIGH / PW_TRACK_AV_LOW);
    return PW_TRACK_AA_LOW * pow(av / PW_TRACK_AV_LOW, p);
}

/* ---- component names ---------------------------------------------------------------------- */

static const char *const comp_words[] = {"vertical",    "lateral", "alignment",
                                         "cross-level", "all",     "none"};
static const unsigned comp_bits[] = {PW_TRACK_VERTICAL,    PW_TRACK_ALIGNMENT, PW_TRACK_ALIGNMENT,
                                     PW_TRACK_CROSS_LEVEL, PW_TRACK_ALL,       0u};

pw_status pw_track_components_parse(pw_context *ctx, const char *list, unsigned *out)
{
    if (!list || !out) {
        return PW_FAIL(ctx, PW_EINVAL, "NULL track component list");
    }
    size_t nw = sizeof comp_words / sizeof *comp_words;
    unsigned bits = 0;
    const char *p = list;
    for (;;) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        char word[32];
        if (len == 0 || len >= sizeof word) {
            return PW_FAIL(ctx, PW_EINVAL,
                           "track components '%s': expected a comma list of vertical, lateral, "
                           "cross-level, all, none",
                           list);
        }
        memcpy(word, p, len);
        word[len] = '\0';
        size_t i = 0;
        while (i < nw && strcmp(word, comp_words[i]) != 0) {
            i++;
        }
        if (i == nw) {
            const char *s = pw_suggest(word, comp_words, nw);
            return PW_FAIL(ctx, PW_EINVAL,
                           "unknown track component '%s'%s%s%s (vertical, lateral, cross-level, "
                           "all, none)",
                           word, s ? " (did you mean '" : "", s ? s : "", s ? "'?)" : "");
        }
        bits |= comp_bits[i];
        if (!e) {
            break;
        }
        p = e + 1;
    }
    *out = bits;
    return PW_OK;
}

const char *pw_track_components_name(unsigned c, char *buf, size_t size)
{
    if (!buf || size == 0) {
        return "";
    }
    buf[0] = '\0';
    static const char *const names[] = {"vertical", "lateral", "cross-level"};
    size_t used = 0;
    for (int i = 0; i < 3; i++) {
        if (c & (1u << i)) {
            int w = snprintf(buf + used, size - used, "%s%s", used ? "," : "", names[i]);
            if (w < 0 || (size_t)w >= size - used) {
                break;
            }
            used += (size_t)w;
        }
    }
    if (!used) {
        snprintf(buf, size, "none");
    }
    return buf;
}

/* ---- realisation ---------------------------------------------------------------------------- */

static unsigned long long splitmix64(unsigned long long *state)
{
    unsigned long long z = (*state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

/* First state of a component's phase stream: the seed itself for the vertical one (so the vertical
 * realisation does not depend on the other components), else one splitmix64 output of the seed
 * offset by the component. The streams are then 2^64-periodic walks from unrelated starts: two of
 * them overlap within the <= 2^22 draws of a track with probability ~ 2^-40. */
static unsigned long long stream_start(unsigned long long seed, unsigned component)
{
    if (component == PW_TRACK_VERTICAL) {
        return seed;
    }
    unsigned long long st = seed ^ (0xD1B54A32D192ED03ULL * (unsigned long long)component);
    return splitmix64(&st);
}

static double uniform_phase(unsigned long long *state)
{
    return 2.0 * PW_PI * (double)(splitmix64(state) >> 11) * 0x1.0p-53;
}

/* Harmonic range of the band: k0 = ceil(L / lambda_max), k1 = floor(L / lambda_min), k0 >= 1. */
static void band(double length, double lambda_min, double lambda_max, size_t *k0, size_t *k1)
{
    *k0 = (size_t)ceil(length / lambda_max - 1e-9);
    *k1 = (size_t)floor(length / lambda_min + 1e-9);
    if (*k0 < 1) {
        *k0 = 1;
    }
}

void pw_track_generate_(double av, double length, double lambda_min, double lambda_max,
                        unsigned long long seed, size_t n, double *z)
{
    for (size_t j = 0; j < n; j++) {
        z[j] = 0.0;
    }
    double dom = 2.0 * PW_PI / length;
    size_t k0, k1;
    band(length, lambda_min, lambda_max, &k0, &k1);
    unsigned long long state = seed;
    for (size_t k = k0; k <= k1; k++) {
        double om = dom * (double)k;
        double amp = sqrt(2.0 * pw_track_german_psd_(av, om) * dom);
        double phase = uniform_phase(&state);
        for (size_t j = 0; j < n; j++) {
            /* k j mod n keeps the argument small and exact. */
            size_t kj = (k * j) % n;
            z[j] += amp * cos(2.0 * PW_PI * (double)kj / (double)n + phase);
        }
    }
}

size_t pw_track_grid_points(const pw_sim_track_config *cfg)
{
    size_t nt = (size_t)ceil(8.0 * cfg->length_m / cfg->lambda_min_m);
    return nt < 16 ? 16 : nt;
}

int pw_track_active_(const pw_sim_track_config *cfg)
{
    return cfg->av > 0 || cfg->harmonic_wavelength_m > 0;
}

/* Harmonic index of the single-harmonic input (0 if none). */
static size_t harmonic_index(const pw_sim_track_config *cfg)
{
    return (size_t)floor(cfg->length_m / cfg->harmonic_wavelength_m + 0.5);
}

pw_status pw_track_check_(pw_context *ctx, const pw_sim_track_config *c)
{
    /* Every field's own range (the track table), then what a row cannot say. */
    size_t nrows;
    const pw_setting *rows = pw_sim_track_settings(&nrows);
    pw_status st = pw_settings_check(ctx, rows, nrows, c);
    if (st != PW_OK) {
        return st;
    }
    if (!pw_track_active_(c)) {
        return PW_OK;
    }
    if (!(c->lambda_min_m > 0 && c->lambda_max_m > c->lambda_min_m &&
          c->length_m >= c->lambda_max_m) ||
        !isfinite(c->length_m)) {
        return PW_FAIL(ctx, PW_EINVAL,
                       "track: need 0 < lambda_min (%g) < lambda_max (%g) <= length (%g) m",
                       c->lambda_min_m, c->lambda_max_m, c->length_m);
    }
    if (8.0 * c->length_m / c->lambda_min_m > (double)((size_t)1 << 22)) {
        return PW_FAIL(ctx, PW_EINVAL,
                       "track: length / lambda_min = %g needs more than 2^22 grid points "
                       "(8 per shortest wavelength)",
                       c->length_m / c->lambda_min_m);
    }
    double wl = c->harmonic_wavelength_m;
    if (wl > 0) {
        double k = c->length_m / wl;
        if (!(wl >= c->lambda_min_m && wl <= c->length_m) || fabs(k - floor(k + 0.5)) > 1e-9 * k) {
            return PW_FAIL(ctx, PW_EINVAL,
                           "track.harmonic_wavelength_m = %g: must lie in [lambda_min %g, "
                           "length %g] m and divide the length",
                           wl, c->lambda_min_m, c->length_m);
        }
    }
    return PW_OK;
}

pw_status pw_track_realise(pw_context *ctx, const pw_sim_track_config *cfg, unsigned component,
                           size_t n, double *out)
{
    if (!cfg || !out) {
        return PW_FAIL(ctx, PW_EINVAL, "NULL track config or output");
    }
    if (component != PW_TRACK_VERTICAL && component != PW_TRACK_ALIGNMENT &&
        component != PW_TRACK_CROSS_LEVEL) {
        return PW_FAIL(ctx, PW_EINVAL, "track component %#x: must be one PW_TRACK_* bit",
                       component);
    }
    pw_status st = pw_track_check_(ctx, cfg);
    if (st != PW_OK) {
        return st;
    }
    if (!pw_track_active_(cfg)) {
        return PW_FAIL(ctx, PW_EINVAL,
                       "no track irregularity: track.av and track.harmonic_wavelength_m are 0");
    }
    double L = cfg->length_m;
    size_t k0, k1;
    band(L, cfg->lambda_min_m, cfg->lambda_max_m, &k0, &k1);
    int harmonic = cfg->harmonic_wavelength_m > 0;
    size_t kh = harmonic ? harmonic_index(cfg) : 0;
    size_t kmax = harmonic ? kh : k1;
    if (n < 16 || n > ((size_t)1 << 22) || n <= 2 * kmax) {
        return PW_FAIL(ctx, PW_EINVAL,
                       "track grid of %zu points: need 16 <= n <= 2^22 and n > 2 k_max = %zu", n,
                       2 * kmax);
    }
    if (harmonic) {
        double a = component == PW_TRACK_VERTICAL    ? cfg->harmonic_z_m
                   : component == PW_TRACK_ALIGNMENT ? cfg->harmonic_y_m
                                                     : cfg->harmonic_cl_rad;
        for (size_t j = 0; j < n; j++) {
            size_t kj = (kh * j) % n;
            out[j] = a * cos(2.0 * PW_PI * (double)kj / (double)n);
        }
        return PW_OK;
    }
    if (component == PW_TRACK_VERTICAL) {
        pw_track_generate_(cfg->av, L, cfg->lambda_min_m, cfg->lambda_max_m, cfg->seed, n, out);
        return PW_OK;
    }
    double aa = isnan(cfg->aa) ? pw_track_german_aa(cfg->av) : cfg->aa;
    size_t bins = n / 2 + 1;
    double *c = pw_calloc(ctx, 2 * bins, sizeof *c);
    if (!c) {
        return PW_ENOMEM;
    }
    double dom = 2.0 * PW_PI / L;
    unsigned long long state = stream_start(cfg->seed, component);
    for (size_t k = k0; k <= k1; k++) {
        double om = dom * (double)k;
        double amp = sqrt(2.0 * pw_track_psd(component, cfg->av, aa, om) * dom);
        double phase = uniform_phase(&state);
        /* The stream's phase ψ enters as amp cos(Ω s + ψ), as in the vertical direct sum:
         * in the a cos + b sin convention of pw_irfft that is a = amp cos ψ, b = −amp sin ψ
         * (the harmonic's phase φ = −ψ; ψ is uniform, so is φ). */
        c[2 * k] = amp * cos(phase);
        c[2 * k + 1] = -(amp * sin(phase));
    }
    st = pw_irfft_once(ctx, n, c, out);
    pw_free(ctx, c);
    return st;
}

/* ---- the simulation's view ------------------------------------------------------------------ */

/* Build one component's grid and spline (NULL pointers when the component is off). */
static pw_status build(pw_context *ctx, const pw_sim_track_config *cfg, unsigned comp, size_t n,
                       double *scr, double **y, double **m)
{
    *y = pw_calloc(ctx, n, sizeof **y);
    *m = pw_calloc(ctx, n, sizeof **m);
    if (!*y || !*m) {
        return PW_ENOMEM;
    }
    pw_status st = pw_track_realise(ctx, cfg, comp, n, *y);
    if (st != PW_OK) {
        return st;
    }
    return pw_periodic_spline_fit(ctx, *y, n, *m, scr);
}

pw_status pw_track_create_(pw_context *ctx, const pw_sim_track_config *cfg, pw_track_ **out)
{
    *out = NULL;
    pw_status st = pw_track_check_(ctx, cfg);
    if (st != PW_OK || !pw_track_active_(cfg) || !(cfg->components & PW_TRACK_ALL)) {
        return st;
    }
    pw_track_ *t = pw_calloc(ctx, 1, sizeof *t);
    if (!t) {
        return PW_ENOMEM;
    }
    size_t n = pw_track_grid_points(cfg);
    t->n = n;
    t->length = cfg->length_m;
    double *scr = pw_calloc(ctx, 2 * n, sizeof *scr);
    if (!scr) {
        pw_track_destroy_(ctx, t);
        return PW_ENOMEM;
    }
    unsigned c = cfg->components;
    if (st == PW_OK && (c & PW_TRACK_VERTICAL)) {
        st = build(ctx, cfg, PW_TRACK_VERTICAL, n, scr, &t->z, &t->zm);
    }
    if (st == PW_OK && (c & PW_TRACK_ALIGNMENT)) {
        st = build(ctx, cfg, PW_TRACK_ALIGNMENT, n, scr, &t->y, &t->ym);
    }
    if (st == PW_OK && (c & PW_TRACK_CROSS_LEVEL)) {
        st = build(ctx, cfg, PW_TRACK_CROSS_LEVEL, n, scr, &t->cl, &t->clm);
    }
    pw_free(ctx, scr);
    if (st != PW_OK) {
        pw_track_destroy_(ctx, t);
        return st;
    }
    *out = t;
    return PW_OK;
}

void pw_track_at_(const pw_track_ *t, double pos, pw_track_point_ *p)
{
    /* The argument and the derivative scaling as sim.c computed them for the vertical level
     * before the other components existed, so the vertical level keeps its bits. */
    double kpos = 2.0 * PW_PI / t->length;
    double u = kpos * pos;
    p->z = p->dz = p->cl = p->dcl = p->y = p->dy = p->d2y = 0.0;
    if (t->z) {
        p->z = pw_periodic_spline_eval_d(t->z, t->zm, t->n, u, &p->dz);
        p->dz *= kpos;
    }
    if (t->cl) {
        p->cl = pw_periodic_spline_eval_d(t->cl, t->clm, t->n, u, &p->dcl);
        p->dcl *= kpos;
    }
    if (t->y) {
        /* Value, slope and curvature of the periodic cubic spline in u; d/ds = kpos d/du. */
        p->y = pw_periodic_spline_eval_d2(t->y, t->ym, t->n, u, &p->dy, &p->d2y);
        p->dy *= kpos;
        p->d2y = p->d2y * kpos * kpos;
    }
}

void pw_track_destroy_(pw_context *ctx, pw_track_ *t)
{
    if (!t) {
        return;
    }
    pw_free(ctx, t->z);
    pw_free(ctx, t->zm);
    pw_free(ctx, t->y);
    pw_free(ctx, t->ym);
    pw_free(ctx, t->cl);
    pw_free(ctx, t->clm);
    pw_free(ctx, t);
}
