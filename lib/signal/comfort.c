/*
 * comfort.c — EN 12299 ride comfort: Wb / Wd frequency weighting as cascaded biquads,
 * continuous comfort C_C per 5 s block and mean comfort N_MV per 5 min zone.
 *
 * Weightings (EN 12299:2009 Annex A after ISO 2631-1:1997 §A.2 and ISO 2631-4:2001 for Wb;
 * parameters also in BS 6841:1987): the product of
 *   band limiting   H_h = s^2 / (s^2 + w1 s / Q1 + w1^2)             (high-pass, f1 = 0.4 Hz)
 *                   H_l = w2^2 / (s^2 + w2 s / Q1 + w2^2)            (low-pass, f2 = 100 Hz)
 *                   Q1 = 1/sqrt(2) (second-order Butterworth)
 *   a-v transition  H_t = (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)
 *   upward step     H_s = (s^2 + w5 s/Q5 + w5^2) / (s^2 + w6 s/Q6 + w6^2)
 *   gain            K
 *   Wb: f3 = f4 = 16 Hz, Q4 = 0.55, f5 = 2.5 Hz, Q5 = 0.9, f6 = 4 Hz, Q6 = 0.95, K = 1.024
 *   Wd: f3 = f4 = 2 Hz, Q4 = 0.63, no upward step, K = 1
 * (w = 2 pi f). Each factor is one biquad; each is digitised by the bilinear transform
 * s = c (1 - z^-1)/(1 + z^-1) with c = w_p / tan(w_p T/2) pre-warped at the section's own
 * characteristic frequency w_p (f1, f2, f4, sqrt(f5 f6)), so every corner frequency is exact
 * and no high-order polynomial (ill-conditioned at 0.4 Hz / 500 Hz) is ever formed. Sections
 * run in transposed direct form II.
 *
 * Comfort (EN 12299 §5-6): a_P = rms of the weighted acceleration over consecutive blocks of
 * 5 s; C_Cx = 4 a^Wd_XP, C_Cy = 4 a^Wd_YP, C_Cz = 2 a^Wb_ZP; N_MV = 6 sqrt((a^Wd_XP95)^2 +
 * (a^Wd_YP95)^2 + (a^Wb_ZP95)^2) where P95 is the 95th percentile of the 60 block values of a
 * 5 min zone. The percentile is the linear interpolation between order statistics at rank
 * p/100 (n - 1) (Hyndman & Fan type 7, numpy's default); the standard does not prescribe an
 * estimator. Absent axes contribute nothing to N_MV (the result is then a partial index).
 */
#include "pw_internal.h"
#include "polywear/signal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define WF_MAX_SECTIONS 4

typedef struct {
    double b0, b1, b2, a1, a2; /* normalised digital biquad, a0 = 1 */
    double z1, z2;             /* DF-II transposed state */
} biquad;

struct pw_weighting_filter {
    pw_context *ctx;
    double fs;
    size_t n;
    biquad s[WF_MAX_SECTIONS];
};

typedef struct {
    double f1, f2, f3, f4, q4, f5, q5, f6, q6, k; /* f5 = 0: no upward step */
} weighting_params;

static const double Q1 = 0.70710678118654752440;

static int params_of(pw_comfort_weighting w, weighting_params *p)
{
    if (w == PW_WEIGHTING_WB) {
        *p = (weighting_params){0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 1.024};
        return 1;
    }
    if (w == PW_WEIGHTING_WD) {
        *p = (weighting_params){0.4, 100.0, 2.0, 2.0, 0.63, 0.0, 0.0, 0.0, 0.0, 1.0};
        return 1;
    }
    return 0;
}

/* |n0 + n1 s + n2 s^2| / |d0 + d1 s + d2 s^2| at s = j w. */
static double analog_section(const double n[3], const double d[3], double w)
{
    double nr = n[0] - n[2] * w * w, ni = n[1] * w;
    double dr = d[0] - d[2] * w * w, di = d[1] * w;
    return sqrt((nr * nr + ni * ni) / (dr * dr + di * di));
}

