/*
 * cmd_peaks.c — `polywear peaks`: modal peaks of Welch PSDs (prominence in dB, parabolic
 * refinement, half-power damping), per run and channel, and the cross-run growth table.
 *
 * INPUT is either a PSD table written by `polywear psd` (first column frequency_hz, then one
 * column per channel, `<run>:<channel>` for several runs) or measurements (campaign YAML or
 * plain CSV), whose Welch PSD is computed here with the defaults of `polywear psd`.
 * Definitions in docs/peaks.md.
 */
#include "stages.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define CMD      "peaks"
#define MAX_RUNS 256

enum {
    OPT_GROWTH = CLI_OPT_STAGES_FREE,
};

static void usage(FILE *f)
{
    fprintf(f,
            "Usage: polywear peaks INPUT|PSD.csv [-c CH]... [--fmin HZ] [--fmax HZ]\n"
            "                      [--prominence-db DB] [-o FILE.csv] [--growth FILE.csv]\n\n"
            "Peaks of Welch PSDs: local maxima with prominence in dB (scipy.signal\n"
            "peak_prominences on 10 log10 P), frequency and level refined by a parabola on the\n"
            "dB values, half-power (-3.01 dB) bandwidth and damping ratio zeta = df/(2 f).\n\n"
            "INPUT: a PSD table from `polywear psd` (frequency_hz,<channel>... or\n"
            "<run>:<channel> columns), or measurements (campaign YAML / plain CSV) whose PSD is\n"
            "computed here with the defaults of `polywear psd`. A table's sidecar PSD.csv.yaml,\n"
            "when present, gives the run name and the Welch segment count.\n\n"
            "  --fmin HZ, --fmax HZ    frequency band of the peaks (default 0.5 .. Nyquist)\n"
            "  --prominence-db DB      fixed minimum prominence [dB]; default: max(6 dB, the\n"
            "                          prominence Welch noise reaches, 2 sqrt(2 ln M) sigma_dB\n"
            "                          over the M bins searched, sigma_dB from the segment\n"
            "                          count); recorded per spectrum in FILE.yaml\n"
            "  --max-peaks N           keep the N most prominent per run and channel (default 40)\n"
            "  -o, --output FILE       peak table (default stdout '-'): run,channel,\n"
            "                          frequency_hz,psd,prominence_db,damping_ratio,level_db,\n"
            "                          bandwidth_hz,f_low_hz,f_high_hz,half_power_sides\n"
            "  --growth FILE           cross-run growth table (several runs; runs ordered by\n"
            "                          months since re-profiling): channel,track,frequency_hz,\n"
            "                          run,months_since_reprofiling,peak_frequency_hz,psd,\n"
            "                          level_db,prominence_db,damping_ratio,growth_db\n"
            "  --match-tolerance-hz HZ  peaks of two runs match within max(HZ, REL*f)\n"
            "                          (default 2 frequency bins)\n"
            "  --match-tolerance-rel REL  (default 0.03)\n"
            "Welch options (measured INPUT): --nperseg N (default: smallest power of two with\n"
            "  fs/N <= %.2g Hz), --noverlap N, --nfft N, --window hann|hamming|boxcar,\n"
            "  --detrend constant|linear|none, --average mean|median\n\n%s",
            CLI_DEFAULT_RESOLUTION_HZ, CLI_INPUT_HELP);
}

/* 1 when the file's header starts with frequency_hz (a PSD table). */
static int is_psd_table(const char *path)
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

/* What the sidecar `<PSD.csv>.yaml` of a `polywear psd` table says (docs/peaks.md, "PSD
 * tables"): run names, Welch settings and segments per run, channel units. */
#define SIDE_MAX_RUNS 256
typedef struct {
    int found;         /* 1 when a sidecar was read and matches the table */
    char path[4096];   /* the sidecar's path */
    int plain_columns; /* column_naming "<channel>": one run, named in runs[0] */
    pw_psd_config cfg; /* window, nperseg, noverlap, nfft, average */
    double fs_hz;      /* [Hz] */
    char run[SIDE_MAX_RUNS][128];
    size_t segments[SIDE_MAX_RUNS];
    size_t n_runs;
    char ch_name[CLI_MAX_CHANNELS][128], ch_unit[CLI_MAX_CHANNELS][32];
    size_t n_ch;
} psd_sidecar;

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
static int read_psd_sidecar(pw_context *ctx, const char *table_path, double df_table,
                            psd_sidecar *sc)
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

static const char *sidecar_unit(const psd_sidecar *sc, const char *channel)
{
    for (size_t i = 0; i < sc->n_ch; i++) {
        if (strcmp(sc->ch_name[i], channel) == 0) {
            return sc->ch_unit[i];
        }
    }
    return NULL;
}

static size_t sidecar_segments(const psd_sidecar *sc, const char *run)
{
    for (size_t i = 0; i < sc->n_runs; i++) {
        if (strcmp(sc->run[i], run) == 0) {
            return sc->segments[i];
        }
    }
    return 0;
}

