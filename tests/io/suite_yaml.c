/*
 * suite_yaml.c — the YAML read through the io module's document tree: the campaign loader's
 * messages and locations for duplicate keys, syntax errors, empty files, aliases and merge
 * keys; the PSD settings sidecar (pw_psd_settings_load): values, stale resolution, missing
 * keys, all located.
 */
#include "io_test.h"
#include "pw_check.h"

#include <math.h>

static const char *const base = "time:\n  column: time_s\nchannels:\n  - name: z\n"
                                "    column: acc\n    unit: g\nruns:\n  - name: r1\n"
                                "    file: yc-data.csv\n";

static void check(pw_context *ctx, const char *name, const char *text, pw_status code, size_t line,
                  size_t col, const char *msg)
{
    char buf[2048];
    snprintf(buf, sizeof buf, "%s", text);
    const char *p = io_write(name, buf);
    pw_campaign *c = NULL;
    pw_status st = pw_campaign_load(ctx, p, &c);
    PW_CHECK(st == code, "%s: status %d, want %d (%s)", name, (int)st, (int)code,
             pw_context_message(ctx));
    if (code != PW_OK) {
        PW_CHECK(!c && pw_context_data_line(ctx) == line && pw_context_data_column(ctx) == col,
                 "%s: at %zu:%zu, want %zu:%zu", name, pw_context_data_line(ctx),
                 pw_context_data_column(ctx), line, col);
        PW_CHECK(strstr(pw_context_message(ctx), msg) != NULL, "%s: '%s'", name,
                 pw_context_message(ctx));
    }
    pw_campaign_destroy(c);
}

static void test_campaign_yaml(void)
{
    io_write("yc-data.csv", "time_s,acc\n0,1\n0.002,2\n");
    pw_context *ctx = pw_context_create();
    char t[2048];
    check(ctx, "yc-ok.yaml", base, PW_OK, 0, 0, "");
    snprintf(t, sizeof t, "campaign: a\ncampaign: b\n%s", base);
    check(ctx, "yc-dup.yaml", t, PW_ECONFIG, 2, 1,
          "duplicate key 'campaign' in the campaign (first at line 1)");
    check(ctx, "yc-dup2.yaml", "time:\n  column: time_s\n  column: t\n", PW_ECONFIG, 3, 3,
          "duplicate key 'column' in time (first at line 2)");
    check(ctx, "yc-empty.yaml", "# nothing\n\n", PW_ECONFIG, 1, 1, "empty campaign file");
    check(ctx, "yc-braces.yaml", "{}\n", PW_ECONFIG, 1, 1, "missing required key 'time'");
    check(ctx, "yc-list.yaml", "- a\n- b\n", PW_ECONFIG, 1, 1,
          "the campaign must be a mapping of keys to values");
    check(ctx, "yc-syntax.yaml", "time: [\n", PW_ECONFIG, 2, 1,
          "YAML syntax error: did not find expected node content (while parsing a flow node at "
          "line 2)");
    check(ctx, "yc-alias.yaml", "time: *nope\n", PW_ECONFIG, 1, 7, "unknown anchor '*nope'");
    /* Merge keys and aliases are honoured, and merged keys are checked like local ones. */
    snprintf(t, sizeof t,
             "time:\n  <<: {column: time_s}\nchannels:\n  - &ch {name: z, column: acc, unit: g}\n"
             "runs:\n  - name: r1\n    file: yc-data.csv\n");
    check(ctx, "yc-merge.yaml", t, PW_OK, 0, 0, "");
    check(ctx, "yc-merge-bad.yaml", "time:\n  <<: {colum: time_s}\n", PW_ECONFIG, 2, 8,
          "unknown key 'colum' in time (did you mean 'column'?)");
    pw_context_destroy(ctx);
}