/* The analog sections in ascending powers of s: num[i][0..2], den[i][0..2], pre-warping
 * frequency [rad/s]. Returns the section count. */
static size_t analog_sections(const weighting_params *p, double num[][3], double den[][3],
                              double *wp)
{
    double w1 = 2 * PW_PI * p->f1, w2 = 2 * PW_PI * p->f2, w3 = 2 * PW_PI * p->f3,
           w4 = 2 * PW_PI * p->f4;
    size_t n = 0;
    /* High-pass; the gain K rides on it. */
    num[n][0] = 0, num[n][1] = 0, num[n][2] = p->k;
    den[n][0] = w1 * w1, den[n][1] = w1 / Q1, den[n][2] = 1;
    wp[n++] = w1;
    num[n][0] = w2 * w2, num[n][1] = 0, num[n][2] = 0;
    den[n][0] = w2 * w2, den[n][1] = w2 / Q1, den[n][2] = 1;
    wp[n++] = w2;
    num[n][0] = 1, num[n][1] = 1 / w3, num[n][2] = 0;
    den[n][0] = 1, den[n][1] = 1 / (p->q4 * w4), den[n][2] = 1 / (w4 * w4);
    wp[n++] = w4;
    if (p->f5 > 0) {
        double w5 = 2 * PW_PI * p->f5, w6 = 2 * PW_PI * p->f6;
        /* ISO 2631-1 form (s^2 + w5 s/Q5 + w5^2) / (s^2 + w6 s/Q6 + w6^2): gain (f5/f6)^2
         * at low frequency, 1 at high frequency. */
        num[n][0] = w5 * w5, num[n][1] = w5 / p->q5, num[n][2] = 1;
        den[n][0] = w6 * w6, den[n][1] = w6 / p->q6, den[n][2] = 1;
        wp[n++] = sqrt(w5 * w6);
    }
    return n;
}

double pw_comfort_weighting_analog(pw_comfort_weighting weighting, double f_hz)
{
    weighting_params p;
    if (!params_of(weighting, &p) || !(f_hz >= 0)) {
        return NAN;
    }
    double num[WF_MAX_SECTIONS][3], den[WF_MAX_SECTIONS][3], wp[WF_MAX_SECTIONS];
    size_t n = analog_sections(&p, num, den, wp);
    double w = 2 * PW_PI * f_hz, h = 1.0;
    for (size_t i = 0; i < n; i++) {
        h *= analog_section(num[i], den[i], w);
    }
    return h;
}

void pw_weighting_filter_destroy(pw_weighting_filter *filter)
{
    if (filter) {
        pw_free(filter->ctx, filter);
    }
}

