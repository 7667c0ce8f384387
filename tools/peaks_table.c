/*
 * peaks_table.c — a PSD table as the input of `polywear peaks`: recognising it, reading its
 * columns (`<channel>` or `<run>:<channel>`) and what its sidecar says (run names, Welch
 * settings, segments per run, channel units; docs/peaks.md, "PSD tables").
 */
#include "stages.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* 1 when the file's header starts with frequency_hz (a PSD table). */
int cli_is_psd_table(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        return 0;
    }
    char line[64] = "";
    int yes = 0;
    if (fgets(line, sizeof line, f)) {
        const char *p = line;
        if ((unsigned char)p[0] == 0xEF && (unsigned char)p[1] == 0xBB &&
            (unsigned char)p[2] == 0xBF) {
            p += 3;
        }
        yes = strncmp(p, "frequency_hz", 12) == 0 &&
              (p[12] == ',' || p[12] == ';' || p[12] == '\t' || p[12] == '|');
    }
    fclose(f);
    return yes;
}

static int channel_selected(const cli_input *in, const char *column, const char *channel)
{
    if (in->n_channels == 0) {
        return 1;
    }
    for (size_t i = 0; i < in->n_channels; i++) {
        if (strcmp(in->channels[i], channel) == 0 || strcmp(in->channels[i], column) == 0) {
            return 1;
        }
    }
    return 0;
}

/* "polywear: FILE:LINE:COL: warning: MESSAGE" from the context's last error, then clear it. */
static void warn_located(pw_context *ctx, const char *what)
{
    const char *file = pw_context_data_file(ctx);
    size_t line = pw_context_data_line(ctx), col = pw_context_data_column(ctx);
    if (line > 0) {
        fprintf(stderr, "polywear: %s:%zu:%zu: warning: %s; %s\n", file, line, col ? col : 1,
                pw_context_message(ctx), what);
    } else {
        fprintf(stderr, "polywear: %s: warning: %s; %s\n", file[0] ? file : "?",
                pw_context_message(ctx), what);
    }
    pw_context_clear(ctx);
}

static int yaml_size(pw_context *ctx, const pw_yaml_doc *doc, const pw_yaml_node *node,
                     const char *key, size_t *out)
{
    const pw_yaml_node *v = pw_yaml_get(node, key);
    double d = 0;
    if (!v || pw_yaml_double(ctx, doc, v, key, &d) != PW_OK || d < 0 || d != floor(d)) {
        if (v && pw_context_status(ctx) == PW_OK) {
            pw_yaml_fail(ctx, PW_EDATA, doc, v, key, "'%s' must be a whole number >= 0", key);
        } else if (!v) {
            pw_yaml_fail(ctx, PW_EDATA, doc, node, key, "missing key '%s'", key);
        }
        return -1;
    }
    *out = (size_t)d;
    return 0;
}

static const char *yaml_text(const pw_yaml_node *node, const char *key)
{
    const pw_yaml_node *v = pw_yaml_get(node, key);
    return v ? pw_yaml_scalar(v) : NULL;
}

/* Read the sidecar next to the PSD table when there is one. 0: parsed (or absent); -1: it
 * exists but does not parse or does not describe this table (warning printed, ignored). */
