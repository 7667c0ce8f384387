/*
 * suite_psd_table.c — the PSD table of `polywear psd` read back with pw_psd_table_load: a
 * table written by pw_psd_table_write gives the doubles its text prints, `<run>:<channel>`
 * columns are split, plain columns take the sidecar's run, segment counts and units come from
 * the sidecar, a stale or broken sidecar is a warning (no settings), bad files are located
 * errors, and every allocation failure is PW_ENOMEM with nothing leaked.
 */
#include "io_test.h"
#include "pw_check.h"

#include <math.h>

/* Messages sent to the handler (the last warning kept). */
typedef struct {
    int warnings, others;
    char last[1024];
} msg_log;

static void on_message(void *user, pw_message_level level, const char *text)
{
    msg_log *log = user;
    if (level == PW_MSG_WARNING) {
        log->warnings++;
        snprintf(log->last, sizeof log->last, "%s", text);
    } else {
        log->others++;
    }
}

static int starts_with(const char *s, const char *prefix)
{
    return strncmp(s, prefix, strlen(prefix)) == 0;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

/* Remove a sidecar left by an earlier run of the suite. */
static void no_sidecar(const char *table)
{
    char p[1400];
    snprintf(p, sizeof p, "%s.yaml", table);
    remove(p);
}

/* A sidecar as `polywear psd` writes it (the keys pw_psd_settings_load reads, and more). */
static const char *write_sidecar(const char *table, const char *naming, size_t nfft,
                                 const char *runs_block)
{
    char name[256], text[2048];
    snprintf(name, sizeof name, "%s.yaml", table);
    snprintf(text, sizeof text,
             "# Settings that produced %s\n"
             "tool: polywear\n"
             "command: psd\n"
             "psd_unit: \"(m/s^2)^2/Hz\"\n"
             "fs_hz: 400\n"
             "nperseg: 256\n"
             "noverlap: 128\n"
             "nfft: %zu\n"
             "window: hamming\n"
             "detrend: constant\n"
             "average: median\n"
             "column_naming: \"%s\"\n"
             "channels:\n"
             "  - {name: \"axle_z\", column: \"acc_axle_z\", unit: \"g\", to_si: 9.80665}\n"
             "  - {name: \"bogie_y\", column: \"acc_bogie_y\", unit: \"m/s^2\", to_si: 1}\n"
             "runs:\n%s",
             table, nfft, naming, runs_block);
    return io_write(name, text);
}

/* Two runs (r1, r2) x two channels (axle_z, bogie_y) of a campaign; the CSVs exist so that
 * the campaign loads, their data are not read. */
static pw_campaign *two_run_campaign(pw_context *ctx)
{
    io_write("pt-r1.csv", "time_s,acc_axle_z,acc_bogie_y\n0,0,0\n");
    io_write("pt-r2.csv", "time_s,acc_axle_z,acc_bogie_y\n0,0,0\n");
    const char *yaml = io_write("pt-campaign.yaml", "time:\n"
                                                    "  column: time_s\n"
                                                    "channels:\n"
                                                    "  - name: axle_z\n"
                                                    "    column: acc_axle_z\n"
                                                    "    unit: g\n"
                                                    "  - name: bogie_y\n"
                                                    "    column: acc_bogie_y\n"
                                                    "    unit: m/s^2\n"
                                                    "runs:\n"
                                                    "  - name: r1\n"
                                                    "    file: pt-r1.csv\n"
                                                    "  - name: r2\n"
                                                    "    file: pt-r2.csv\n");
    pw_campaign *c = NULL;
    if (pw_campaign_load(ctx, yaml, &c) != PW_OK) {
        pw_test_report(ctx, "two_run_campaign");
        return NULL;
    }
    return c;
}

#define NBINS 33

/* Frequencies k fs/nfft (fs 400 Hz, nfft 256) and high-entropy PSD values. */
static void fill_spectra(double *freq, double *pxx, size_t n_spectra)
{
    for (size_t k = 0; k < NBINS; k++) {
        freq[k] = (double)k * 400.0 / 256.0;
    }
    for (size_t s = 0; s < n_spectra; s++) {
        for (size_t k = 0; k < NBINS; k++) {
            double x = 2.385 * (double)(s + 1) + 0.7713 * (double)k;
            pxx[s * NBINS + k] = 1.1e-3 * (1.25 + sin(x)) * exp(-0.0371 * (double)k) / 3.0;
        }
    }
}

/* Write the table of runs[0..n_runs) x both channels to `name` with pw_psd_table_write. */
static const char *write_table(pw_context *ctx, const pw_campaign *c, const char *name,
                               size_t n_runs, const double *freq, const double *pxx)
{
    const char *p = io_path(name);
    FILE *f = fopen(p, "wb");
    size_t runs[2] = {0, 1}, chans[2] = {0, 1};
    if (!f || pw_psd_table_write(ctx, f, c, runs, n_runs, chans, 2, freq, pxx, NBINS) != PW_OK) {
        fprintf(stderr, "cannot write %s\n", p);
        exit(2);
    }
    fclose(f);
    no_sidecar(p);
    return p;
}

/* The numbers of data row `row` (0-based) of a CSV as its text prints them. */
static size_t printed_row(const char *path, size_t row, double *out, size_t max)
{
    FILE *f = fopen(path, "rb");
    char line[8192];
    size_t n = 0;
    if (!f) {
        return 0;
    }
    for (size_t i = 0; i <= row + 1 && fgets(line, sizeof line, f); i++) {
        if (i == row + 1) {
            char *s = line;
            while (n < max && *s && *s != '\n') {
                char *end;
                out[n++] = strtod(s, &end);
                s = *end == ',' ? end + 1 : end;
            }
        }
    }
    fclose(f);
    return n;
}

static void test_round_trip(void)
{
    pw_context *ctx = pw_context_create();
    pw_campaign *c = two_run_campaign(ctx);
    double freq[NBINS], pxx[4 * NBINS];
    fill_spectra(freq, pxx, 4);
    const char *p = write_table(ctx, c, "pt-two.csv", 2, freq, pxx);
    PW_CHECK(pw_psd_table_detect(p) == 1, "a written table is recognised");
    pw_psd_table *t = NULL;
    PW_CHECK(pw_psd_table_load(ctx, p, NULL, &t) == PW_OK, "load: %s", pw_context_message(ctx));
    if (t) {
        PW_CHECK(pw_psd_table_bins(t) == NBINS, "bins %zu", pw_psd_table_bins(t));
        PW_CHECK(pw_psd_table_count(t) == 4, "4 spectra, got %zu", pw_psd_table_count(t));
        PW_CHECK(pw_psd_table_run_count(t) == 2, "2 runs");
        PW_CHECK(strcmp(pw_psd_table_run(t, 0), "r1") == 0 &&
                     strcmp(pw_psd_table_run(t, 1), "r2") == 0 && !pw_psd_table_run(t, 2),
                 "run names in column order");
        PW_CHECK(!pw_psd_table_settings(t) && !pw_psd_table_sidecar_path(t), "no sidecar");
        PW_CHECK(strcmp(pw_psd_table_path(t), p) == 0, "path");
        PW_CHECK(!pw_psd_table_spectrum(t, 4), "spectrum beyond the count is NULL");
        static const char *cols[] = {"r1:axle_z", "r1:bogie_y", "r2:axle_z", "r2:bogie_y"};
        int exact = 1;
        for (size_t i = 0; i < 4 && pw_psd_table_spectrum(t, i); i++) {
            const pw_psd_spectrum_info *sp = pw_psd_table_spectrum(t, i);
            PW_CHECK(strcmp(sp->column, cols[i]) == 0, "column %zu '%s'", i, sp->column);
            PW_CHECK(strcmp(sp->run, i < 2 ? "r1" : "r2") == 0 && sp->run_index == i / 2,
                     "spectrum %zu: run '%s' index %zu", i, sp->run, sp->run_index);
            PW_CHECK(strcmp(sp->channel, i % 2 ? "bogie_y" : "axle_z") == 0, "channel '%s'",
                     sp->channel);
            PW_CHECK(!sp->unit && sp->segments == 0, "no unit, no segment count");
            for (size_t k = 0; k < NBINS; k++) {
                exact &= sp->values[k] == pxx[i * NBINS + k];
            }
        }
        const double *f = pw_psd_table_frequencies(t);
        for (size_t k = 0; k < NBINS; k++) {
            exact &= f[k] == freq[k];
        }
        PW_CHECK(exact, "the written doubles come back bit for bit (%%.17g)");
        /* And what the text prints, cell by cell (rows 0, 7 and the last). */
        size_t rows[] = {0, 7, NBINS - 1};
        for (size_t r = 0; r < 3; r++) {
            double cells[5];
            size_t n = printed_row(p, rows[r], cells, 5);
            PW_CHECK(n == 5, "row %zu has 5 cells, got %zu", rows[r], n);
            int same = f[rows[r]] == cells[0];
            for (size_t i = 0; i < 4 && n == 5; i++) {
                same &= pw_psd_table_spectrum(t, i)->values[rows[r]] == cells[i + 1];
            }
            PW_CHECK(same, "row %zu: the loaded values are the printed numbers", rows[r]);
        }
    }
    pw_psd_table_destroy(t);
    pw_psd_table_destroy(NULL);
    pw_campaign_destroy(c);
    pw_context_destroy(ctx);
}

/* A one-run table has plain <channel> columns; the sidecar names its run. */
static void test_plain_columns_sidecar(void)
{
    pw_context *ctx = pw_context_create();
    msg_log log;
    memset(&log, 0, sizeof log);
    pw_context_set_message_handler(ctx, on_message, &log);
    pw_campaign *c = two_run_campaign(ctx);
    double freq[NBINS], pxx[2 * NBINS];
    fill_spectra(freq, pxx, 2);
    const char *p = write_table(ctx, c, "pt-plain.csv", 1, freq, pxx);
    const char *side = write_sidecar("pt-plain.csv", "<channel>", 256,
                                     "  - name: \"m06\"\n    segments: 41\n    samples: 5376\n");
    pw_psd_table *t = NULL;
    PW_CHECK(pw_psd_table_load(ctx, p, NULL, &t) == PW_OK, "load: %s", pw_context_message(ctx));
    PW_CHECK(log.warnings == 0 && log.others == 0, "no message (%s)", log.last);
    if (t) {
        PW_CHECK(pw_psd_table_count(t) == 2 && pw_psd_table_run_count(t) == 1, "2 spectra, 1 run");
        const pw_psd_spectrum_info *a = pw_psd_table_spectrum(t, 0);
        const pw_psd_spectrum_info *b = pw_psd_table_spectrum(t, 1);
        PW_CHECK(strcmp(a->column, "axle_z") == 0 && strcmp(a->channel, "axle_z") == 0,
                 "plain column");
        PW_CHECK(strcmp(a->run, "m06") == 0 && strcmp(b->run, "m06") == 0,
                 "plain columns take the sidecar's run, got '%s'", a->run);
        PW_CHECK(a->segments == 41 && b->segments == 41, "segments from the sidecar: %zu",
                 a->segments);
        PW_CHECK(a->unit && strcmp(a->unit, "g") == 0 && b->unit && strcmp(b->unit, "m/s^2") == 0,
                 "measured units from the sidecar");
        const pw_psd_settings_info *s = pw_psd_table_settings(t);
        PW_CHECK(s != NULL, "settings known");
        if (s) {
            PW_CHECK_TOL(s->fs_hz, 400.0, 0, 0, "fs_hz");
            PW_CHECK(s->nperseg == 256 && s->noverlap == 128 && s->nfft == 256, "Welch sizes");
            PW_CHECK(strcmp(s->window, "hamming") == 0 && strcmp(s->average, "median") == 0,
                     "window and average");
            PW_CHECK(s->plain_columns == 1 && s->n_runs == 1, "plain naming, one run");
        }
        PW_CHECK(pw_psd_table_sidecar_path(t) && strcmp(pw_psd_table_sidecar_path(t), side) == 0,
                 "sidecar path");
    }
    pw_psd_table_destroy(t);

    /* use_sidecar 0: the same table as without a sidecar. */
    pw_psd_table_config cfg;
    pw_psd_table_config_init(&cfg);
    cfg.use_sidecar = 0;
    PW_CHECK(pw_psd_table_load(ctx, p, &cfg, &t) == PW_OK, "load without the sidecar");
    if (t) {
        const pw_psd_spectrum_info *a = pw_psd_table_spectrum(t, 0);
        PW_CHECK(!pw_psd_table_settings(t) && a->run[0] == '\0' && a->segments == 0 && !a->unit,
                 "use_sidecar 0: no run name, segments or unit");
    }
    pw_psd_table_destroy(t);
    pw_campaign_destroy(c);
    pw_context_destroy(ctx);
}

/* Several runs with a sidecar: segments per run, units per channel; selection. */
static void test_runs_sidecar_selection(void)
{
    pw_context *ctx = pw_context_create();
    pw_campaign *c = two_run_campaign(ctx);
    double freq[NBINS], pxx[4 * NBINS];
    fill_spectra(freq, pxx, 4);
    const char *p = write_table(ctx, c, "pt-sel.csv", 2, freq, pxx);
    write_sidecar("pt-sel.csv", "<run>:<channel>", 256,
                  "  - {name: \"r1\", segments: 17}\n  - {name: \"r2\", segments: 29}\n");
    pw_psd_table *t = NULL;
    PW_CHECK(pw_psd_table_load(ctx, p, NULL, &t) == PW_OK, "load: %s", pw_context_message(ctx));
    if (t) {
        static const size_t seg[] = {17, 17, 29, 29};
        static const char *unit[] = {"g", "m/s^2", "g", "m/s^2"};
        for (size_t i = 0; i < 4; i++) {
            const pw_psd_spectrum_info *sp = pw_psd_table_spectrum(t, i);
            PW_CHECK(sp->segments == seg[i], "spectrum %zu: %zu segments", i, sp->segments);
            PW_CHECK(sp->unit && strcmp(sp->unit, unit[i]) == 0, "spectrum %zu: unit", i);
        }
        PW_CHECK(pw_psd_table_settings(t) && !pw_psd_table_settings(t)->plain_columns,
                 "<run>:<channel> naming");
    }
    pw_psd_table_destroy(t);

    /* --run r2: only its spectra, run index from 0 again. */
    pw_psd_table_config cfg;
    pw_psd_table_config_init(&cfg);
    cfg.run = "r2";
    PW_CHECK(pw_psd_table_load(ctx, p, &cfg, &t) == PW_OK, "select run r2");
    if (t) {
        PW_CHECK(pw_psd_table_count(t) == 2 && pw_psd_table_run_count(t) == 1, "2 spectra of r2");
        PW_CHECK(strcmp(pw_psd_table_spectrum(t, 0)->run, "r2") == 0 &&
                     pw_psd_table_spectrum(t, 0)->run_index == 0,
                 "r2 is run index 0");
        int same = 1;
        for (size_t k = 0; k < NBINS; k++) {
            same &= pw_psd_table_spectrum(t, 1)->values[k] == pxx[3 * NBINS + k];
        }
        PW_CHECK(same, "r2:bogie_y values");
    }
    pw_psd_table_destroy(t);

    /* -c bogie_y -c r1:axle_z: by channel name and by column name. */
    const char *chans[] = {"bogie_y", "r1:axle_z"};
    pw_psd_table_config_init(&cfg);
    cfg.channels = chans;
    cfg.n_channels = 2;
    PW_CHECK(pw_psd_table_load(ctx, p, &cfg, &t) == PW_OK, "select channels");
    if (t) {
        PW_CHECK(pw_psd_table_count(t) == 3, "3 spectra, got %zu", pw_psd_table_count(t));
        PW_CHECK(strcmp(pw_psd_table_spectrum(t, 0)->column, "r1:axle_z") == 0 &&
                     strcmp(pw_psd_table_spectrum(t, 1)->column, "r1:bogie_y") == 0 &&
                     strcmp(pw_psd_table_spectrum(t, 2)->column, "r2:bogie_y") == 0,
                 "table order kept");
    }
    pw_psd_table_destroy(t);

    /* Nothing left: a located error. */
    pw_psd_table_config_init(&cfg);
    cfg.run = "r3";
    PW_CHECK(pw_psd_table_load(ctx, p, &cfg, &t) == PW_EDATA && !t, "no column selected");
    PW_CHECK(strcmp(pw_context_message(ctx), "no PSD column selected") == 0 &&
                 pw_context_data_line(ctx) == 1 && pw_context_data_column(ctx) == 1 &&
                 strcmp(pw_context_data_file(ctx), p) == 0,
             "at FILE:1:1: '%s' %zu:%zu", pw_context_message(ctx), pw_context_data_line(ctx),
             pw_context_data_column(ctx));
    pw_campaign_destroy(c);
    pw_context_destroy(ctx);
}

/* A stale sidecar (another nfft) and a broken one: warning with the location, no settings. */
static void test_ignored_sidecar(void)
{
    pw_context *ctx = pw_context_create();
    msg_log log;
    memset(&log, 0, sizeof log);
    pw_context_set_message_handler(ctx, on_message, &log);
    pw_campaign *c = two_run_campaign(ctx);
    double freq[NBINS], pxx[2 * NBINS];
    fill_spectra(freq, pxx, 2);
    const char *p = write_table(ctx, c, "pt-stale.csv", 1, freq, pxx);
    const char *side =
        write_sidecar("pt-stale.csv", "<channel>", 512, "  - {name: \"m06\", segments: 41}\n");
    pw_psd_table *t = NULL;
    PW_CHECK(pw_psd_table_load(ctx, p, NULL, &t) == PW_OK, "a stale sidecar is not fatal");
    PW_CHECK(pw_context_status(ctx) == PW_OK, "context clear after the warning");
    PW_CHECK(log.warnings == 1, "one warning, got %d", log.warnings);
    char want[1400];
    /* fs_hz is on line 5 of the sidecar, its value at column 8. */
    snprintf(want, sizeof want,
             "%s:5:8: describes a resolution fs/nfft = 0.78125 Hz, the table "
             "has 1.5625 Hz (stale sidecar?); ",
             side);
    PW_CHECK(starts_with(log.last, want), "warning located at fs_hz: '%s'", log.last);
    PW_CHECK(
        ends_with(log.last, "; the sidecar is ignored: no run names, Welch segment count unknown"),
        "warning says the sidecar is ignored: '%s'", log.last);
    if (t) {
        const pw_psd_spectrum_info *a = pw_psd_table_spectrum(t, 0);
        PW_CHECK(!pw_psd_table_settings(t) && !pw_psd_table_sidecar_path(t), "no settings");
        PW_CHECK(a->run[0] == '\0' && a->segments == 0 && !a->unit, "no run name from it");
    }
    pw_psd_table_destroy(t);

    /* A YAML syntax error. */
    io_write("pt-stale.csv.yaml", "command: psd\nruns: [1, 2\n");
    memset(&log, 0, sizeof log);
    PW_CHECK(pw_psd_table_load(ctx, p, NULL, &t) == PW_OK, "a broken sidecar is not fatal");
    snprintf(want, sizeof want, "%s:3:1: YAML: ", side);
    PW_CHECK(log.warnings == 1 && starts_with(log.last, want), "syntax warning: '%s'", log.last);
    PW_CHECK(t && !pw_psd_table_settings(t), "no settings");
    pw_psd_table_destroy(t);
    no_sidecar(p);
    pw_campaign_destroy(c);
    pw_context_destroy(ctx);
}

static void test_errors(void)
{
    pw_context *ctx = pw_context_create();
    pw_psd_table *t = NULL;
    const char *p = io_write("pt-nofreq.csv", "# a table\ntime_s,acc\n0,1\n1,2\n");
    no_sidecar(p);
    PW_CHECK(pw_psd_table_load(ctx, p, NULL, &t) == PW_EDATA && !t, "no frequency_hz column");
    PW_CHECK(starts_with(pw_context_message(ctx),
                         "not a PSD table: the header has no frequency_hz column (2 columns, "
                         "first 'time_s')") &&
                 pw_context_data_line(ctx) == 2 && pw_context_data_column(ctx) == 1 &&
                 strcmp(pw_context_data_field(ctx), "frequency_hz") == 0,
             "at the header: '%s' %zu:%zu", pw_context_message(ctx), pw_context_data_line(ctx),
             pw_context_data_column(ctx));

    p = io_write("pt-nonnum.csv", "frequency_hz,r1:a,r1:b\n0,1e-3,2e-3\n0.5,1.5e-3,2.5e-3x\n");
    no_sidecar(p);
    PW_CHECK(pw_psd_table_load(ctx, p, NULL, &t) == PW_EDATA && !t, "non-numeric cell");
    PW_CHECK(strcmp(pw_context_message(ctx), "non-numeric value '2.5e-3x' in column r1:b") == 0 &&
                 pw_context_data_line(ctx) == 3 && pw_context_data_column(ctx) == 12 &&
                 strcmp(pw_context_data_field(ctx), "r1:b") == 0,
             "at 3:12: '%s' %zu:%zu", pw_context_message(ctx), pw_context_data_line(ctx),
             pw_context_data_column(ctx));

    p = io_write("pt-short.csv", "frequency_hz,a\n0,1\n0.5\n");
    no_sidecar(p);
    PW_CHECK(pw_psd_table_load(ctx, p, NULL, &t) == PW_EDATA && pw_context_data_line(ctx) == 3,
             "short row at line 3: '%s'", pw_context_message(ctx));

    p = io_write("pt-only-freq.csv", "frequency_hz\n0\n0.5\n");
    no_sidecar(p);
    PW_CHECK(pw_psd_table_load(ctx, p, NULL, &t) == PW_EDATA &&
                 strcmp(pw_context_message(ctx), "no PSD column selected") == 0,
             "frequency_hz alone: '%s'", pw_context_message(ctx));

    PW_CHECK(pw_psd_table_load(ctx, io_path("pt-none.csv"), NULL, &t) == PW_ENOENT && !t,
             "missing file");
    pw_context_destroy(ctx);
}

static void test_detect(void)
{
    PW_CHECK(pw_psd_table_detect(io_write("pt-d1.csv", "frequency_hz,a\n0,1\n")) == 1, ",");
    PW_CHECK(pw_psd_table_detect(io_write("pt-d2.csv", "\xEF\xBB\xBF"
                                                       "frequency_hz;a\n0;1\n")) == 1,
             "BOM and ;");
    PW_CHECK(pw_psd_table_detect(io_write("pt-d3.csv", "frequency_hz\ta\n")) == 1, "TAB");
    PW_CHECK(pw_psd_table_detect(io_write("pt-d4.csv", "frequency_hz|a\n")) == 1, "|");
    PW_CHECK(pw_psd_table_detect(io_write("pt-d5.csv", "frequency_hzz,a\n")) == 0, "other name");
    PW_CHECK(pw_psd_table_detect(io_write("pt-d6.csv", "time_s,frequency_hz\n")) == 0, "not first");
    PW_CHECK(pw_psd_table_detect(io_write("pt-d7.csv", "frequency_hz\n0\n")) == 0,
             "frequency_hz alone");
    PW_CHECK(pw_psd_table_detect(io_path("pt-d-none.csv")) == 0, "missing file");
}

/* Every allocation of a load fails in turn: PW_ENOMEM, no table, nothing leaked; with a
 * matching sidecar and with a stale one (the warning path). */
static void test_alloc(void)
{
    pw_context *setup = pw_context_create();
    pw_campaign *c = two_run_campaign(setup);
    double freq[NBINS], pxx[4 * NBINS];
    fill_spectra(freq, pxx, 4);
    const char *good = write_table(setup, c, "pt-alloc.csv", 2, freq, pxx);
    write_sidecar("pt-alloc.csv", "<run>:<channel>", 256,
                  "  - {name: \"r1\", segments: 17}\n  - {name: \"r2\", segments: 29}\n");
    const char *stale = write_table(setup, c, "pt-alloc-stale.csv", 2, freq, pxx);
    write_sidecar("pt-alloc-stale.csv", "<run>:<channel>", 1024,
                  "  - {name: \"r1\", segments: 17}\n  - {name: \"r2\", segments: 29}\n");
    const char *paths[2] = {good, stale};
    for (int which = 0; which < 2; which++) {
        int ok = 0, clean = 1;
        long tried = 0;
        for (long k = 0; k < 2000 && !ok; k++) {
            pw_context *ctx = pw_context_create();
            pw_test_alloc cnt;
            pw_test_alloc_use(ctx, &cnt, k, 0);
            pw_psd_table *t = NULL;
            pw_status st = pw_psd_table_load(ctx, paths[which], NULL, &t);
            ok = st == PW_OK && cnt.failures == 0 && pw_psd_table_count(t) == 4 &&
                 (pw_psd_table_settings(t) != NULL) == (which == 0);
            clean &= st == PW_OK || (st == PW_ENOMEM && !t);
            pw_psd_table_destroy(t);
            clean &= cnt.live == 0;
            pw_context_destroy(ctx);
            tried = k;
        }
        PW_CHECK(ok && clean && tried > 10,
                 "%s sidecar: allocation failure at every k (%ld) is PW_ENOMEM, nothing leaked",
                 which ? "stale" : "matching", tried);
    }
    pw_campaign_destroy(c);
    pw_context_destroy(setup);
}

int suite_psd_table(void)
{
    test_round_trip();
    test_plain_columns_sidecar();
    test_runs_sidecar_selection();
    test_ignored_sidecar();
    test_errors();
    test_detect();
    test_alloc();
    return pw_check_summary("io/psd_table");
}
