/*
 * signal_settings.c — the settings tables of the measuring configurations (Welch PSD,
 * Sperling ride index, peak search, EN 12299 comfort, speed bins): one row per setting, from
 * which the defaults (the config_init functions give the same values, tests/signal checks
 * it), the checks of the create functions, the command-line options, the help lines and the
 * sidecar lines come (polywear/core.h, docs/settings.md).
 *
 * The keys are the names the sidecars of `polywear psd`, `ride`, `peaks`, `comfort` and
 * `resonance` have always used (`nperseg`, `window_s`, `bin_width_kmh`, ...), so that a
 * sidecar line `KEY: VALUE` is also `--set KEY=VALUE`, and pw_psd_settings_load reads the
 * lines this table writes.
 */
#include "signal_impl.h"

#include <math.h>
#include <stddef.h>

_Static_assert(sizeof(pw_window) == sizeof(int), "pw_window has the size of int");
_Static_assert(sizeof(pw_detrend) == sizeof(int), "pw_detrend has the size of int");
_Static_assert(sizeof(pw_average) == sizeof(int), "pw_average has the size of int");
_Static_assert(sizeof(pw_sperling_weighting) == sizeof(int), "weighting has the size of int");
_Static_assert(sizeof(pw_sperling_method) == sizeof(int), "method has the size of int");

#define NROWS_(a) (sizeof(a) / sizeof *(a))
#define INF_      HUGE_VAL
#define OPEN_     (PW_SETTING_MIN_OPEN | PW_SETTING_MAX_OPEN)

/* Row builders: R_NUM(key, struct, field, type, unit, min, max, flags, default, help),
 * R_KMH (a speed typed in km/h) and R_NAMES(key, struct, field, choices, default, help). */
#define R_NUM(key, st, fld, type, unit, lo, hi, fl, def, help)                                     \
    {                                                                                              \
        key, offsetof(st, fld), type, unit, NULL, 1.0, lo, hi, fl, def, NULL, 0, help              \
    }
#define R_KMH(key, st, fld, lo, hi, fl, def, help)                                                 \
    {                                                                                              \
        key, offsetof(st, fld), PW_SETTING_DOUBLE, "m/s", "km/h", 3.6, lo, hi, fl, def, NULL, 0,   \
            help                                                                                   \
    }
#define R_NAMES(key, st, fld, ch, def, help)                                                       \
    {                                                                                              \
        key, offsetof(st, fld), PW_SETTING_ENUM, "", NULL, 1.0, -INF_, INF_, 0, def, ch,           \
            NROWS_(ch), help                                                                       \
    }

/* ---- Welch --------------------------------------------------------------------------------- */

/* FFTW takes int lengths: at most 2^30 samples per segment and transform. */
#define MAX_LEN_ 1073741824.0

static const pw_setting_choice windows_[] = {
    {"hann", PW_WINDOW_HANN}, {"hamming", PW_WINDOW_HAMMING}, {"boxcar", PW_WINDOW_BOXCAR}};
static const pw_setting_choice detrends_[] = {
    {"constant", PW_DETREND_CONSTANT}, {"linear", PW_DETREND_LINEAR}, {"none", PW_DETREND_NONE}};
static const pw_setting_choice averages_[] = {{"mean", PW_AVERAGE_MEAN},
                                              {"median", PW_AVERAGE_MEDIAN}};

static const pw_setting welch_[] = {
    R_NUM("nperseg", pw_psd_config, nperseg, PW_SETTING_SIZE, "", 1, MAX_LEN_, 0, 256,
          "Welch segment length [samples]"),
    R_NUM("noverlap", pw_psd_config, noverlap, PW_SETTING_SIZE, "", 0, MAX_LEN_,
          PW_SETTING_NAN_AUTO, NAN,
          "overlap of the segments [samples], < nperseg (auto: nperseg/2)"),
    R_NUM("nfft", pw_psd_config, nfft, PW_SETTING_SIZE, "", 0, MAX_LEN_, 0, 0,
          "FFT length [samples], >= nperseg, zero padding when larger (0: nperseg)"),
    R_NAMES("window", pw_psd_config, window, windows_, PW_WINDOW_HANN, "window of each segment"),
    R_NAMES("detrend", pw_psd_config, detrend, detrends_, PW_DETREND_CONSTANT,
            "trend removed from each segment"),
    R_NAMES("average", pw_psd_config, average, averages_, PW_AVERAGE_MEAN,
            "average of the segment periodograms (median: bias-corrected, robust to transients)"),
};

/* Segment overlap of a Welch-type configuration: noverlap ((size_t)-1 = auto, nperseg/2)
 * must be less than nperseg. */