static int read_cli_psd_sidecar(pw_context *ctx, const char *table_path, double df_table,
                                cli_psd_sidecar *sc)
{
    memset(sc, 0, sizeof *sc);
    snprintf(sc->path, sizeof sc->path, "%s.yaml", table_path);
    FILE *probe = fopen(sc->path, "r");
    if (!probe) {
        return 0;
    }
    fclose(probe);
    const char *ignored = "the sidecar is ignored: no run names, Welch segment count unknown";
    pw_yaml_doc *doc = NULL;
    if (pw_yaml_load(ctx, sc->path, &doc) != PW_OK) {
        warn_located(ctx, ignored);
        return -1;
    }
    const pw_yaml_node *root = pw_yaml_root(doc);
    int rc = -1;
    const char *cmd = yaml_text(root, "command");
    const char *naming = yaml_text(root, "column_naming");
    const char *window = yaml_text(root, "window");
    const char *average = yaml_text(root, "average");
    const pw_yaml_node *fsn = pw_yaml_get(root, "fs_hz");
    const pw_yaml_node *runs = pw_yaml_get(root, "runs");
    const pw_yaml_node *chans = pw_yaml_get(root, "channels");
    if (pw_yaml_type(root) != PW_YAML_MAPPING || !cmd || strcmp(cmd, "psd") != 0) {
        pw_yaml_fail(ctx, PW_EDATA, doc, root, "command",
                     "not the settings of a `polywear psd` table (command: psd expected)");
        goto done;
    }
    if (!naming || !window || !average || !fsn || !runs || pw_yaml_type(runs) != PW_YAML_SEQUENCE) {
        pw_yaml_fail(ctx, PW_EDATA, doc, root, NULL,
                     "incomplete: column_naming, window, average, fs_hz and runs are needed");
        goto done;
    }
    if (pw_yaml_double(ctx, doc, fsn, "fs_hz", &sc->fs_hz) != PW_OK ||
        yaml_size(ctx, doc, root, "nperseg", &sc->cfg.nperseg) != 0 ||
        yaml_size(ctx, doc, root, "noverlap", &sc->cfg.noverlap) != 0 ||
        yaml_size(ctx, doc, root, "nfft", &sc->cfg.nfft) != 0) {
        goto done;
    }
    static const pw_window windows[] = {PW_WINDOW_HANN, PW_WINDOW_HAMMING, PW_WINDOW_BOXCAR};
    int wok = 0;
    for (size_t i = 0; i < sizeof windows / sizeof windows[0]; i++) {
        if (strcmp(window, pw_window_name(windows[i])) == 0) {
            sc->cfg.window = windows[i];
            wok = 1;
        }
    }
    int aok = strcmp(average, "mean") == 0 || strcmp(average, "median") == 0;
    sc->cfg.average = strcmp(average, "median") == 0 ? PW_AVERAGE_MEDIAN : PW_AVERAGE_MEAN;
    if (!wok || !aok || sc->cfg.nperseg < 2 || sc->cfg.noverlap >= sc->cfg.nperseg ||
        sc->cfg.nfft < sc->cfg.nperseg || !(sc->fs_hz > 0)) {
        pw_yaml_fail(ctx, PW_EDATA, doc, root, NULL,
                     "Welch settings not understood (window '%s', average '%s', nperseg %zu, "
                     "noverlap %zu, nfft %zu)",
                     window, average, sc->cfg.nperseg, sc->cfg.noverlap, sc->cfg.nfft);
        goto done;
    }
    /* A sidecar left from another table (stale): its resolution must be the table's. */
    double df = sc->fs_hz / (double)sc->cfg.nfft;
    if (!(fabs(df - df_table) <= 1e-6 * df)) {
        pw_yaml_fail(ctx, PW_EDATA, doc, fsn, "fs_hz",
                     "describes a resolution fs/nfft = %.10g Hz, the table has %.10g Hz (stale "
                     "sidecar?)",
                     df, df_table);
        goto done;
    }
    sc->plain_columns = strcmp(naming, "<channel>") == 0;
    sc->n_runs = 0;
    for (size_t i = 0; i < pw_yaml_size(runs) && sc->n_runs < SIDE_MAX_RUNS; i++) {
        const pw_yaml_node *r = pw_yaml_item(runs, i);
        const char *name = yaml_text(r, "name");
        if (!name) {
            pw_yaml_fail(ctx, PW_EDATA, doc, r, "name", "run without a name");
            goto done;
        }
        if (yaml_size(ctx, doc, r, "segments", &sc->segments[sc->n_runs]) != 0) {
            goto done;
        }
        snprintf(sc->run[sc->n_runs++], sizeof sc->run[0], "%s", name);
    }
    if (sc->plain_columns && sc->n_runs != 1) {
        pw_yaml_fail(ctx, PW_EDATA, doc, runs, "runs",
                     "column_naming \"<channel>\" with %zu runs (one expected)", sc->n_runs);
        goto done;
    }
    for (size_t i = 0; chans && i < pw_yaml_size(chans) && sc->n_ch < CLI_MAX_CHANNELS; i++) {
        const pw_yaml_node *c = pw_yaml_item(chans, i);
        const char *name = yaml_text(c, "name"), *unit = yaml_text(c, "unit");
        if (name && unit) {
            snprintf(sc->ch_name[sc->n_ch], sizeof sc->ch_name[0], "%s", name);
            snprintf(sc->ch_unit[sc->n_ch], sizeof sc->ch_unit[0], "%s", unit);
            sc->n_ch++;
        }
    }
    sc->found = 1;
    rc = 0;
done:
    if (rc != 0) {
        warn_located(ctx, ignored);
    }
    pw_yaml_destroy(doc);
    return rc;
}