static int load_psd_table(pw_context *ctx, const cli_input *in, cli_spectra *s, pw_table **table,
                          double **freq, psd_sidecar *side)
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
    read_psd_sidecar(ctx, in->path, s->nbins > 1 ? f[1] - f[0] : 0, side);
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

/* Welch PSD of every selected channel of every selected run, runs ordered by months. */
static int compute_psds(pw_context *ctx, const cli_input *in, cli_psd_stage *ps, cli_spectra *s,
                        pw_campaign **campaign_out)
{
    pw_campaign *campaign = NULL;
    if (cli_open_campaign(ctx, in, &campaign) != PW_OK) {
        return cli_report(ctx);
    }
    *campaign_out = campaign;
    size_t runs[MAX_RUNS], n_runs = 0, channels[CLI_MAX_CHANNELS], n_ch = 0;
    if (cli_select_runs(ctx, in, campaign, runs, MAX_RUNS, &n_runs) != PW_OK ||
        cli_select_channels(ctx, in, campaign, channels, CLI_MAX_CHANNELS, &n_ch) != PW_OK) {
        return cli_report(ctx);
    }
    cli_order_runs_by_months(campaign, runs, n_runs);
    ps->n_slots = n_runs ? n_runs : 1;
    ps->n_ch = n_ch;
    cli_stage *stages[] = {&ps->base};
    int rc = cli_stream_runs(ctx, campaign, runs, n_runs, channels, n_ch, stages, 1,
                             "peaks: reading runs", NULL);
    s->freq = ps->freq;
    s->nbins = ps->nbins;
    for (size_t r = 0; r < n_runs && rc == 0; r++) {
        const pw_run_info *ri = pw_campaign_run(campaign, runs[r]);
        for (size_t c = 0; c < n_ch && rc == 0; c++) {
            rc = cli_spectra_add(s, ri->name, pw_campaign_channel(campaign, channels[c])->name,
                                 ri->months_since_reprofiling, r, cli_psd_stage_pxx(ps, r, c));
            if (rc == 0) {
                s->sp[s->n - 1].segments = ps->segments[r];
                s->sp[s->n - 1].unit = pw_campaign_channel(campaign, channels[c])->unit;
            }
        }
    }
    if (rc == 0) {
        s->welch = ps->welch->cfg;
        s->welch_known = 1;
    }
    return rc;
}