pw_status pw_weighting_filter_create(pw_context *ctx, pw_comfort_weighting weighting, double fs_hz,
                                     pw_weighting_filter **out)
{
    if (!out) {
        return PW_FAIL(ctx, PW_EINVAL, "pw_weighting_filter_create: out is NULL");
    }
    *out = NULL;
    weighting_params p;
    if (!params_of(weighting, &p)) {
        return PW_FAIL(ctx, PW_EINVAL, "comfort: unknown weighting %d", (int)weighting);
    }
    /* The 0.4 Hz high-pass must be representable: at least a few samples per second. */
    if (!(fs_hz >= 4.0) || !isfinite(fs_hz)) {
        return PW_FAIL(ctx, PW_EINVAL,
                       "comfort: sample rate fs = %g Hz, must be finite and >= 4 Hz", fs_hz);
    }
    pw_weighting_filter *f = pw_calloc(ctx, 1, sizeof *f);
    if (!f) {
        return PW_ENOMEM;
    }
    f->ctx = ctx;
    f->fs = fs_hz;
    double num[WF_MAX_SECTIONS][3], den[WF_MAX_SECTIONS][3], wp[WF_MAX_SECTIONS];
    size_t n = analog_sections(&p, num, den, wp);
    double T = 1.0 / fs_hz;
    for (size_t i = 0; i < n; i++) {
        if (wp[i] / (2 * PW_PI) >= 0.45 * fs_hz) {
            pw_message(ctx, PW_MSG_WARNING,
                       "comfort: the %s weighting section at %g Hz is above 0.45 fs (fs = %g "
                       "Hz) and is left out",
                       weighting == PW_WEIGHTING_WB ? "Wb" : "Wd", wp[i] / (2 * PW_PI), fs_hz);
            /* Only the 100 Hz low-pass can get here (fs >= 4 Hz keeps the 0.4 Hz
             * high-pass, which carries K, below 0.45 fs). */
            continue;
        }
        double c = wp[i] / tan(0.5 * wp[i] * T), c2 = c * c;
        double B0 = num[i][0] + num[i][1] * c + num[i][2] * c2;
        double B1 = 2 * num[i][0] - 2 * num[i][2] * c2;
        double B2 = num[i][0] - num[i][1] * c + num[i][2] * c2;
        double A0 = den[i][0] + den[i][1] * c + den[i][2] * c2;
        double A1 = 2 * den[i][0] - 2 * den[i][2] * c2;
        double A2 = den[i][0] - den[i][1] * c + den[i][2] * c2;
        biquad *s = &f->s[f->n++];
        s->b0 = B0 / A0;
        s->b1 = B1 / A0;
        s->b2 = B2 / A0;
        s->a1 = A1 / A0;
        s->a2 = A2 / A0;
    }
    pw_weighting_filter_reset(f);
    *out = f;
    return PW_OK;
}

void pw_weighting_filter_reset(pw_weighting_filter *filter)
{
    for (size_t i = 0; i < filter->n; i++) {
        filter->s[i].z1 = 0;
        filter->s[i].z2 = 0;
    }
}

void pw_weighting_filter_prime(pw_weighting_filter *filter, double x0)
{
    /* Steady state of each DF-II-transposed section for a constant input (as scipy's
     * lfilter_zi · x0): with y = g x, g = (b0+b1+b2)/(1+a1+a2), z2 = b2 x - a2 y and
     * z1 = b1 x - a1 y + z2 reproduce y = b0 x + z1. The cascade's high-pass has g = 0, so a
     * constant offset (gravity in an IMU's z axis) leaves no start-up transient. */
    double x = x0;
    for (size_t i = 0; i < filter->n; i++) {
        biquad *s = &filter->s[i];
        double den = 1.0 + s->a1 + s->a2;
        double g = den != 0.0 ? (s->b0 + s->b1 + s->b2) / den : 0.0;
        double y = g * x;
        s->z2 = s->b2 * x - s->a2 * y;
        s->z1 = s->b1 * x - s->a1 * y + s->z2;
        x = y;
    }
}

size_t pw_weighting_filter_sections(const pw_weighting_filter *filter)
{
    return filter->n;
}

static double filter_sample(pw_weighting_filter *f, double x)
{
    for (size_t i = 0; i < f->n; i++) {
        biquad *s = &f->s[i];
        double y = s->b0 * x + s->z1;
        s->z1 = s->b1 * x - s->a1 * y + s->z2;
        s->z2 = s->b2 * x - s->a2 * y;
        x = y;
    }
    return x;
}

void pw_weighting_filter_apply(pw_weighting_filter *filter, const double *x, double *y, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        y[i] = filter_sample(filter, x[i]);
    }
}

