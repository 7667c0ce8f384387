/*
 * suite_settings.c — the settings tables of the measuring configurations (Welch, Sperling,
 * peak search, comfort, speed bins, Campbell map, order spectrum): the defaults of every row are
 * those of the config_init functions, the check functions (what the create functions run) refuse
 * every field outside its row's range with the row's key and range in the message, the create
 * functions refuse it the same way, and the YAML lines read back bit for bit.
 */
#include "pw_check.h"
#include "pw_test_common.h"

#include "polywear/signal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef pw_status (*check_fn)(pw_context *ctx, const void *cfg);

static pw_status check_welch(pw_context *ctx, const void *cfg)
{
    return pw_psd_config_check(ctx, cfg);
}
static pw_status check_sperling(pw_context *ctx, const void *cfg)
{
    return pw_sperling_config_check(ctx, cfg);
}
static pw_status check_peaks(pw_context *ctx, const void *cfg)
{
    return pw_peak_search_config_check(ctx, cfg);
}
static pw_status check_comfort(pw_context *ctx, const void *cfg)
{
    return pw_comfort_config_check(ctx, cfg);
}
static pw_status check_bins(pw_context *ctx, const void *cfg)
{
    return pw_ride_bins_config_check(ctx, cfg);
}
static pw_status check_campbell(pw_context *ctx, const void *cfg)
{
    return pw_campbell_config_check(ctx, cfg);
}
static pw_status check_order(pw_context *ctx, const void *cfg)
{
    return pw_order_config_check(ctx, cfg);
}

/* One configuration: its table, its config_init result and its check. */
typedef struct {
    const char *name;
    const pw_setting *rows;
    size_t n;
    const void *init;
    size_t size;
    check_fn check;
    const void *valid; /* a configuration that passes the check (NULL: init does) */
} table_case;

static void test_defaults(const table_case *t)
{
    unsigned char filled[512];
    PW_CHECK(t->size <= sizeof filled, "%s fits", t->name);
    memcpy(filled, t->init, t->size);
    /* Every field a row describes is overwritten first, so that only the row's default can
     * make it equal to config_init. */
    for (size_t i = 0; i < t->n; i++) {
        memset(filled + t->rows[i].offset, 0xA5, pw_test_setting_size(t->rows[i].type));
    }
    pw_settings_defaults(t->rows, t->n, filled);
    for (size_t i = 0; i < t->n; i++) {
        const pw_setting *s = &t->rows[i];
        PW_CHECK(memcmp((const char *)t->init + s->offset, filled + s->offset,
                        pw_test_setting_size(s->type)) == 0,
                 "%s: default of %s = config_init", t->name, s->key);
        PW_CHECK(s->help && s->help[0] && !strchr(s->key, ' '), "%s: key and help of %s", t->name,
                 s->key);
    }
}

/* A value just outside the row's range (or a value without a name); 0 if the row has none. */
static int break_field(const pw_setting *s, void *obj)
{
    char *f = (char *)obj + s->offset;
    switch (s->type) {
    case PW_SETTING_DOUBLE:
        if (isfinite(s->max)) {
            *(double *)f = s->max + fabs(s->max) + 1.0;
        } else if (s->flags & PW_SETTING_MAX_OPEN) {
            *(double *)f = HUGE_VAL; /* must be finite */
        } else if (s->flags & PW_SETTING_MIN_OPEN) {
            *(double *)f = s->min; /* > min: min itself is out */
        } else {
            *(double *)f = s->min - 1.0;
        }
        return 1;
    case PW_SETTING_SIZE:
        if (s->min >= 1) {
            *(size_t *)f = (size_t)s->min - 1;
        } else {
            *(size_t *)f = (size_t)s->max + 1;
        }
        return 1;
    case PW_SETTING_BOOL:
    case PW_SETTING_INT:
        *(int *)f = 2;
        return 1;
    case PW_SETTING_ENUM:
        *(int *)f = 77;
        return 1;
    default:
        return 0;
    }
}