int cmd_peaks(int argc, char **argv)
{
    static const struct option longopts[] = {CLI_INPUT_LONG_OPTIONS,
                                             CLI_WELCH_LONG_OPTIONS,
                                             {"output", required_argument, NULL, 'o'},
                                             CLI_PEAKS_LONG_OPTIONS,
                                             {"growth", required_argument, NULL, OPT_GROWTH},
                                             {NULL, 0, NULL, 0}};
    cli_input in;
    memset(&in, 0, sizeof in);
    cli_peaks_opts po;
    cli_peaks_opts_init(&po);
    cli_welch welch;
    cli_welch_init(&welch);
    const char *out_path = "-", *growth_path = NULL;
    int c, rc = 0;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":c:o:h", longopts, NULL)) != -1) {
        rc = CLI_EX_USAGE; /* cli_common_option sets its own code */
        int used = cli_common_option(&in, CMD, c, optarg, argv, usage, &rc);
        if (used == 0) {
            used = cli_welch_option(&welch, CMD, c, optarg);
        }
        if (used == 0) {
            used = cli_peaks_option(&po, CMD, c, optarg);
        }
        if (used < 0) {
            return rc;
        }
        if (used == 1) {
            continue;
        }
        if (c == 'o') {
            out_path = optarg;
        } else if (c == OPT_GROWTH) {
            growth_path = optarg;
        }
    }
    if ((rc = cli_one_operand(CMD, argc, argv, &in.path)) != 0 ||
        (rc = cli_peaks_check(&po, CMD)) != 0 || (rc = cli_welch_check(&welch, CMD)) != 0) {
        return rc;
    }
    {
        const char *outs[] = {out_path, growth_path};
        if ((rc = cli_check_outputs(CMD, NULL, in.path, outs, 2)) != 0) {
            return rc;
        }
    }
    FILE *probe = fopen(in.path, "r");
    if (!probe) {
        fprintf(stderr, "polywear: %s: error: cannot open input: %s\n", in.path, strerror(errno));
        return CLI_EX_NOINPUT;
    }
    fclose(probe);
    pw_context *ctx = cli_context_create();
    if (!ctx) {
        return CLI_EX_SOFTWARE;
    }
    /* Every output of the command commits together, or none does (docs/outputs.md). */
    if ((rc = cli_outputs_begin(ctx)) != 0) {
        pw_context_destroy(ctx);
        return rc;
    }
    cli_spectra s;
    memset(&s, 0, sizeof s);
    cli_psd_stage ps;
    cli_psd_stage_init(&ps, CMD, "runs compared by peaks", &welch, 1, 0);
    pw_table *table = NULL;
    double *table_freq = NULL;
    pw_campaign *campaign = NULL;
    psd_sidecar *side = calloc(1, sizeof *side);
    if (!side) {
        pw_context_destroy(ctx);
        return CLI_EX_SOFTWARE;
    }
    int is_table = is_psd_table(in.path);
    if (is_table) {
        if (welch.given) {
            cli_warn("%s is a PSD table: the Welch options are ignored", in.path);
        }
        rc = load_psd_table(ctx, &in, &s, &table, &table_freq, side);
    } else {
        rc = compute_psds(ctx, &in, &ps, &s, &campaign);
    }
    if (!rc && campaign) {
        /* The run CSVs are inputs too (known once the campaign is open; nothing written yet). */
        const char *outs[] = {out_path, growth_path};
        rc = cli_check_outputs(CMD, campaign, in.path, outs, 2);
    }
    size_t n_runs = 0;
    for (size_t i = 0; i < s.n; i++) {
        n_runs = s.sp[i].run_order + 1 > n_runs ? s.sp[i].run_order + 1 : n_runs;
    }
    if (!rc) {
        rc = cli_spectra_find_peaks(ctx, &s, 0, &po, in.path);
    }
    double df = s.nbins > 1 ? s.freq[1] - s.freq[0] : 0;
    if (isnan(po.tol_hz)) {
        po.tol_hz = 2.0 * df;
    }
    if (!rc) {
        rc = cli_peaks_write(ctx, out_path, &s, 0, s.n);
    }
    if (!rc && growth_path) {
        if (n_runs < 2) {
            cli_warn("--growth needs at least two runs; %zu selected: growth table not written",
                     n_runs);
        } else {
            rc = cli_peaks_growth(ctx, growth_path, &s, po.tol_hz, po.tol_rel, NULL);
        }
    }
    if (!rc) {
        cli_sidecar *sc = cli_sidecar_open(ctx, out_path, CMD, argc, argv);
        if (sc) {
            FILE *f = cli_sidecar_file(sc);
            const pw_psd_config *wcfg = &welch.cfg;
            fprintf(f, "input: \"%s\"\n", in.path);
            fprintf(f, "input_kind: %s\n", is_table ? "psd_table" : "measurements");
            if (is_table) {
                fprintf(f, "psd_sidecar: %s%s%s\n", side->found ? "\"" : "",
                        side->found ? side->path : "null", side->found ? "\"" : "");
            }
            if (is_table && side->found) {
                fprintf(f,
                        "welch: {fs_hz: %.17g, nperseg: %zu, noverlap: %zu, nfft: %zu, window: "
                        "%s, average: %s, source: psd_sidecar}\n",
                        side->fs_hz, side->cfg.nperseg, side->cfg.noverlap, side->cfg.nfft,
                        pw_window_name(side->cfg.window), pw_average_name(side->cfg.average));
            }
            if (!is_table) {
                fprintf(f,
                        "welch: {fs_hz: %.17g, nperseg: %zu, nperseg_source: %s, noverlap: "
                        "%zu, nfft: %zu, window: %s, detrend: %s, average: %s}\n",
                        ps.fs, wcfg->nperseg, welch.nperseg_auto ? "automatic" : "option",
                        wcfg->noverlap, wcfg->nfft, pw_window_name(wcfg->window),
                        pw_detrend_name(wcfg->detrend), pw_average_name(wcfg->average));
            }
            cli_peaks_settings(f, &po, df, s.nbins ? s.freq[s.nbins - 1] : 0);
            cli_peaks_thresholds(f, &s);
            fprintf(f, "runs_order: [");
            for (size_t ro = 0; ro < n_runs; ro++) {
                for (size_t i = 0; i < s.n; i++) {
                    if (s.sp[i].run_order == ro) {
                        fprintf(f, "%s\"%s\"", ro ? ", " : "", s.sp[i].run);
                        break;
                    }
                }
            }
            fprintf(f, "]\n");
            fprintf(f, "growth_table: %s%s%s\n", growth_path ? "\"" : "",
                    growth_path ? growth_path : "null", growth_path ? "\"" : "");
            if (n_runs >= 2) {
                rc = cli_peaks_growth(ctx, NULL, &s, po.tol_hz, po.tol_rel, f);
            }
            int rc2 = cli_sidecar_close(ctx, sc);
            rc = rc ? rc : rc2;
        } else if (cli_wants_sidecar(out_path)) {
            rc = CLI_EX_CANTCREAT;
        }
    }
    cli_spectra_free(&s);
    free(side);
    cli_psd_stage_free(&ps);
    free(table_freq);
    pw_table_destroy(table);
    pw_campaign_destroy(campaign);
    rc = cli_outputs_end(ctx, rc);
    pw_context_destroy(ctx);
    return rc;
}