static pw_status check_overlap(pw_context *ctx, size_t nperseg, size_t noverlap_set)
{
    size_t noverlap = noverlap_set == (size_t)-1 ? nperseg / 2 : noverlap_set;
    if (noverlap >= nperseg) {
        return PW_FAIL(ctx, PW_EINVAL, "noverlap = %zu must be less than nperseg = %zu", noverlap,
                       nperseg);
    }
    return PW_OK;
}

const pw_setting *pw_welch_settings(size_t *n)
{
    *n = NROWS_(welch_);
    return welch_;
}

pw_status pw_psd_config_check(pw_context *ctx, const pw_psd_config *cfg)
{
    pw_status st = pw_settings_check(ctx, welch_, NROWS_(welch_), cfg);
    if (st != PW_OK) {
        return st;
    }
    if (check_overlap(ctx, cfg->nperseg, cfg->noverlap) != PW_OK) {
        return PW_EINVAL;
    }
    if (cfg->nfft != 0 && cfg->nfft < cfg->nperseg) {
        return PW_FAIL(ctx, PW_EINVAL, "nfft = %zu must be >= nperseg = %zu", cfg->nfft,
                       cfg->nperseg);
    }
    return PW_OK;
}

/* ---- Sperling ------------------------------------------------------------------------------ */

static const pw_setting_choice weightings_[] = {{"rational", PW_SPERLING_RATIONAL},
                                                {"table", PW_SPERLING_TABLE}};
static const pw_setting_choice methods_[] = {{"rms", PW_SPERLING_RMS},
                                             {"lines", PW_SPERLING_LINES}};

static const pw_setting sperling_[] = {
    R_NUM("window_s", pw_sperling_config, window_s, PW_SETTING_DOUBLE, "s", 0, INF_, OPEN_, 5,
          "ride-index window length (at least 8 samples)"),
    R_NUM("step_s", pw_sperling_config, step_s, PW_SETTING_DOUBLE, "s", 0, INF_,
          PW_SETTING_MAX_OPEN, 0, "hop between window starts (0: window_s)"),
    R_NAMES("weighting", pw_sperling_config, weighting, weightings_, PW_SPERLING_RATIONAL,
            "Sperling weighting B(f): closed-form rational or Sperling's piecewise table"),
    R_NAMES("method", pw_sperling_config, method, methods_, PW_SPERLING_RMS,
            "Wz from the integral of B^2 G (rms) or from the spectral lines (lines)"),
    R_NUM("band_lo_hz", pw_sperling_config, band_lo_hz, PW_SETTING_DOUBLE, "Hz", 0, INF_,
          PW_SETTING_MAX_OPEN, 0.5, "lower edge of the ride-index band"),
    R_NUM("band_hi_hz", pw_sperling_config, band_hi_hz, PW_SETTING_DOUBLE, "Hz", 0, INF_, OPEN_, 30,
          "upper edge of the ride-index band, > band_lo_hz (clipped at fs/2)"),
};

const pw_setting *pw_sperling_settings(size_t *n)
{
    *n = NROWS_(sperling_);
    return sperling_;
}

pw_status pw_sperling_config_check(pw_context *ctx, const pw_sperling_config *cfg)
{
    pw_status st = pw_settings_check(ctx, sperling_, NROWS_(sperling_), cfg);
    if (st != PW_OK) {
        return st;
    }
    if (!(cfg->band_hi_hz > cfg->band_lo_hz)) {
        return PW_FAIL(ctx, PW_EINVAL, "band_hi_hz = %.10g Hz: must be > band_lo_hz = %.10g Hz",
                       cfg->band_hi_hz, cfg->band_lo_hz);
    }
    return PW_OK;
}

/* ---- Peak search --------------------------------------------------------------------------- */