static const char *const sidecar =
    "# Settings that produced psd.csv\ncommand: psd\nfs_hz: 500.00000000000006\nnperseg: 1024\n"
    "noverlap: 512\nnfft: 1024\nwindow: hann\naverage: median\ncolumn_naming: \"<channel>\"\n"
    "channels:\n  - {name: \"bogie_z\", unit: \"m/s^2\"}\n  - {name: \"motor_z\", unit: g}\n"
    "  - {name: nounit}\nruns:\n  - name: \"m06\"\n    segments: 86\n";

static void test_psd_settings(void)
{
    pw_context *ctx = pw_context_create();
    const char *p = io_write("ps.yaml", sidecar);
    pw_psd_settings *ps = NULL;
    PW_CHECK(pw_psd_settings_load(ctx, p, 500.00000000000006 / 1024, &ps) == PW_OK, "%s",
             pw_context_message(ctx));
    if (ps) {
        const pw_psd_settings_info *in = pw_psd_settings_get(ps);
        PW_CHECK(in->fs_hz == 500.00000000000006 && in->nperseg == 1024 && in->noverlap == 512 &&
                     in->nfft == 1024,
                 "numbers");
        PW_CHECK(strcmp(in->window, "hann") == 0 && strcmp(in->average, "median") == 0 &&
                     in->plain_columns,
                 "words");
        PW_CHECK(in->n_runs == 1 && strcmp(in->runs[0], "m06") == 0 && in->segments[0] == 86,
                 "runs");
        PW_CHECK(in->n_channels == 2 && strcmp(in->channels[1], "motor_z") == 0 &&
                     strcmp(in->units[1], "g") == 0,
                 "channels with a unit: %zu", in->n_channels);
    }
    pw_psd_settings_destroy(ps);
    pw_psd_settings_destroy(NULL);
    ps = NULL;
    PW_CHECK(pw_psd_settings_load(ctx, p, NAN, &ps) == PW_OK, "resolution not checked");
    pw_psd_settings_destroy(ps);
    ps = NULL;
    PW_CHECK(pw_psd_settings_load(ctx, p, 0.25, &ps) == PW_EDATA && !ps &&
                 pw_context_data_line(ctx) == 3 && pw_context_data_column(ctx) == 8 &&
                 strstr(pw_context_message(ctx), "stale sidecar") != NULL,
             "stale: %zu:%zu %s", pw_context_data_line(ctx), pw_context_data_column(ctx),
             pw_context_message(ctx));
    char t[2048];
    snprintf(t, sizeof t, "%s", sidecar);
    char *k = strstr(t, "segments: 86");
    memcpy(k, "segments: 8.5", 13);
    k[13] = '\n';
    k[14] = '\0';
    p = io_write("ps-seg.yaml", t);
    PW_CHECK(pw_psd_settings_load(ctx, p, NAN, &ps) == PW_EDATA &&
                 pw_context_data_line(ctx) == 16 && pw_context_data_column(ctx) == 15 &&
                 strstr(pw_context_message(ctx), "'segments' must be a whole number") != NULL,
             "segments 8.5: %zu:%zu %s", pw_context_data_line(ctx), pw_context_data_column(ctx),
             pw_context_message(ctx));
    p = io_write("ps-cmd.yaml", "command: ride\n");
    PW_CHECK(pw_psd_settings_load(ctx, p, NAN, &ps) == PW_EDATA &&
                 strstr(pw_context_message(ctx), "command: psd expected") != NULL,
             "not psd: %s", pw_context_message(ctx));
    p = io_write("ps-welch.yaml", "command: psd\nfs_hz: 500\nnperseg: 256\nnoverlap: 256\n"
                                  "nfft: 256\nwindow: hann\naverage: mean\ncolumn_naming: x\n"
                                  "runs: []\n");
    PW_CHECK(pw_psd_settings_load(ctx, p, NAN, &ps) == PW_EDATA &&
                 strstr(pw_context_message(ctx), "Welch settings not understood") != NULL,
             "noverlap = nperseg: %s", pw_context_message(ctx));
    pw_context_destroy(ctx);
}

int suite_yaml(void)
{
    test_campaign_yaml();
    test_psd_settings();
    return pw_check_summary("io/yaml");
}
