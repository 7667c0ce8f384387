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

/* Read the sidecar next to the PSD table when there is one (pw_psd_settings_load). 0: parsed
 * (or absent); -1: it exists but does not parse or does not describe this table (warning
 * printed, ignored). */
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
    pw_psd_settings *ps = NULL;
    if (pw_psd_settings_load(ctx, sc->path, df_table, &ps) != PW_OK) {
        warn_located(ctx, "the sidecar is ignored: no run names, Welch segment count unknown");
        return -1;
    }
    const pw_psd_settings_info *in = pw_psd_settings_get(ps);
    static const pw_window windows[] = {PW_WINDOW_HANN, PW_WINDOW_HAMMING, PW_WINDOW_BOXCAR};
    for (size_t i = 0; i < sizeof windows / sizeof windows[0]; i++) {
        if (strcmp(in->window, pw_window_name(windows[i])) == 0) {
            sc->cfg.window = windows[i];
        }
    }
    sc->cfg.average = strcmp(in->average, "median") == 0 ? PW_AVERAGE_MEDIAN : PW_AVERAGE_MEAN;
    sc->cfg.nperseg = in->nperseg;
    sc->cfg.noverlap = in->noverlap;
    sc->cfg.nfft = in->nfft;
    sc->fs_hz = in->fs_hz;
    sc->plain_columns = in->plain_columns;
    for (size_t i = 0; i < in->n_runs && sc->n_runs < SIDE_MAX_RUNS; i++) {
        sc->segments[sc->n_runs] = in->segments[i];
        snprintf(sc->run[sc->n_runs++], sizeof sc->run[0], "%s", in->runs[i]);
    }
    for (size_t i = 0; i < in->n_channels && sc->n_ch < CLI_MAX_CHANNELS; i++) {
        snprintf(sc->ch_name[sc->n_ch], sizeof sc->ch_name[0], "%s", in->channels[i]);
        snprintf(sc->ch_unit[sc->n_ch], sizeof sc->ch_unit[0], "%s", in->units[i]);
        sc->n_ch++;
    }
    sc->found = 1;
    pw_psd_settings_destroy(ps);
    return 0;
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