static const pw_setting peak_search_[] = {
    R_NUM("fmin_hz", pw_peak_search_config, peaks.fmin_hz, PW_SETTING_DOUBLE, "Hz", 0, INF_,
          PW_SETTING_MAX_OPEN, 0.5, "lowest peak frequency kept"),
    R_NUM("fmax_hz", pw_peak_search_config, peaks.fmax_hz, PW_SETTING_DOUBLE, "Hz", 0, INF_,
          PW_SETTING_MIN_OPEN, INFINITY, "highest peak frequency kept, > fmin_hz (inf: Nyquist)"),
    R_NUM("min_prominence_db", pw_peak_search_config, peaks.min_prominence_db, PW_SETTING_DOUBLE,
          "dB", 0, INF_, PW_SETTING_MAX_OPEN, PW_PEAKS_PROMINENCE_FLOOR_DB,
          "prominence threshold: the floor of the automatic threshold, or the fixed one"),
    R_NUM("prominence_auto", pw_peak_search_config, prominence_auto, PW_SETTING_BOOL, "", 0, 1, 0,
          1,
          "threshold max(min_prominence_db, the prominence Welch noise reaches over the bins "
          "searched) (0: min_prominence_db fixed)"),
    R_NUM("max_peaks_per_spectrum", pw_peak_search_config, max_peaks, PW_SETTING_SIZE, "", 1, 1e6,
          0, 40, "most prominent peaks kept per spectrum"),
    R_NUM("match_tolerance_hz", pw_peak_search_config, match_tolerance_hz, PW_SETTING_DOUBLE, "Hz",
          0, INF_, PW_SETTING_MAX_OPEN | PW_SETTING_NAN_AUTO, NAN,
          "peaks of two runs match within max(this, match_tolerance_rel f) (auto: two frequency "
          "bins)"),
    R_NUM("match_tolerance_rel", pw_peak_search_config, match_tolerance_rel, PW_SETTING_DOUBLE, "",
          0, 1, 0, 0.03, "relative peak-matching tolerance"),
};

const pw_setting *pw_peak_search_settings(size_t *n)
{
    *n = NROWS_(peak_search_);
    return peak_search_;
}

pw_status pw_peak_search_config_check(pw_context *ctx, const pw_peak_search_config *cfg)
{
    pw_status st = pw_settings_check(ctx, peak_search_, NROWS_(peak_search_), cfg);
    if (st != PW_OK) {
        return st;
    }
    if (!(cfg->peaks.fmax_hz > cfg->peaks.fmin_hz)) {
        return PW_FAIL(ctx, PW_EINVAL, "fmax_hz = %.10g Hz: must be > fmin_hz = %.10g Hz",
                       cfg->peaks.fmax_hz, cfg->peaks.fmin_hz);
    }
    return PW_OK;
}

/* ---- EN 12299 comfort ---------------------------------------------------------------------- */

static const pw_setting comfort_[] = {
    R_NUM("block_s", pw_comfort_config, block_s, PW_SETTING_DOUBLE, "s", 0, INF_, OPEN_, 5,
          "rms block length (at least 2 samples)"),
    R_NUM("zone_s", pw_comfort_config, zone_s, PW_SETTING_DOUBLE, "s", 0, INF_, OPEN_, 300,
          "N_MV zone length, >= block_s"),
    R_NUM("percentile", pw_comfort_config, percentile, PW_SETTING_DOUBLE, "", 0, 100, 0, 95,
          "percentile of the block rms values in a zone"),
};

const pw_setting *pw_comfort_settings(size_t *n)
{
    *n = NROWS_(comfort_);
    return comfort_;
}

pw_status pw_comfort_config_check(pw_context *ctx, const pw_comfort_config *cfg)
{
    pw_status st = pw_settings_check(ctx, comfort_, NROWS_(comfort_), cfg);
    if (st != PW_OK) {
        return st;
    }
    if (!(cfg->zone_s >= cfg->block_s)) {
        return PW_FAIL(ctx, PW_EINVAL, "zone_s = %.10g s: must be >= block_s = %.10g s",
                       cfg->zone_s, cfg->block_s);
    }
    return PW_OK;
}

/* ---- Speed bins ---------------------------------------------------------------------------- */

static const pw_setting ride_bins_[] = {
    R_KMH("bin_width_kmh", pw_ride_bins_config, bin_width_mps, 0, INF_, OPEN_, 5.0 / 3.6,
          "speed bin width"),
    R_KMH("max_speed_kmh", pw_ride_bins_config, max_speed_mps, 0, INF_, OPEN_, 400.0 / 3.6,
          "upper end of the binned speeds, > bin_width_kmh (at most 1e5 bins)"),
    R_NUM("min_windows", pw_ride_bins_config, min_windows, PW_SETTING_SIZE, "", 1, 1e9, 0, 2,
          "windows a bin needs to take part in peak finding"),
    R_NUM("min_prominence", pw_ride_bins_config, min_prominence, PW_SETTING_DOUBLE, "", 0, INF_,
          PW_SETTING_MAX_OPEN, 0.1, "prominence of a flagged resonance speed [Wz units]"),
};

const pw_setting *pw_ride_bins_settings(size_t *n)
{
    *n = NROWS_(ride_bins_);
    return ride_bins_;
}