double pw_weighting_filter_response(const pw_weighting_filter *filter, double f_hz)
{
    double w = 2 * PW_PI * f_hz / filter->fs;
    /* z^-1 = cos w - j sin w */
    double c1 = cos(w), s1 = -sin(w), c2 = cos(2 * w), s2 = -sin(2 * w);
    double h = 1.0;
    for (size_t i = 0; i < filter->n; i++) {
        const biquad *s = &filter->s[i];
        double nr = s->b0 + s->b1 * c1 + s->b2 * c2, ni = s->b1 * s1 + s->b2 * s2;
        double dr = 1.0 + s->a1 * c1 + s->a2 * c2, di = s->a1 * s1 + s->a2 * s2;
        h *= sqrt((nr * nr + ni * ni) / (dr * dr + di * di));
    }
    return h;
}

/* ---- Comfort ------------------------------------------------------------------------- */

struct pw_comfort {
    pw_context *ctx;
    pw_comfort_config cfg;
    double fs;
    size_t nch;
    pw_comfort_axis axis[3];
    pw_weighting_filter *filt[3]; /* per channel */
    pw_comfort_block_fn on_block;
    pw_comfort_zone_fn on_zone;
    void *user;
    size_t block_n;  /* samples per block */
    size_t zone_nb;  /* blocks per zone */
    double sumsq[3]; /* per channel, current block */
    double speed_sum;
    size_t speed_count;
    size_t fill;     /* samples in the current block */
    double t_block0; /* time of the block's first sample */
    double t_last;   /* time of the last sample */
    size_t pushed;
    size_t block_index;
    size_t zone_index;
    size_t zone_fill; /* blocks in the current zone */
    double t_zone0;
    double t_zone_end;
    double *zone_rms; /* 3 x zone_nb, per axis */
    double *scratch;  /* zone_nb */
};

void pw_comfort_config_init(pw_comfort_config *cfg)
{
    cfg->block_s = 5.0;
    cfg->zone_s = 300.0;
    cfg->percentile = 95.0;
}

const char *pw_comfort_class(double n)
{
    if (isnan(n)) {
        return "invalid";
    }
    if (n < 1) {
        return "very comfortable";
    }
    if (n < 2) {
        return "comfortable";
    }
    if (n < 4) {
        return "medium";
    }
    if (n < 5) {
        return "uncomfortable";
    }
    return "very uncomfortable";
}

void pw_comfort_destroy(pw_comfort *comfort)
{
    if (!comfort) {
        return;
    }
    for (size_t c = 0; c < 3; c++) {
        pw_weighting_filter_destroy(comfort->filt[c]);
    }
    pw_free(comfort->ctx, comfort->zone_rms);
    pw_free(comfort->ctx, comfort->scratch);
    pw_free(comfort->ctx, comfort);
}