static void test_ranges(pw_context *ctx, const table_case *t)
{
    unsigned char c[512];
    const void *valid = t->valid ? t->valid : t->init;
    PW_CHECK(t->check(ctx, valid) == PW_OK, "%s: defaults pass: %s", t->name,
             pw_context_message(ctx));
    for (size_t i = 0; i < t->n; i++) {
        const pw_setting *s = &t->rows[i];
        memcpy(c, valid, t->size);
        if (!break_field(s, c)) {
            continue;
        }
        pw_context_clear(ctx);
        pw_status st = t->check(ctx, c);
        const char *msg = pw_context_message(ctx);
        size_t kl = strlen(s->key);
        int names = s->type == PW_SETTING_ENUM;
        PW_CHECK(st == PW_EINVAL && strncmp(msg, s->key, kl) == 0 && msg[kl] == ' ' &&
                     strstr(msg, names ? "not one of" : "must be"),
                 "%s: %s out of range refused: %d '%s'", t->name, s->key, (int)st, msg);
        /* The same message through text (the command line's path), with PW_ERANGE. */
        if (!names && s->type != PW_SETTING_BOOL) {
            char text[64];
            pw_setting_format_value(s, c, text, sizeof text);
            unsigned char d[512];
            memcpy(d, valid, t->size);
            pw_context_clear(ctx);
            st = pw_settings_set(ctx, t->rows, t->n, d, s->key, text);
            PW_CHECK(st == PW_ERANGE && strncmp(pw_context_message(ctx), s->key, kl) == 0 &&
                         memcmp(d, valid, t->size) == 0,
                     "%s: %s = %s refused by set, object unchanged: '%s'", t->name, s->key, text,
                     pw_context_message(ctx));
        }
    }
    pw_context_clear(ctx);
}

static void test_yaml_round_trip(pw_context *ctx, const table_case *t, const void *odd)
{
    char buf[4096];
    size_t len = pw_settings_format_yaml(t->rows, t->n, odd, "", buf, sizeof buf);
    PW_CHECK(len < sizeof buf, "%s: yaml fits", t->name);
    unsigned char back[512];
    memcpy(back, t->init, t->size);
    size_t lines = 0;
    for (char *line = strtok(buf, "\n"); line; line = strtok(NULL, "\n")) {
        char *colon = strstr(line, ": ");
        char *hash = strstr(line, "  # ");
        PW_CHECK(colon != NULL, "%s: line '%s'", t->name, line);
        if (!colon) {
            continue;
        }
        *colon = '\0';
        if (hash) {
            *hash = '\0';
        }
        PW_CHECK(pw_settings_set(ctx, t->rows, t->n, back, line, colon + 2) == PW_OK,
                 "%s: %s = %s read back: %s", t->name, line, colon + 2, pw_context_message(ctx));
        lines++;
    }
    PW_CHECK(lines == t->n, "%s: %zu lines for %zu rows", t->name, lines, t->n);
    for (size_t i = 0; i < t->n; i++) {
        const pw_setting *s = &t->rows[i];
        PW_CHECK(memcmp((const char *)odd + s->offset, back + s->offset,
                        pw_test_setting_size(s->type)) == 0,
                 "%s: %s bit for bit", t->name, s->key);
    }
}