pw_status pw_ride_bins_config_check(pw_context *ctx, const pw_ride_bins_config *cfg)
{
    pw_status st = pw_settings_check(ctx, ride_bins_, NROWS_(ride_bins_), cfg);
    if (st != PW_OK) {
        return st;
    }
    if (!(cfg->max_speed_mps > cfg->bin_width_mps) ||
        cfg->max_speed_mps / cfg->bin_width_mps > 1e5) {
        return PW_FAIL(ctx, PW_EINVAL,
                       "max_speed_kmh = %.10g km/h: must be > bin_width_kmh = %.10g km/h and give "
                       "at most 1e5 bins",
                       3.6 * cfg->max_speed_mps, 3.6 * cfg->bin_width_mps);
    }
    return PW_OK;
}

/* ---- Campbell map and order spectrum ------------------------------------------------------- */

static const pw_setting campbell_[] = {
    R_NUM("nperseg", pw_campbell_config, nperseg, PW_SETTING_SIZE, "", 8, MAX_LEN_, 0, 1024,
          "STFT segment length [samples]"),
    R_NUM("noverlap", pw_campbell_config, noverlap, PW_SETTING_SIZE, "", 0, MAX_LEN_,
          PW_SETTING_NAN_AUTO, NAN,
          "overlap of the segments [samples], < nperseg (auto: nperseg/2)"),
    R_NAMES("window", pw_campbell_config, window, windows_, PW_WINDOW_HANN,
            "window of each STFT segment"),
    R_KMH("speed_min_kmh", pw_campbell_config, speed_min_mps, 0, INF_, PW_SETTING_MAX_OPEN, 0,
          "lower edge of the first speed bin"),
    R_KMH("speed_max_kmh", pw_campbell_config, speed_max_mps, 0, INF_, OPEN_, 100.0 / 3.6,
          "upper edge of the last speed bin, > speed_min_kmh"),
    R_KMH("speed_bin_kmh", pw_campbell_config, speed_bin_mps, 0, INF_, OPEN_, 2.0 / 3.6,
          "speed bin width (at most 1e5 bins)"),
};

const pw_setting *pw_campbell_settings(size_t *n)
{
    *n = NROWS_(campbell_);
    return campbell_;
}

pw_status pw_campbell_config_check(pw_context *ctx, const pw_campbell_config *cfg)
{
    pw_status st = pw_settings_check(ctx, campbell_, NROWS_(campbell_), cfg);
    if (st != PW_OK) {
        return st;
    }
    if (check_overlap(ctx, cfg->nperseg, cfg->noverlap) != PW_OK) {
        return PW_EINVAL;
    }
    if (!(cfg->speed_max_mps > cfg->speed_min_mps) ||
        (cfg->speed_max_mps - cfg->speed_min_mps) / cfg->speed_bin_mps > 1e5) {
        return PW_FAIL(ctx, PW_EINVAL,
                       "speed_max_kmh = %.10g km/h: must be > speed_min_kmh = %.10g km/h and give "
                       "at most 1e5 bins of speed_bin_kmh = %.10g km/h",
                       3.6 * cfg->speed_max_mps, 3.6 * cfg->speed_min_mps,
                       3.6 * cfg->speed_bin_mps);
    }
    return PW_OK;
}

static const pw_setting order_[] = {
    R_NUM("wheel_diameter_m", pw_order_config, wheel_diameter_m, PW_SETTING_DOUBLE, "m", 0.2, 2,
          PW_SETTING_NAN_AUTO, NAN,
          "wheel diameter (auto: the campaign's vehicle; a library caller must set it)"),
    R_NUM("samples_per_rev", pw_order_config, samples_per_rev, PW_SETTING_SIZE, "", 8, 65536, 0,
          256, "angular samples per revolution (orders up to half of it)"),
    R_NUM("revs_per_segment", pw_order_config, revs_per_segment, PW_SETTING_SIZE, "", 1, 4096, 0,
          16, "revolutions per order-spectrum segment (order resolution 1/this)"),
    R_KMH("min_speed_kmh", pw_order_config, min_speed_mps, 0, INF_, OPEN_, 10.0 / 3.6,
          "order tracking only above this speed"),
    R_NAMES("order_window", pw_order_config, window, windows_, PW_WINDOW_HANN,
            "window of each order-spectrum segment (50 % overlap)"),
};

const pw_setting *pw_order_settings(size_t *n)
{
    *n = NROWS_(order_);
    return order_;
}

pw_status pw_order_config_check(pw_context *ctx, const pw_order_config *cfg)
{
    pw_status st = pw_settings_check(ctx, order_, NROWS_(order_), cfg);
    if (st != PW_OK) {
        return st;
    }
    if (isnan(cfg->wheel_diameter_m)) {
        return PW_FAIL(ctx, PW_EINVAL, "wheel_diameter_m = auto: must be set (in [0.2, 2] m)");
    }
    return PW_OK;
}