pw_status pw_comfort_create(pw_context *ctx, const pw_comfort_config *cfg, double fs_hz,
                            size_t n_channels, const pw_comfort_axis *axes,
                            pw_comfort_block_fn on_block, pw_comfort_zone_fn on_zone, void *user,
                            pw_comfort **out)
{
    if (!out) {
        return PW_FAIL(ctx, PW_EINVAL, "pw_comfort_create: out is NULL");
    }
    *out = NULL;
    pw_comfort_config def;
    if (!cfg) {
        pw_comfort_config_init(&def);
        cfg = &def;
    }
    if (n_channels == 0 || n_channels > 3 || !axes) {
        return PW_FAIL(ctx, PW_EINVAL, "comfort: %zu channels, need 1..3 with their axes",
                       n_channels);
    }
    int seen[3] = {0, 0, 0};
    for (size_t c = 0; c < n_channels; c++) {
        if ((unsigned)axes[c] > PW_COMFORT_Z) {
            return PW_FAIL(ctx, PW_EINVAL, "comfort: channel %zu has unknown axis %d", c,
                           (int)axes[c]);
        }
        if (seen[axes[c]]++) {
            return PW_FAIL(ctx, PW_EINVAL, "comfort: axis %c given twice", "XYZ"[axes[c]]);
        }
    }
    if (!(fs_hz > 0) || !isfinite(fs_hz)) {
        return PW_FAIL(ctx, PW_EINVAL, "comfort: sample rate fs = %g Hz, must be finite and > 0",
                       fs_hz);
    }
    /* The ranges of the settings table (pw_comfort_settings), then what needs fs. */
    pw_status cst = pw_comfort_config_check(ctx, cfg);
    if (cst != PW_OK) {
        return cst;
    }
    if (cfg->block_s * fs_hz < 1.5) {
        return PW_FAIL(ctx, PW_EINVAL, "comfort: block = %g s, must be > 0 and >= 2 samples",
                       cfg->block_s);
    }
    if (!(cfg->zone_s >= cfg->block_s) || !isfinite(cfg->zone_s) ||
        cfg->zone_s / cfg->block_s > 1e6) {
        return PW_FAIL(ctx, PW_EINVAL, "comfort: zone = %g s, must be >= block = %g s", cfg->zone_s,
                       cfg->block_s);
    }
    if (!(cfg->percentile >= 0 && cfg->percentile <= 100)) {
        return PW_FAIL(ctx, PW_EINVAL, "comfort: percentile = %g, must be in 0..100",
                       cfg->percentile);
    }
    pw_comfort *cm = pw_calloc(ctx, 1, sizeof *cm);
    if (!cm) {
        return PW_ENOMEM;
    }
    cm->ctx = ctx;
    cm->cfg = *cfg;
    cm->fs = fs_hz;
    cm->nch = n_channels;
    cm->on_block = on_block;
    cm->on_zone = on_zone;
    cm->user = user;
    cm->block_n = (size_t)floor(cfg->block_s * fs_hz + 0.5);
    cm->zone_nb = (size_t)floor(cfg->zone_s / cfg->block_s + 0.5);
    for (size_t c = 0; c < n_channels; c++) {
        cm->axis[c] = axes[c];
        pw_status st = pw_weighting_filter_create(
            ctx, axes[c] == PW_COMFORT_Z ? PW_WEIGHTING_WB : PW_WEIGHTING_WD, fs_hz, &cm->filt[c]);
        if (st != PW_OK) {
            pw_comfort_destroy(cm);
            return st;
        }
    }
    cm->zone_rms = pw_calloc(ctx, 3 * cm->zone_nb, sizeof(double));
    cm->scratch = pw_calloc(ctx, cm->zone_nb, sizeof(double));
    if (!cm->zone_rms || !cm->scratch) {
        pw_comfort_destroy(cm);
        return PW_ENOMEM;
    }
    pw_comfort_reset(cm);
    *out = cm;
    return PW_OK;
}