static const char *sidecar_unit(const cli_psd_sidecar *sc, const char *channel)
{
    for (size_t i = 0; i < sc->n_ch; i++) {
        if (strcmp(sc->ch_name[i], channel) == 0) {
            return sc->ch_unit[i];
        }
    }
    return NULL;
}

static size_t sidecar_segments(const cli_psd_sidecar *sc, const char *run)
{
    for (size_t i = 0; i < sc->n_runs; i++) {
        if (strcmp(sc->run[i], run) == 0) {
            return sc->segments[i];
        }
    }
    return 0;
}

int cli_load_psd_table(pw_context *ctx, const cli_input *in, cli_spectra *s, pw_table **table,
                       double **freq, cli_psd_sidecar *side)
{
    if (pw_table_load(ctx, in->path, table) != PW_OK) {
        return cli_report(ctx);
    }
    size_t nc = pw_table_columns(*table);
    s->nbins = pw_table_rows(*table);
    const double *f = pw_table_column(ctx, *table, "frequency_hz");
    if (!f) {
        return cli_report(ctx);
    }
    *freq = malloc(s->nbins * sizeof **freq);
    if (!*freq) {
        return CLI_EX_SOFTWARE;
    }
    memcpy(*freq, f, s->nbins * sizeof *f);
    s->freq = *freq;
    read_cli_psd_sidecar(ctx, in->path, s->nbins > 1 ? f[1] - f[0] : 0, side);
    if (side->found) {
        s->welch = side->cfg;
        s->welch_known = 1;
    }
    /* Runs keep the order of their first column (months unknown in a PSD table). */
    char seen[256][128];
    size_t n_seen = 0;
    for (size_t j = 0; j < nc; j++) {
        const char *name = pw_table_column_name(*table, j);
        if (strcmp(name, "frequency_hz") == 0) {
            continue;
        }
        char run[128] = "", channel[128];
        const char *colon = strchr(name, ':');
        if (colon) {
            snprintf(run, sizeof run, "%.*s", (int)(colon - name), name);
            snprintf(channel, sizeof channel, "%s", colon + 1);
        } else {
            snprintf(channel, sizeof channel, "%s", name);
            if (side->found && side->plain_columns) {
                /* `psd --run NAME` writes plain <channel> columns; the run is in the sidecar. */
                snprintf(run, sizeof run, "%s", side->run[0]);
            }
        }
        if (!channel_selected(in, name, channel) || (in->run && strcmp(in->run, run) != 0)) {
            continue;
        }
        size_t order = 0;
        while (order < n_seen && strcmp(seen[order], run) != 0) {
            order++;
        }
        if (order == n_seen && n_seen < 256) {
            snprintf(seen[n_seen++], sizeof seen[0], "%s", run);
        }
        if (cli_spectra_add(s, run, channel, NAN, order, pw_table_column(ctx, *table, name)) != 0) {
            return CLI_EX_SOFTWARE;
        }
        if (side->found) {
            s->sp[s->n - 1].segments = sidecar_segments(side, run);
            s->sp[s->n - 1].unit = sidecar_unit(side, channel);
        }
    }
    if (s->n == 0) {
        fprintf(stderr, "polywear: %s:1:1: error: no PSD column selected\n", in->path);
        return CLI_EX_DATAERR;
    }
    return 0;
}