static void test_messages(pw_context *ctx)
{
    pw_psd_config w;
    pw_psd_config_init(&w);
    w.nperseg = 0;
    PW_CHECK(pw_psd_config_check(ctx, &w) == PW_EINVAL &&
                 strcmp(pw_context_message(ctx), "nperseg = 0: must be in [1, 1073741824]") == 0,
             "nperseg message: %s", pw_context_message(ctx));
    pw_psd *psd = NULL;
    PW_CHECK(pw_psd_create(ctx, &w, 100, &psd) == PW_EINVAL && !psd &&
                 strstr(pw_context_message(ctx), "nperseg = 0: must be"),
             "pw_psd_create checks through the table: %s", pw_context_message(ctx));
    pw_psd_config_init(&w);
    PW_CHECK(pw_settings_set(ctx, pw_welch_settings(&(size_t){0}), 6, &w, "noverlap", "100") ==
                     PW_OK &&
                 w.noverlap == 100,
             "noverlap 100");
    PW_CHECK(pw_settings_set(ctx, pw_welch_settings(&(size_t){0}), 6, &w, "noverlap", "auto") ==
                     PW_OK &&
                 w.noverlap == (size_t)-1,
             "noverlap auto is (size_t)-1");
    char v[32];
    pw_setting_format_value(pw_settings_find(pw_welch_settings(&(size_t){0}), 6, "noverlap"), &w, v,
                            sizeof v);
    PW_CHECK(strcmp(v, "auto") == 0, "noverlap formats as auto: %s", v);

    pw_sperling_config sp;
    pw_sperling_config_init(&sp);
    sp.band_lo_hz = 40;
    PW_CHECK(pw_sperling_config_check(ctx, &sp) == PW_EINVAL &&
                 strcmp(pw_context_message(ctx),
                        "band_hi_hz = 30 Hz: must be > band_lo_hz = 40 Hz") == 0,
             "band order: %s", pw_context_message(ctx));
    pw_ride_bins_config b;
    pw_ride_bins_config_init(&b);
    size_t nb;
    const pw_setting *rb = pw_ride_bins_settings(&nb);
    PW_CHECK(pw_settings_set(ctx, rb, nb, &b, "bin_width_kmh", "3.5") == PW_OK &&
                 b.bin_width_mps == 3.5 / 3.6,
             "bin width typed in km/h");
    PW_CHECK(pw_settings_set(ctx, rb, nb, &b, "bin_width_kmh", "0") == PW_ERANGE &&
                 strcmp(pw_context_message(ctx),
                        "bin_width_kmh = 0 km/h: must be finite and > 0 km/h") == 0,
             "bin width message: %s", pw_context_message(ctx));
    pw_ride_bins_config_init(&b);
    b.max_speed_mps = b.bin_width_mps;
    PW_CHECK(pw_ride_bins_config_check(ctx, &b) == PW_EINVAL, "max speed <= bin width");
    pw_comfort_config cc;
    pw_comfort_config_init(&cc);
    cc.zone_s = 2;
    PW_CHECK(pw_comfort_config_check(ctx, &cc) == PW_EINVAL &&
                 strcmp(pw_context_message(ctx), "zone_s = 2 s: must be >= block_s = 5 s") == 0,
             "zone message: %s", pw_context_message(ctx));
    pw_peak_search_config pk;
    pw_peak_search_config_init(&pk);
    pk.peaks.fmax_hz = 0.25;
    PW_CHECK(pw_peak_search_config_check(ctx, &pk) == PW_EINVAL &&
                 strcmp(pw_context_message(ctx), "fmax_hz = 0.25 Hz: must be > fmin_hz = 0.5 Hz") ==
                     0,
             "band message: %s", pw_context_message(ctx));
    pw_context_clear(ctx);
}