void pw_comfort_reset(pw_comfort *comfort)
{
    for (size_t c = 0; c < comfort->nch; c++) {
        pw_weighting_filter_reset(comfort->filt[c]);
        comfort->sumsq[c] = 0;
    }
    comfort->speed_sum = 0;
    comfort->speed_count = 0;
    comfort->fill = 0;
    comfort->pushed = 0;
    comfort->block_index = 0;
    comfort->zone_index = 0;
    comfort->zone_fill = 0;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Type-7 percentile of v[0..n) (sorted in place). */
static double percentile(double *v, size_t n, double p)
{
    qsort(v, n, sizeof v[0], cmp_double);
    if (n == 1) {
        return v[0];
    }
    double r = p / 100.0 * (double)(n - 1);
    size_t i = (size_t)floor(r);
    if (i >= n - 1) {
        return v[n - 1];
    }
    double fr = r - (double)i;
    return v[i] + fr * (v[i + 1] - v[i]);
}

static pw_status emit_zone(pw_comfort *cm, int complete)
{
    pw_comfort_zone z;
    z.index = cm->zone_index++;
    z.t_start_s = cm->t_zone0;
    z.t_end_s = cm->t_zone_end;
    z.n_blocks = cm->zone_fill;
    z.complete = complete;
    double sum = 0;
    for (int a = 0; a < 3; a++) {
        z.a_p95[a] = NAN;
    }
    for (size_t c = 0; c < cm->nch; c++) {
        int a = (int)cm->axis[c];
        memcpy(cm->scratch, cm->zone_rms + (size_t)a * cm->zone_nb, cm->zone_fill * sizeof(double));
        z.a_p95[a] = percentile(cm->scratch, cm->zone_fill, cm->cfg.percentile);
        sum += z.a_p95[a] * z.a_p95[a];
    }
    z.n_mv = 6.0 * sqrt(sum);
    cm->zone_fill = 0;
    return cm->on_zone ? cm->on_zone(cm->user, &z) : PW_OK;
}

static pw_status finish_block(pw_comfort *cm)
{
    pw_comfort_block b;
    b.index = cm->block_index++;
    b.t_start_s = cm->t_block0;
    b.t_end_s = cm->t_last + 1.0 / cm->fs;
    b.speed_mps = cm->speed_count ? cm->speed_sum / (double)cm->speed_count : NAN;
    for (int a = 0; a < 3; a++) {
        b.a_rms[a] = NAN;
        b.cc[a] = NAN;
    }
    if (cm->zone_fill == 0) {
        cm->t_zone0 = b.t_start_s;
    }
    for (size_t c = 0; c < cm->nch; c++) {
        int a = (int)cm->axis[c];
        double rms = sqrt(cm->sumsq[c] / (double)cm->block_n);
        b.a_rms[a] = rms;
        /* EN 12299: C_Cx = 4 a_XP, C_Cy = 4 a_YP (Wd), C_Cz = 2 a_ZP (Wb). */
        b.cc[a] = (a == PW_COMFORT_Z ? 2.0 : 4.0) * rms;
        cm->zone_rms[(size_t)a * cm->zone_nb + cm->zone_fill] = rms;
        cm->sumsq[c] = 0;
    }
    cm->zone_fill++;
    cm->t_zone_end = b.t_end_s;
    cm->fill = 0;
    cm->speed_sum = 0;
    cm->speed_count = 0;
    pw_status st = cm->on_block ? cm->on_block(cm->user, &b) : PW_OK;
    if (st != PW_OK) {
        return st;
    }
    if (cm->zone_fill == cm->zone_nb) {
        return emit_zone(cm, 1);
    }
    return PW_OK;
}

pw_status pw_comfort_push(pw_comfort *comfort, const double *acc, const double *speed_mps,
                          const double *time_s, size_t n_frames)
{
    pw_comfort *cm = comfort;
    if (n_frames > 0 && !acc) {
        return PW_FAIL(cm->ctx, PW_EINVAL, "pw_comfort_push: acc is NULL");
    }
    for (size_t i = 0; i < n_frames; i++) {
        size_t frame = cm->pushed++;
        const double *row = acc + i * cm->nch;
        double t = time_s ? time_s[i] : (double)frame / cm->fs;
        if (cm->fill == 0) {
            cm->t_block0 = t;
        }
        for (size_t c = 0; c < cm->nch; c++) {
            if (!isfinite(row[c])) {
                return PW_FAIL(cm->ctx, PW_EDATA,
                               "comfort: non-finite acceleration in channel %zu at frame %zu", c,
                               frame);
            }
            if (frame == 0) {
                /* Start every filter at the steady state of the first sample. */
                pw_weighting_filter_prime(cm->filt[c], row[c]);
            }
            double y = filter_sample(cm->filt[c], row[c]);
            cm->sumsq[c] += y * y;
        }
        if (speed_mps && isfinite(speed_mps[i])) {
            cm->speed_sum += speed_mps[i];
            cm->speed_count++;
        }
        cm->t_last = t;
        if (++cm->fill == cm->block_n) {
            pw_status st = finish_block(cm);
            if (st != PW_OK) {
                return st;
            }
        }
    }
    return PW_OK;
}

pw_status pw_comfort_finish(pw_comfort *comfort)
{
    if (comfort->zone_fill > 0) {
        return emit_zone(comfort, 0);
    }
    return PW_OK;
}