int suite_settings(void)
{
    pw_context *ctx = pw_context_create();
    pw_psd_config w;
    pw_psd_config_init(&w);
    pw_sperling_config sp;
    pw_sperling_config_init(&sp);
    pw_peak_search_config pk;
    pw_peak_search_config_init(&pk);
    pw_comfort_config cc;
    pw_comfort_config_init(&cc);
    pw_ride_bins_config rb;
    pw_ride_bins_config_init(&rb);
    pw_campbell_config cb;
    pw_campbell_config_init(&cb);
    pw_order_config oc, oc_valid;
    pw_order_config_init(&oc);
    oc_valid = oc;
    oc_valid.wheel_diameter_m = 0.7385;
    table_case cases[7] = {
        {"welch", NULL, 0, &w, sizeof w, check_welch, NULL},
        {"sperling", NULL, 0, &sp, sizeof sp, check_sperling, NULL},
        {"peak search", NULL, 0, &pk, sizeof pk, check_peaks, NULL},
        {"comfort", NULL, 0, &cc, sizeof cc, check_comfort, NULL},
        {"ride bins", NULL, 0, &rb, sizeof rb, check_bins, NULL},
        {"campbell", NULL, 0, &cb, sizeof cb, check_campbell, NULL},
        {"order spectrum", NULL, 0, &oc, sizeof oc, check_order, &oc_valid},
    };
    cases[0].rows = pw_welch_settings(&cases[0].n);
    cases[1].rows = pw_sperling_settings(&cases[1].n);
    cases[2].rows = pw_peak_search_settings(&cases[2].n);
    cases[3].rows = pw_comfort_settings(&cases[3].n);
    cases[4].rows = pw_ride_bins_settings(&cases[4].n);
    cases[5].rows = pw_campbell_settings(&cases[5].n);
    cases[6].rows = pw_order_settings(&cases[6].n);
    PW_CHECK(cases[0].n == 6 && cases[1].n == 6 && cases[2].n == 7 && cases[3].n == 3 &&
                 cases[4].n == 4 && cases[5].n == 6 && cases[6].n == 5,
             "row counts");
    for (size_t k = 0; k < 7; k++) {
        test_defaults(&cases[k]);
        test_ranges(ctx, &cases[k]);
    }
    /* Round trips of values that are not the defaults (high-entropy, km/h, auto). */
    pw_psd_config w2 = w;
    w2.nperseg = 3001;
    w2.noverlap = 1234;
    w2.nfft = 4099;
    w2.window = PW_WINDOW_HAMMING;
    w2.detrend = PW_DETREND_LINEAR;
    w2.average = PW_AVERAGE_MEDIAN;
    test_yaml_round_trip(ctx, &cases[0], &w2);
    test_yaml_round_trip(ctx, &cases[0], &w);
    pw_sperling_config sp2 = {2.385, 0.7171, PW_SPERLING_TABLE, PW_SPERLING_LINES, 0.613, 27.77};
    test_yaml_round_trip(ctx, &cases[1], &sp2);
    pw_peak_search_config pk2 = pk;
    pk2.peaks.fmin_hz = 1.0 / 3.0;
    pk2.peaks.fmax_hz = 77.123456789012345;
    pk2.peaks.min_prominence_db = 4.385;
    pk2.prominence_auto = 0;
    pk2.max_peaks = 17;
    pk2.match_tolerance_hz = 0.2385;
    pk2.match_tolerance_rel = 0.0413;
    test_yaml_round_trip(ctx, &cases[2], &pk2);
    test_yaml_round_trip(ctx, &cases[2], &pk);
    pw_comfort_config cc2 = {2.385, 61.7, 91.3};
    test_yaml_round_trip(ctx, &cases[3], &cc2);
    pw_ride_bins_config rb2 = {3.1 / 3.6, 123.4567 / 3.6, 3, 0.0717};
    test_yaml_round_trip(ctx, &cases[4], &rb2);
    test_yaml_round_trip(ctx, &cases[4], &rb);
    pw_campbell_config cb2 = cb;
    cb2.nperseg = 777;
    cb2.noverlap = 123;
    cb2.window = PW_WINDOW_BOXCAR;
    cb2.speed_min_mps = 7.3 / 3.6;
    cb2.speed_max_mps = 93.85 / 3.6;
    cb2.speed_bin_mps = 2.385 / 3.6;
    test_yaml_round_trip(ctx, &cases[5], &cb2);
    test_yaml_round_trip(ctx, &cases[5], &cb);
    pw_order_config oc2 = {0.7385, 131, 7, 12.34 / 3.6, PW_WINDOW_HAMMING};
    test_yaml_round_trip(ctx, &cases[6], &oc2);
    test_yaml_round_trip(ctx, &cases[6], &oc);
    pw_context_clear(ctx);
    PW_CHECK(pw_order_config_check(ctx, &oc) == PW_EINVAL &&
                 strstr(pw_context_message(ctx), "wheel_diameter_m = auto: must be set"),
             "the library needs a wheel diameter: %s", pw_context_message(ctx));
    test_messages(ctx);
    pw_context_destroy(ctx);
    return pw_check_summary("settings");
}
