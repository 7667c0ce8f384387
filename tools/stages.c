/*
 * stages.c — one pass over a run (reader -> chunks -> consumers), the Welch PSD and Sperling
 * consumers, and the tables, plots and settings of psd, ride and peaks (see stages.h). The
 * commands psd, ride, peaks, resonance and analyze are thin layers over these.
 */
#define _POSIX_C_SOURCE 200809L
#include "stages.h"

#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* ---- The per-run loop ---------------------------------------------------------------------- */

/* Parsing the CSV is most of the work (docs/benchmarks.md: csv_parse and pw_parse_cell about
 * half of all cycles); the stages are the rest. The reader therefore runs in its own thread,
 * one chunk ahead of the stages, through two buffers handed over in order: the stages see the
 * same chunks in the same order as without the thread, so the results are bit for bit the
 * same (DESIGN.md §2, determinism). The reader thread has its own context, so that the two
 * threads never record errors into one. */
typedef struct {
    double *acc, *spd, *tim;
    size_t nf;
} chunk_buf;

typedef struct {
    pw_run_reader *reader;
    chunk_buf buf[2];
    int full[2]; /* buf[i] holds a chunk the stages have not taken yet */
    int done;    /* the reader reached the end of the data */
    int failed;  /* a read failed: the error is in the reader's context */
    int stop;    /* the stages failed: the reader must stop */
    pthread_mutex_t mu;
    pthread_cond_t cv;
} chunk_pipe;

static void *reader_thread(void *arg)
{
    chunk_pipe *p = arg;
    for (size_t i = 0;; i ^= 1) {
        pthread_mutex_lock(&p->mu);
        while (p->full[i] && !p->stop) {
            pthread_cond_wait(&p->cv, &p->mu);
        }
        int stop = p->stop;
        pthread_mutex_unlock(&p->mu);
        if (stop) {
            break;
        }
        chunk_buf *b = &p->buf[i];
        size_t nf = 0;
        pw_status st = pw_run_reader_read(p->reader, CLI_READ_FRAMES, b->acc, b->spd, b->tim, &nf);
        pthread_mutex_lock(&p->mu);
        if (st != PW_OK) {
            p->failed = 1;
        } else if (nf == 0) {
            p->done = 1;
        } else {
            b->nf = nf;
            p->full[i] = 1;
        }
        int end = p->failed || p->done;
        pthread_cond_broadcast(&p->cv);
        pthread_mutex_unlock(&p->mu);
        if (end) {
            break;
        }
    }
    return NULL;
}

int cli_stream_run(pw_context *ctx, cli_run *run, cli_stage *const *stages, size_t n_stages)
{
    pw_context *rctx = cli_context_create();
    if (!rctx) {
        return CLI_EX_SOFTWARE;
    }
    pw_run_reader_config rcfg;
    pw_run_reader_config_init(&rcfg);
    chunk_pipe p;
    memset(&p, 0, sizeof p);
    if (pw_run_reader_open(rctx, run->campaign, run->run, run->channels, run->n_ch, &rcfg,
                           &p.reader) != PW_OK) {
        int code = cli_report(rctx);
        pw_context_destroy(rctx);
        return code;
    }
    size_t n_ch = run->n_ch;
    int planar = 0;
    for (size_t k = 0; k < n_stages; k++) {
        planar |= stages[k]->planar;
    }
    int rc = 0, started = 0;
    int oom = 0;
    for (int i = 0; i < 2; i++) {
        p.buf[i].acc = malloc(CLI_READ_FRAMES * n_ch * sizeof(double));
        p.buf[i].spd = malloc(CLI_READ_FRAMES * sizeof(double));
        p.buf[i].tim = malloc(CLI_READ_FRAMES * sizeof(double));
        oom |= !p.buf[i].acc || !p.buf[i].spd || !p.buf[i].tim;
    }
    double *planes = planar ? malloc(CLI_READ_FRAMES * n_ch * sizeof *planes) : NULL;
    double **col = planar ? malloc(n_ch * sizeof *col) : NULL;
    if (oom || (planar && (!planes || !col))) {
        fprintf(stderr, "polywear: error: out of memory\n");
        rc = CLI_EX_SOFTWARE;
        goto done;
    }
    for (size_t c = 0; planar && c < n_ch; c++) {
        col[c] = planes + c * CLI_READ_FRAMES;
    }
    run->fs = pw_run_reader_fs(p.reader);
    run->samples = 0;
    memset(&run->report, 0, sizeof run->report);
    for (size_t k = 0; k < n_stages && rc == 0; k++) {
        rc = stages[k]->begin ? stages[k]->begin(stages[k], ctx, run) : 0;
    }
    if (rc != 0) {
        goto done;
    }
    pthread_mutex_init(&p.mu, NULL);
    pthread_cond_init(&p.cv, NULL);
    pthread_t thread;
    if (pthread_create(&thread, NULL, reader_thread, &p) != 0) {
        fprintf(stderr, "polywear: error: cannot start the reader thread\n");
        rc = CLI_EX_SOFTWARE;
        goto cleanup_sync;
    }
    started = 1;
    for (size_t i = 0; rc == 0; i ^= 1) {
        pthread_mutex_lock(&p.mu);
        while (!p.full[i] && !p.done && !p.failed) {
            pthread_cond_wait(&p.cv, &p.mu);
        }
        int have = p.full[i], failed = p.failed;
        pthread_mutex_unlock(&p.mu);
        if (!have) {
            if (failed) {
                pthread_join(thread, NULL);
                started = 0;
                rc = cli_report(rctx);
            }
            break;
        }
        const chunk_buf *b = &p.buf[i];
        size_t nf = b->nf;
        run->samples += nf;
        if (planar) {
            /* De-interleave once per chunk for all stages (the reader delivers frames). */
            for (size_t f = 0; f < nf; f++) {
                const double *frame = b->acc + f * n_ch;
                for (size_t c = 0; c < n_ch; c++) {
                    col[c][f] = frame[c];
                }
            }
        }
        cli_chunk chunk = {b->acc, (const double *const *)col, b->spd, b->tim, nf, n_ch};
        for (size_t k = 0; k < n_stages && rc == 0; k++) {
            rc = stages[k]->push(stages[k], ctx, &chunk);
        }
        pthread_mutex_lock(&p.mu);
        p.full[i] = 0;
        pthread_cond_broadcast(&p.cv);
        pthread_mutex_unlock(&p.mu);
    }
    if (started) {
        pthread_mutex_lock(&p.mu);
        p.stop = 1;
        pthread_cond_broadcast(&p.cv);
        pthread_mutex_unlock(&p.mu);
        pthread_join(thread, NULL);
    }
    if (rc == 0) {
        run->report = *pw_run_reader_report(p.reader);
    }
    for (size_t k = 0; k < n_stages && rc == 0; k++) {
        rc = stages[k]->end ? stages[k]->end(stages[k], ctx, run) : 0;
    }
cleanup_sync:
    pthread_cond_destroy(&p.cv);
    pthread_mutex_destroy(&p.mu);
done:
    pw_run_reader_destroy(p.reader);
    for (int i = 0; i < 2; i++) {
        free(p.buf[i].acc);
        free(p.buf[i].spd);
        free(p.buf[i].tim);
    }
    free(planes);
    free(col);
    pw_context_destroy(rctx);
    return rc;
}

int cli_stream_runs(pw_context *ctx, const pw_campaign *campaign, const size_t *runs, size_t n_runs,
                    const size_t *channels, size_t n_ch, cli_stage *const *stages, size_t n_stages,
                    const char *label, cli_run *info)
{
    for (size_t r = 0; r < n_runs; r++) {
        if (n_runs > 1) {
            cli_progress(label, (double)r, (double)n_runs);
        }
        cli_run run;
        memset(&run, 0, sizeof run);
        run.campaign = campaign;
        run.run = runs[r];
        run.slot = r;
        run.channels = channels;
        run.n_ch = n_ch;
        int rc = cli_stream_run(ctx, &run, stages, n_stages);
        if (info) {
            info[r] = run;
        }
        if (rc != 0) {
            cli_progress_end();
            return rc;
        }
    }
    if (n_runs > 1) {
        cli_progress(label, (double)n_runs, (double)n_runs);
        cli_progress_end();
    }
    return 0;
}

/* ---- Welch PSD stage ----------------------------------------------------------------------- */

static int psd_begin(cli_stage *base, pw_context *ctx, const cli_run *run)
{
    cli_psd_stage *s = (cli_psd_stage *)base;
    double fs = run->fs;
    if (!s->psds) {
        /* First run: settle the configuration from its sample rate. */
        cli_welch_settle(s->welch, fs);
        const pw_psd_config *cfg = &s->welch->cfg;
        s->fs = fs;
        s->psds = calloc(s->n_ch, sizeof *s->psds);
        if (!s->psds) {
            return CLI_EX_SOFTWARE;
        }
        for (size_t c = 0; c < s->n_ch; c++) {
            if (pw_psd_create(ctx, cfg, fs, &s->psds[c]) != PW_OK) {
                return cli_report(ctx);
            }
        }
        s->nbins = pw_psd_bins(s->psds[0]);
        s->pxx = calloc(s->n_slots * s->n_ch * s->nbins, sizeof *s->pxx);
        s->freq = calloc(s->nbins, sizeof *s->freq);
        s->segments = calloc(s->n_slots, sizeof *s->segments);
        if (!s->pxx || !s->freq || !s->segments) {
            return CLI_EX_SOFTWARE;
        }
        if (cli_verbosity >= 2) {
            fprintf(stderr,
                    "polywear: %s: fs %.10g Hz, nperseg %zu%s, noverlap %zu, nfft %zu, "
                    "df %.6g Hz, window %s, detrend %s, average %s\n",
                    s->cmd, fs, cfg->nperseg, s->welch->nperseg_auto ? " (automatic)" : "",
                    cfg->noverlap, cfg->nfft, fs / (double)cfg->nfft, pw_window_name(cfg->window),
                    pw_detrend_name(cfg->detrend), pw_average_name(cfg->average));
        }
        return 0;
    }
    if (fabs(fs - s->fs) > CLI_FS_SHARE_TOLERANCE * s->fs) {
        fprintf(stderr,
                "polywear: %s: error: run '%s' is sampled at %.10g Hz, the first run at %.10g "
                "Hz (more than %.2g %% apart); %s must share the sample rate (use --run "
                "NAME)\n",
                pw_campaign_path(run->campaign), pw_campaign_run(run->campaign, run->run)->name, fs,
                s->fs, 100 * CLI_FS_SHARE_TOLERANCE, s->purpose);
        return CLI_EX_DATAERR;
    }
    if (fs != s->fs) {
        /* Real recorders estimate fs per run from their clock (0.008 % apart on the ETR103
         * IMU): the bins differ by less than the tolerance of a frequency reading. */
        cli_note("run %s is sampled at %.10g Hz, the first run at %.10g Hz: its PSD is given "
                 "on the first run's frequency axis (%.2g %% apart; fs per run in the sidecar)",
                 pw_campaign_run(run->campaign, run->run)->name, fs, s->fs,
                 100 * fabs(fs - s->fs) / s->fs);
    }
    for (size_t c = 0; c < s->n_ch; c++) {
        pw_psd_reset(s->psds[c]);
    }
    return 0;
}

static int psd_push(cli_stage *base, pw_context *ctx, const cli_chunk *chunk)
{
    cli_psd_stage *s = (cli_psd_stage *)base;
    for (size_t c = 0; c < s->n_ch; c++) {
        if (pw_psd_push(s->psds[c], chunk->col[c], chunk->nf) != PW_OK) {
            return cli_report(ctx);
        }
    }
    return 0;
}

static int psd_end(cli_stage *base, pw_context *ctx, const cli_run *run)
{
    cli_psd_stage *s = (cli_psd_stage *)base;
    const pw_run_info *ri = pw_campaign_run(run->campaign, run->run);
    s->segments[run->slot] = pw_psd_segments(s->psds[0]);
    for (size_t c = 0; c < s->n_ch; c++) {
        double *dst = s->pxx + (run->slot * s->n_ch + c) * s->nbins;
        if (pw_psd_result(s->psds[c], s->freq, dst) != PW_OK) {
            /* Name the run: the library does not know it. */
            fprintf(stderr, "polywear: %s: error: run '%s': %s\n", ri->csv_path, ri->name,
                    pw_context_message(ctx));
            if (s->welch->nperseg_auto) {
                fprintf(stderr,
                        "polywear: note: the automatic nperseg (%zu) needs %.3g s of "
                        "data; give a smaller --nperseg\n",
                        s->welch->cfg.nperseg, (double)s->welch->cfg.nperseg / run->fs);
            }
            return CLI_EX_DATAERR;
        }
        for (size_t k = 0; k < s->nbins; k++) {
            if (!isfinite(dst[k])) {
                /* Huge finite samples (1e308) overflow the periodogram: never write inf. */
                fprintf(stderr,
                        "polywear: %s: error: run '%s', channel %s: the PSD is not finite at "
                        "%.6g Hz (samples too large to square; check the data and its unit)\n",
                        ri->csv_path, ri->name,
                        pw_campaign_channel(run->campaign, run->channels[c])->name, s->freq[k]);
                return CLI_EX_DATAERR;
            }
        }
    }
    return 0;
}

int cli_psd_stage_init(cli_psd_stage *s, const char *cmd, const char *purpose, cli_welch *welch,
                       size_t n_slots, size_t n_ch)
{
    memset(s, 0, sizeof *s);
    s->base.begin = psd_begin;
    s->base.push = psd_push;
    s->base.end = psd_end;
    s->base.planar = 1;
    s->cmd = cmd;
    s->purpose = purpose;
    s->welch = welch;
    s->n_slots = n_slots ? n_slots : 1;
    s->n_ch = n_ch;
    return 0;
}

void cli_psd_stage_free(cli_psd_stage *s)
{
    if (s->psds) {
        for (size_t c = 0; c < s->n_ch; c++) {
            pw_psd_destroy(s->psds[c]);
        }
    }
    free(s->psds);
    free(s->freq);
    free(s->pxx);
    free(s->segments);
    memset(s, 0, sizeof *s);
}

const double *cli_psd_stage_pxx(const cli_psd_stage *s, size_t slot, size_t c)
{
    return s->pxx + (slot * s->n_ch + c) * s->nbins;
}

int cli_psd_write_csv(pw_context *ctx, const char *path, const pw_campaign *campaign,
                      const size_t *runs, size_t n_runs, const size_t *channels, size_t n_ch,
                      const double *freq, const double *pxx, size_t nbins)
{
    pw_output *out = NULL;
    if (cli_output_open(ctx, path, &out) != PW_OK) {
        return cli_report(ctx);
    }
    FILE *f = pw_output_file(out);
    fprintf(f, "frequency_hz");
    for (size_t r = 0; r < n_runs; r++) {
        for (size_t c = 0; c < n_ch; c++) {
            const char *chname = pw_campaign_channel(campaign, channels[c])->name;
            if (n_runs > 1) {
                fprintf(f, ",%s:%s", pw_campaign_run(campaign, runs[r])->name, chname);
            } else {
                fprintf(f, ",%s", chname);
            }
        }
    }
    fputc('\n', f);
    for (size_t k = 0; k < nbins; k++) {
        fprintf(f, "%.17g", freq[k]);
        for (size_t col = 0; col < n_runs * n_ch; col++) {
            fprintf(f, ",%.17g", pxx[col * nbins + k]);
        }
        fputc('\n', f);
    }
    if (pw_output_commit(ctx, out) != PW_OK) {
        return cli_report(ctx);
    }
    return 0;
}

/* Plot preflight shared by the figures: a build without PLplot fails with its own code. */
static int plots_available(void)
{
    if (!pw_plot_available()) {
        fprintf(stderr, "polywear: error: --plot: this build has no plotting (PLplot)\n");
        return 0;
    }
    return 1;
}

/* The campaign's name, or for a plain CSV its file name (not "input"). */
static const char *campaign_title(const pw_campaign *campaign)
{
    if (pw_campaign_name(campaign)[0]) {
        return pw_campaign_name(campaign);
    }
    const char *path = pw_campaign_path(campaign);
    const char *slash = path ? strrchr(path, '/') : NULL;
    return slash ? slash + 1 : (path && path[0] ? path : "input");
}

int cli_psd_plot(pw_context *ctx, const char *path, const pw_campaign *campaign, const size_t *runs,
                 size_t n_runs, const size_t *channels, size_t n_ch, const double *freq,
                 const double *pxx, size_t nbins, double fs, const pw_psd_config *cfg)
{
    if (!plots_available()) {
        return 69;
    }
    /* One panel per channel (runs overlaid, to show growth) up to 8; beyond that everything
     * in one panel. */
    size_t n_panels = n_ch <= 8 ? n_ch : 1;
    pw_plot_config pc;
    pw_plot_config_init(&pc);
    pc.n_panels = n_panels;
    pc.height_px = n_panels > 2 ? (int)(300 * n_panels + 150) : 900;
    char title[256];
    snprintf(title, sizeof title, "Welch PSD  (%s, nperseg %zu, df %.3g Hz, %s)",
             campaign_title(campaign), cfg->nperseg, fs / (double)cfg->nfft,
             pw_window_name(cfg->window));
    pc.title = title;
    pw_plot *plot = NULL;
    pw_output *member = NULL;
    int rc = cli_plot_begin(ctx, path, &pc, &plot, &member);
    if (rc != 0) {
        return rc;
    }
    for (size_t p = 0; p < n_panels && rc == 0; p++) {
        pw_plot_panel panel;
        pw_plot_panel_init(&panel);
        panel.title = n_panels > 1 ? pw_campaign_channel(campaign, channels[p])->name : NULL;
        panel.xlabel = "frequency [Hz]";
        panel.ylabel = "PSD [(m/s^2)^2/Hz]";
        panel.yscale = PW_AXIS_LOG;
        panel.xmin = 0;
        panel.xmax = freq[nbins - 1];
        if (pw_plot_set_panel(plot, p, &panel) != PW_OK) {
            rc = cli_report(ctx);
        }
    }
    for (size_t r = 0; r < n_runs && rc == 0; r++) {
        for (size_t c = 0; c < n_ch && rc == 0; c++) {
            char label[160];
            const char *chname = pw_campaign_channel(campaign, channels[c])->name;
            const char *runname = pw_campaign_run(campaign, runs[r])->name;
            if (n_panels > 1) {
                snprintf(label, sizeof label, "%s", runname);
            } else {
                snprintf(label, sizeof label, "%s:%s", runname, chname);
            }
            /* Skip the DC bin: after detrending it is not physical. */
            const double *y = pxx + (r * n_ch + c) * nbins;
            if (pw_plot_line(plot, n_panels > 1 ? c : 0, freq + 1, y + 1, nbins - 1, label, 0) !=
                PW_OK) {
                rc = cli_report(ctx);
            }
        }
    }
    if (rc == 0 && pw_plot_write(plot) != PW_OK) {
        rc = cli_report(ctx);
    }
    pw_plot_destroy(plot);
    return cli_plot_close(ctx, member, rc);
}

void cli_psd_settings(FILE *f, const cli_input *in, const pw_campaign *campaign, const size_t *runs,
                      size_t n_runs, const size_t *channels, size_t n_ch, const cli_welch *welch,
                      double fs, const cli_run *info, const size_t *segments, const char *plot_path)
{
    const pw_psd_config *cfg = &welch->cfg;
    fprintf(f, "input: \"%s\"\n", in->path);
    if (!in->run) {
        fprintf(f, "runs_selected: all\n");
    }
    if (in->time_column) {
        fprintf(f, "time_column: \"%s\"\n", in->time_column);
    }
    if (in->fs_hz > 0) {
        fprintf(f, "fs_option_hz: %.17g\n", in->fs_hz);
    }
    fprintf(f, "definition: \"scipy.signal.welch, scaling=density, one-sided\"\n");
    fprintf(f, "psd_unit: \"(m/s^2)^2/Hz\"\n");
    fprintf(f, "fs_hz: %.17g\n", fs);
    fprintf(f, "nperseg: %zu\n", cfg->nperseg);
    fprintf(f, "nperseg_source: %s\n",
            welch->nperseg_auto ? "\"automatic: smallest power of two with fs/nperseg <= 0.5 Hz\""
                                : "option");
    fprintf(f, "noverlap: %zu\n", cfg->noverlap);
    fprintf(f, "nfft: %zu\n", cfg->nfft);
    fprintf(f, "frequency_resolution_hz: %.17g\n", fs / (double)cfg->nfft);
    fprintf(f, "window: %s\n", pw_window_name(cfg->window));
    fprintf(f, "detrend: %s\n", pw_detrend_name(cfg->detrend));
    fprintf(f, "average: %s\n", pw_average_name(cfg->average));
    fprintf(f, "column_naming: %s\n", n_runs > 1 ? "\"<run>:<channel>\"" : "\"<channel>\"");
    if (plot_path) {
        fprintf(f, "plot: \"%s\"\n", plot_path);
    }
    fprintf(f, "channels:\n");
    for (size_t c = 0; c < n_ch; c++) {
        const pw_channel_info *ch = pw_campaign_channel(campaign, channels[c]);
        fprintf(f,
                "  - {name: \"%s\", column: \"%s\", unit: \"%s\", to_si: %.17g, location: %s, "
                "direction: %s}\n",
                ch->name, ch->column, ch->unit, ch->to_si, pw_location_name(ch->location),
                pw_direction_name(ch->direction));
    }
    fprintf(f, "runs:\n");
    for (size_t r = 0; r < n_runs; r++) {
        const pw_run_info *ri = pw_campaign_run(campaign, runs[r]);
        const pw_ingest_report *rep = &info[r].report;
        size_t samples = info[r].samples, seg = segments[r];
        fprintf(f, "  - name: \"%s\"\n    file: \"%s\"\n", ri->name, ri->csv_path);
        fprintf(f, "    fs_hz: %.17g\n", info[r].fs);
        fprintf(f, "    samples: %zu\n    segments: %zu\n", samples, seg);
        fprintf(f, "    samples_dropped_at_end: %zu\n",
                seg ? samples - (cfg->noverlap + seg * (cfg->nperseg - cfg->noverlap)) : samples);
        fprintf(f, "    rows_read: %zu\n    duplicate_timestamps: %zu\n", rep->rows_read,
                rep->duplicate_timestamps);
        fprintf(f, "    missing_values_filled: %zu\n    gaps_filled: %zu\n", rep->missing_values,
                rep->gaps_filled);
        fprintf(f, "    resampled: %s\n", rep->resampled ? "true" : "false");
    }
}

/* ---- Sperling stage ------------------------------------------------------------------------ */

static pw_status count_window(void *user, const pw_sperling_window *w)
{
    cli_sperling_stage *s = user;
    s->windows++;
    for (size_t j = 0; j < w->n_channels; j++) {
        if (!isfinite(w->wz[j])) {
            /* Overflowing samples: stop rather than write nan next to a finite summary. */
            s->bad_window = w->t_start_s;
            return PW_EDATA;
        }
    }
    return s->on_window(s->user, w);
}

static int sperling_begin(cli_stage *base, pw_context *ctx, const cli_run *run)
{
    cli_sperling_stage *s = (cli_sperling_stage *)base;
    pw_sperling_destroy(s->sp);
    s->sp = NULL;
    s->windows = 0;
    s->run_name = pw_campaign_run(run->campaign, run->run)->name;
    if (s->slot) {
        *s->slot = run->slot;
    }
    if (!s->gather) {
        s->gather = malloc(CLI_READ_FRAMES * s->n * sizeof *s->gather);
        if (!s->gather) {
            return CLI_EX_SOFTWARE;
        }
    }
    if (s->cfg->band_hi_hz > run->fs / 2) {
        return cli_usage_error(s->cmd,
                               "option --band: %g Hz is above the Nyquist frequency %g Hz of run "
                               "%s",
                               s->cfg->band_hi_hz, run->fs / 2, s->run_name);
    }
    s->bad_window = NAN;
    if (pw_sperling_create(ctx, s->cfg, run->fs, s->n, s->dirs, count_window, s, &s->sp) != PW_OK) {
        return cli_report(ctx);
    }
    return 0;
}

static int sperling_push(cli_stage *base, pw_context *ctx, const cli_chunk *chunk)
{
    cli_sperling_stage *s = (cli_sperling_stage *)base;
    const double *acc = chunk->acc;
    if (s->pos || chunk->n_ch != s->n) {
        /* A subset (or another order) of the reader's channels: gather the frames. */
        for (size_t i = 0; i < chunk->nf; i++) {
            const double *frame = chunk->acc + i * chunk->n_ch;
            double *dst = s->gather + i * s->n;
            for (size_t j = 0; j < s->n; j++) {
                dst[j] = frame[s->pos ? s->pos[j] : j];
            }
        }
        acc = s->gather;
    }
    if (pw_sperling_push(s->sp, acc, chunk->speed_mps, chunk->time_s, chunk->nf) != PW_OK) {
        if (!isnan(s->bad_window)) {
            fprintf(stderr,
                    "polywear: %s: error: run %s: the ride index of the window at %.10g s is "
                    "not finite (samples too large; check the data and its unit)\n",
                    s->cmd, s->run_name, s->bad_window);
            return CLI_EX_DATAERR;
        }
        return cli_report(ctx);
    }
    return 0;
}

static int sperling_end(cli_stage *base, pw_context *ctx, const cli_run *run)
{
    (void)ctx;
    cli_sperling_stage *s = (cli_sperling_stage *)base;
    if (s->windows == 0) {
        /* docs/errors.md: a window longer than the record is bad data (65), as for psd. */
        fprintf(stderr,
                "polywear: %s: error: run %s: %.3g s of data, shorter than one %.3g s window: "
                "no ride index (give a shorter --window-s)\n",
                pw_campaign_run(run->campaign, run->run)->csv_path, s->run_name,
                (double)run->samples / run->fs, s->cfg->window_s);
        return CLI_EX_DATAERR;
    }
    return 0;
}

void cli_sperling_stage_init(cli_sperling_stage *s, const char *cmd, const pw_sperling_config *cfg,
                             const pw_ride_direction *dirs, const size_t *pos, size_t n,
                             pw_sperling_fn on_window, void *user)
{
    memset(s, 0, sizeof *s);
    s->base.begin = sperling_begin;
    s->base.push = sperling_push;
    s->base.end = sperling_end;
    s->cfg = cfg;
    s->dirs = dirs;
    s->n = n;
    s->on_window = on_window;
    s->user = user;
    s->cmd = cmd;
    /* The leading channels in reader order need no position table. */
    int identity = 1;
    for (size_t j = 0; pos && j < n; j++) {
        identity &= pos[j] == j;
    }
    s->pos = identity ? NULL : pos;
}

void cli_sperling_stage_free(cli_sperling_stage *s)
{
    pw_sperling_destroy(s->sp);
    free(s->gather);
    s->sp = NULL;
    s->gather = NULL;
}

/* ---- Ride rows, table, figure, settings ---------------------------------------------------- */

pw_status cli_ride_on_window(void *user, const pw_sperling_window *w)
{
    cli_ride_rows *s = user;
    if (s->n == s->cap) {
        size_t cap = s->cap ? 2 * s->cap : 256;
        cli_ride_row *r = realloc(s->rows, cap * sizeof *r);
        if (!r) {
            return PW_ENOMEM;
        }
        s->rows = r;
        s->cap = cap;
    }
    cli_ride_row *r = &s->rows[s->n];
    r->wz = malloc(s->n_ch * sizeof(double));
    if (!r->wz) {
        return PW_ENOMEM;
    }
    r->run = s->run;
    r->t0 = w->t_start_s;
    r->t1 = w->t_end_s;
    r->v = w->speed_mps;
    memcpy(r->wz, w->wz, s->n_ch * sizeof(double));
    s->n++;
    return PW_OK;
}

void cli_ride_rows_free(cli_ride_rows *rows)
{
    for (size_t i = 0; i < rows->n; i++) {
        free(rows->rows[i].wz);
    }
    free(rows->rows);
    rows->rows = NULL;
    rows->n = rows->cap = 0;
}

cli_ride_stat cli_ride_summary(const cli_ride_rows *rows, size_t slot, size_t c)
{
    cli_ride_stat st = {0, 0, 0.0, -1.0};
    double sum = 0;
    for (size_t i = 0; i < rows->n; i++) {
        if (rows->rows[i].run == slot) {
            double w = rows->rows[i].wz[c];
            st.max = w > st.max ? w : st.max;
            sum += w;
            st.below_2_5 += w < 2.5;
            st.n++;
        }
    }
    st.mean = st.n ? sum / (double)st.n : NAN;
    return st;
}

int cli_ride_write_csv(pw_context *ctx, const char *path, const pw_campaign *campaign,
                       const size_t *runs, size_t n_runs, const size_t *channels, size_t n_ch,
                       const cli_ride_rows *s)
{
    pw_output *out = NULL;
    if (cli_output_open(ctx, path, &out) != PW_OK) {
        return cli_report(ctx);
    }
    FILE *f = pw_output_file(out);
    if (n_runs > 1) {
        fprintf(f, "run,");
    }
    fprintf(f, "t_start_s,t_end_s,speed_kmh");
    for (size_t c = 0; c < n_ch; c++) {
        fprintf(f, ",%s_wz", pw_campaign_channel(campaign, channels[c])->name);
    }
    fputc('\n', f);
    for (size_t i = 0; i < s->n; i++) {
        const cli_ride_row *r = &s->rows[i];
        if (n_runs > 1) {
            fprintf(f, "%s,", pw_campaign_run(campaign, runs[r->run])->name);
        }
        fprintf(f, "%.10g,%.10g", r->t0, r->t1);
        cli_csv_num(f, 3.6 * r->v);
        for (size_t c = 0; c < n_ch; c++) {
            cli_csv_num(f, r->wz[c]);
        }
        fputc('\n', f);
    }
    if (pw_output_commit(ctx, out) != PW_OK) {
        return cli_report(ctx);
    }
    return 0;
}

int cli_ride_plot(pw_context *ctx, const char *path, const pw_campaign *campaign,
                  const size_t *runs, size_t n_runs, const size_t *channels, size_t n_ch,
                  const cli_ride_rows *s, const pw_sperling_config *cfg)
{
    if (!plots_available()) {
        return 69;
    }
    size_t n_panels = n_runs * n_ch;
    if (n_panels > 8) {
        cli_warn("--plot: %zu run x channel panels, drawing the first 8 (`polywear analyze` draws "
                 "one figure per run)",
                 n_panels);
        n_panels = 8;
    }
    int has_speed = pw_campaign_has_speed(campaign);
    pw_plot_config pc;
    pw_plot_config_init(&pc);
    pc.n_panels = n_panels;
    pc.height_px = n_panels > 2 ? (int)(320 * n_panels + 150) : 900;
    char title[256];
    snprintf(title, sizeof title,
             "Sperling ride index Wz (%s, %s weighting, %s, %g s windows, %g-%g Hz)",
             campaign_title(campaign), cfg->weighting == PW_SPERLING_TABLE ? "table" : "rational",
             cfg->method == PW_SPERLING_LINES ? "lines" : "rms", cfg->window_s, cfg->band_lo_hz,
             cfg->band_hi_hz);
    pc.title = title;
    pw_plot *plot = NULL;
    pw_output *member = NULL;
    int rc = cli_plot_begin(ctx, path, &pc, &plot, &member);
    if (rc != 0) {
        return rc;
    }
    double *x0 = malloc((s->n + 1) * sizeof *x0), *x1 = malloc((s->n + 1) * sizeof *x1);
    double *y = malloc((s->n + 1) * sizeof *y), *tm = malloc((2 * s->n + 1) * sizeof *tm);
    double *vv = malloc((2 * s->n + 1) * sizeof *vv);
    if (!x0 || !x1 || !y || !tm || !vv) {
        rc = CLI_EX_SOFTWARE;
        goto done;
    }
    for (size_t p = 0; p < n_panels && rc == 0; p++) {
        size_t r = p / n_ch, c = p % n_ch;
        char ptitle[200];
        snprintf(ptitle, sizeof ptitle, "%s%s%s",
                 n_runs > 1 ? pw_campaign_run(campaign, runs[r])->name : "", n_runs > 1 ? ": " : "",
                 pw_campaign_channel(campaign, channels[c])->name);
        pw_plot_panel panel;
        pw_plot_panel_init(&panel);
        panel.title = ptitle;
        panel.xlabel = "time [s]";
        panel.ylabel = "ride index Wz";
        panel.ymin = 0;
        panel.y2label = has_speed ? "speed [km/h]" : NULL;
        size_t n = 0, nv = 0;
        double ymax = 3.2;
        for (size_t i = 0; i < s->n; i++) {
            if (s->rows[i].run != r) {
                continue;
            }
            x0[n] = s->rows[i].t0;
            x1[n] = s->rows[i].t1;
            y[n] = s->rows[i].wz[c];
            if (y[n] > ymax) {
                ymax = y[n];
            }
            n++;
            if (isfinite(s->rows[i].v)) {
                /* Window-mean speed as a step trace over each window. */
                tm[nv] = s->rows[i].t0;
                vv[nv++] = 3.6 * s->rows[i].v;
                tm[nv] = s->rows[i].t1;
                vv[nv++] = 3.6 * s->rows[i].v;
            }
        }
        /* Headroom above the tallest bar and the 3.0 line for the legend (top right), so it
         * never hides the cruise windows, which carry the largest Wz. */
        panel.ymax = 1.45 * ymax;
        if (nv > 0) {
            /* Both ends given: the speed axis starts at standstill. */
            double vmax = 1.0;
            for (size_t i = 0; i < nv; i++) {
                vmax = vv[i] > vmax ? vv[i] : vmax;
            }
            panel.y2min = 0;
            panel.y2max = 1.45 * vmax;
        }
        if (pw_plot_set_panel(plot, p, &panel) != PW_OK) {
            rc = cli_report(ctx);
            break;
        }
        if (n == 0) {
            continue;
        }
        if (pw_plot_bars(plot, p, x0, x1, y, n, "Wz") != PW_OK ||
            pw_plot_hline(plot, p, 2.5, "2.5 excellent") != PW_OK ||
            pw_plot_hline(plot, p, 3.0, "3.0 tolerable") != PW_OK ||
            (nv > 0 && pw_plot_line(plot, p, tm, vv, nv, "speed (window mean)", 1) != PW_OK)) {
            rc = cli_report(ctx);
        }
    }
    if (rc == 0 && pw_plot_write(plot) != PW_OK) {
        rc = cli_report(ctx);
    }
done:
    pw_plot_destroy(plot);
    free(x0);
    free(x1);
    free(y);
    free(tm);
    free(vv);
    return cli_plot_close(ctx, member, rc);
}

void cli_ride_windows(const cli_ride_rows *rows, size_t n_runs, size_t *windows)
{
    for (size_t r = 0; r < n_runs; r++) {
        windows[r] = 0;
    }
    for (size_t i = 0; i < rows->n; i++) {
        if (rows->rows[i].run < n_runs) {
            windows[rows->rows[i].run]++;
        }
    }
}

void cli_ride_settings(FILE *f, const cli_input *in, const pw_campaign *campaign,
                       const size_t *runs, size_t n_runs, const size_t *channels,
                       const pw_ride_direction *dirs, size_t n_ch, const pw_sperling_config *cfg,
                       const cli_run *info, const size_t *windows, const char *plot_path)
{
    fprintf(f, "input: \"%s\"\n", in->path);
    fprintf(f, "definition: \"Sperling Wz per window, docs/ride.md\"\n");
    fprintf(f, "weighting: %s\n", cfg->weighting == PW_SPERLING_TABLE ? "table" : "rational");
    fprintf(f, "method: %s\n", cfg->method == PW_SPERLING_LINES ? "lines" : "rms");
    fprintf(f, "spectrum: \"periodic Hann, window mean removed, one-sided density\"\n");
    fprintf(f, "band_hz: [%.10g, %.10g]\n", cfg->band_lo_hz, cfg->band_hi_hz);
    fprintf(f, "window_s: %.10g\n", cfg->window_s);
    fprintf(f, "step_s: %.10g\n", cfg->step_s == 0 ? cfg->window_s : cfg->step_s);
    fprintf(f, "speed_kmh: \"mean of the window's finite speed samples, nan without speed\"\n");
    fprintf(f, "run_column: %s\n", n_runs > 1 ? "true" : "false");
    if (plot_path) {
        fprintf(f, "plot: \"%s\"\n", plot_path);
    }
    fprintf(f, "channels:\n");
    for (size_t c = 0; c < n_ch; c++) {
        const pw_channel_info *ch = pw_campaign_channel(campaign, channels[c]);
        fprintf(f, "  - {name: \"%s\", column: \"%s\", unit: \"%s\", direction: %s}\n", ch->name,
                ch->column, ch->unit, dirs[c] == PW_RIDE_LATERAL ? "lateral" : "vertical");
    }
    fprintf(f, "runs:\n");
    for (size_t r = 0; r < n_runs; r++) {
        const pw_run_info *ri = pw_campaign_run(campaign, runs[r]);
        fprintf(f,
                "  - {name: \"%s\", file: \"%s\", fs_hz: %.10g, samples: %zu, windows: %zu, "
                "resampled: %s, gaps_filled: %zu, missing_values_filled: %zu}\n",
                ri->name, ri->csv_path, info[r].fs, info[r].samples, windows[r],
                info[r].report.resampled ? "true" : "false", info[r].report.gaps_filled,
                info[r].report.missing_values);
    }
}

void cli_ride_print_summary(const char *cmd, const pw_campaign *campaign, const size_t *runs,
                            size_t n_runs, const size_t *channels, size_t n_ch,
                            const cli_ride_rows *rows)
{
    /* Per run and channel: max and mean Wz and the share of windows meeting the 2.5
     * criterion. */
    for (size_t r = 0; r < n_runs && cli_verbosity >= 1; r++) {
        for (size_t k = 0; k < n_ch; k++) {
            cli_ride_stat st = cli_ride_summary(rows, r, k);
            if (st.n) {
                fprintf(stderr,
                        "polywear: %s: %s %s: %zu windows, Wz mean %.3f, max %.3f (%s), "
                        "%.0f %% below 2.5\n",
                        cmd, pw_campaign_run(campaign, runs[r])->name,
                        pw_campaign_channel(campaign, channels[k])->name, st.n, st.mean, st.max,
                        pw_sperling_class(st.max), 100.0 * (double)st.below_2_5 / (double)st.n);
            }
        }
    }
}

/* ---- Peaks --------------------------------------------------------------------------------- */

int cli_spectra_add(cli_spectra *s, const char *run, const char *channel, double months,
                    size_t run_order, const double *pxx)
{
    if (s->n == s->cap) {
        size_t cap = s->cap ? 2 * s->cap : 16;
        cli_spectrum *p = realloc(s->sp, cap * sizeof *p);
        if (!p) {
            return CLI_EX_SOFTWARE;
        }
        s->sp = p;
        s->cap = cap;
    }
    cli_spectrum *sp = &s->sp[s->n++];
    memset(sp, 0, sizeof *sp);
    snprintf(sp->run, sizeof sp->run, "%s", run);
    snprintf(sp->channel, sizeof sp->channel, "%s", channel);
    sp->months = months;
    sp->run_order = run_order;
    sp->pxx = pxx;
    return 0;
}

void cli_spectra_free(cli_spectra *s)
{
    for (size_t i = 0; i < s->n; i++) {
        free(s->sp[i].peaks);
    }
    free(s->sp);
    memset(s, 0, sizeof *s);
}

int cli_spectra_find_peaks(pw_context *ctx, cli_spectra *s, size_t first, const cli_peaks_opts *o,
                           const char *input)
{
    size_t band = 0;
    for (size_t k = 0; k < s->nbins; k++) {
        band += s->freq[k] >= o->cfg.fmin_hz && s->freq[k] <= o->cfg.fmax_hz;
    }
    int warned = 0;
    for (size_t i = first; i < s->n; i++) {
        cli_spectrum *sp = &s->sp[i];
        pw_peaks_config cfg = o->cfg;
        sp->k_eff = NAN;
        sp->scatter_db = NAN;
        sp->band_bins = band;
        if (s->welch_known && sp->segments > 0) {
            if (pw_welch_equivalent_segments(ctx, &s->welch, sp->segments, &sp->k_eff) != PW_OK) {
                return cli_report(ctx);
            }
            sp->scatter_db = pw_welch_scatter_db(sp->k_eff);
        }
        if (o->prominence_auto) {
            /* Tie the threshold to the estimate's scatter: Welch noise over `band` bins reaches
             * about 2 sqrt(2 ln M) σ_dB of prominence (docs/peaks.md); never below the floor. */
            double noise = pw_peaks_noise_prominence_db(sp->k_eff, band);
            if (!isnan(noise) && noise > cfg.min_prominence_db) {
                cfg.min_prominence_db = noise;
            } else if (isnan(noise) && !warned) {
                cli_note("%s: Welch segment count unknown: prominence threshold %.3g dB, not "
                         "tied to the estimate's scatter (docs/peaks.md)",
                         input, cfg.min_prominence_db);
                warned = 1;
            }
        }
        sp->threshold_db = cfg.min_prominence_db;
        sp->peaks = malloc(o->max_peaks * sizeof *sp->peaks);
        if (!sp->peaks) {
            return CLI_EX_SOFTWARE;
        }
        if (pw_psd_peaks(ctx, &cfg, s->freq, sp->pxx, s->nbins, sp->peaks, o->max_peaks,
                         &sp->n_peaks) != PW_OK) {
            fprintf(stderr, "polywear: %s: error: %s%s%s: %s\n", input, sp->run,
                    sp->run[0] ? ":" : "", sp->channel, pw_context_message(ctx));
            return pw_status_exit_code(pw_context_status(ctx));
        }
    }
    return 0;
}

int cli_peaks_write(pw_context *ctx, const char *path, const cli_spectra *s, size_t first,
                    size_t last)
{
    pw_peak_table *tab = NULL;
    pw_output *out = NULL;
    if (pw_peak_table_create(ctx, &tab) != PW_OK) {
        return cli_report(ctx);
    }
    for (size_t i = first; i < last; i++) {
        const cli_spectrum *sp = &s->sp[i];
        for (size_t k = 0; k < sp->n_peaks; k++) {
            const pw_peak *p = &sp->peaks[k];
            pw_peak_row row = {sp->run,      sp->channel,        p->frequency_hz,
                               p->psd,       p->prominence_db,   p->damping_ratio,
                               p->level_db,  p->bandwidth_hz,    p->f_low_hz,
                               p->f_high_hz, p->half_power_sides};
            if (pw_peak_table_add(tab, &row) != PW_OK) {
                pw_peak_table_destroy(tab);
                return cli_report(ctx);
            }
        }
    }
    int rc = 0;
    if (cli_output_open(ctx, path, &out) != PW_OK) {
        rc = cli_report(ctx);
    } else if (pw_peak_table_save(ctx, tab, pw_output_file(out)) != PW_OK) {
        rc = cli_report(ctx);
        pw_output_abort(out);
    } else if (pw_output_commit(ctx, out) != PW_OK) {
        rc = cli_report(ctx);
    }
    pw_peak_table_destroy(tab);
    return rc;
}

/* Growth: per channel, match peaks across runs (ordered) and write one row per peak. */
int cli_peaks_growth(pw_context *ctx, const char *path, const cli_spectra *s, double tol_hz,
                     double tol_rel, FILE *summary)
{
    pw_output *out = NULL;
    if (path && cli_output_open(ctx, path, &out) != PW_OK) {
        return cli_report(ctx);
    }
    FILE *f = out ? pw_output_file(out) : NULL;
    if (f) {
        fprintf(f, "channel,track,frequency_hz,run,months_since_reprofiling,peak_frequency_hz,"
                   "psd,level_db,prominence_db,damping_ratio,growth_db\n");
    }
    size_t total = 0;
    for (size_t i = 0; i < s->n; i++) {
        total += s->sp[i].n_peaks;
    }
    pw_peak *flat = malloc((total ? total : 1) * sizeof *flat);
    const cli_spectrum **owner = malloc((total ? total : 1) * sizeof *owner);
    size_t *offsets = malloc((s->n + 1) * sizeof *offsets);
    size_t *track = malloc((total ? total : 1) * sizeof *track);
    double *tf = malloc((total ? total : 1) * sizeof *tf);
    int rc = 0;
    if (!flat || !owner || !offsets || !track || !tf) {
        rc = CLI_EX_SOFTWARE;
        goto done;
    }
    if (summary) {
        fprintf(summary, "growth:  # peaks matched across runs; level_db per run in run order\n");
    }
    size_t max_order = 0;
    for (size_t k = 0; k < s->n; k++) {
        max_order = s->sp[k].run_order > max_order ? s->sp[k].run_order : max_order;
    }
    /* Channels in order of first appearance. */
    for (size_t i = 0; i < s->n && !rc; i++) {
        int first = 1;
        for (size_t k = 0; k < i; k++) {
            first &= strcmp(s->sp[k].channel, s->sp[i].channel) != 0;
        }
        if (!first) {
            continue;
        }
        /* This channel's spectra by run order. */
        size_t nr = 0, np = 0;
        offsets[0] = 0;
        for (size_t ro = 0; ro <= max_order; ro++) {
            for (size_t k = 0; k < s->n; k++) {
                const cli_spectrum *sp = &s->sp[k];
                if (sp->run_order != ro || strcmp(sp->channel, s->sp[i].channel) != 0) {
                    continue;
                }
                for (size_t q = 0; q < sp->n_peaks; q++) {
                    flat[np] = sp->peaks[q];
                    owner[np] = sp;
                    np++;
                }
                offsets[++nr] = np;
            }
        }
        size_t nt = 0;
        if (pw_peaks_match(ctx, flat, offsets, nr, tol_hz, tol_rel, track, tf, &nt) != PW_OK) {
            rc = cli_report(ctx);
            break;
        }
        for (size_t t = 0; t < nt; t++) {
            double first_level = NAN;
            size_t seen = 0;
            for (size_t p = 0; p < np; p++) {
                seen += track[p] == t;
            }
            if (summary && seen >= 2) {
                fprintf(summary, "  - {channel: %s, track: %zu, frequency_hz: %.6g, level_db: [",
                        s->sp[i].channel, t, tf[t]);
            }
            int comma = 0;
            for (size_t p = 0; p < np; p++) {
                if (track[p] != t) {
                    continue;
                }
                if (isnan(first_level)) {
                    first_level = flat[p].level_db;
                }
                if (f) {
                    fprintf(f, "%s,%zu,%.10g,%s", s->sp[i].channel, t, tf[t], owner[p]->run);
                    cli_csv_num(f, owner[p]->months);
                    fprintf(f, ",%.10g,%.10g,%.10g,%.10g", flat[p].frequency_hz, flat[p].psd,
                            flat[p].level_db, flat[p].prominence_db);
                    cli_csv_num(f, flat[p].damping_ratio);
                    fprintf(f, ",%.10g\n", flat[p].level_db - first_level);
                }
                if (summary && seen >= 2) {
                    fprintf(summary, "%s%s: %.4g", comma ? ", " : "", owner[p]->run,
                            flat[p].level_db);
                    comma = 1;
                }
            }
            if (summary && seen >= 2) {
                fprintf(summary, "]}\n");
            }
        }
    }
    if (out) {
        if (rc) {
            pw_output_abort(out);
        } else if (pw_output_commit(ctx, out) != PW_OK) {
            rc = cli_report(ctx);
        }
        out = NULL;
    }
done:
    pw_output_abort(out);
    free(flat);
    free(owner);
    free(offsets);
    free(track);
    free(tf);
    return rc;
}

void cli_peaks_opts_init(cli_peaks_opts *o)
{
    pw_peaks_config_init(&o->cfg);
    o->cfg.fmin_hz = 0.5;
    o->cfg.min_prominence_db = CLI_PEAKS_FLOOR_DB;
    o->prominence_auto = 1;
    o->max_peaks = 40;
    o->tol_hz = NAN;
    o->tol_rel = 0.03;
}

int cli_peaks_option(cli_peaks_opts *o, const char *cmd, int c, const char *arg)
{
    switch (c) {
    case CLI_OPT_FMIN:
        return cli_parse_double(cmd, "--fmin", arg, &o->cfg.fmin_hz) == 0 ? 1 : -1;
    case CLI_OPT_FMAX:
        return cli_parse_double(cmd, "--fmax", arg, &o->cfg.fmax_hz) == 0 ? 1 : -1;
    case CLI_OPT_PROMINENCE:
        if (cli_parse_double(cmd, "--prominence-db", arg, &o->cfg.min_prominence_db) != 0) {
            return -1;
        }
        if (o->cfg.min_prominence_db < 0) {
            cli_usage_error(cmd, "--prominence-db must be >= 0");
            return -1;
        }
        o->prominence_auto = 0;
        return 1;
    case CLI_OPT_MAX_PEAKS:
        if (cli_parse_size(cmd, "--max-peaks", arg, &o->max_peaks) != 0) {
            return -1;
        }
        if (o->max_peaks == 0) {
            cli_usage_error(cmd, "--max-peaks must be >= 1");
            return -1;
        }
        return 1;
    case CLI_OPT_TOL_HZ:
        if (cli_parse_double(cmd, "--match-tolerance-hz", arg, &o->tol_hz) != 0) {
            return -1;
        }
        if (o->tol_hz < 0) {
            cli_usage_error(cmd, "--match-tolerance-hz must be >= 0");
            return -1;
        }
        return 1;
    case CLI_OPT_TOL_REL:
        if (cli_parse_double(cmd, "--match-tolerance-rel", arg, &o->tol_rel) != 0) {
            return -1;
        }
        if (o->tol_rel < 0) {
            cli_usage_error(cmd, "--match-tolerance-rel must be >= 0");
            return -1;
        }
        return 1;
    default:
        return 0;
    }
}

int cli_peaks_check(const cli_peaks_opts *o, const char *cmd)
{
    if (!(o->cfg.fmax_hz > o->cfg.fmin_hz) || o->cfg.fmin_hz < 0) {
        return cli_usage_error(cmd, "empty band --fmin %g .. --fmax %g Hz", o->cfg.fmin_hz,
                               o->cfg.fmax_hz);
    }
    return 0;
}

void cli_peaks_settings(FILE *f, const cli_peaks_opts *o, double df, double nyquist_hz)
{
    const pw_peaks_config *cfg = &o->cfg;
    fprintf(f, "frequency_resolution_hz: %.10g\n", df);
    /* An open band ends at Nyquist; "inf" is not a YAML float. */
    double fmax = isinf(cfg->fmax_hz) && nyquist_hz > 0 ? nyquist_hz : cfg->fmax_hz;
    fprintf(f, "fmin_hz: %.10g\nfmax_hz: %.10g\n", cfg->fmin_hz, fmax);
    if (o->prominence_auto) {
        fprintf(f, "prominence_threshold: \"max(floor, 2 sqrt(2 ln M) sigma_dB(K_eff)), M bins "
                   "searched, K_eff equivalent segments (docs/peaks.md); per spectrum in "
                   "thresholds\"\n");
        fprintf(f, "prominence_floor_db: %.10g\n", cfg->min_prominence_db);
    } else {
        fprintf(f, "prominence_threshold: \"fixed by --prominence-db\"\n");
    }
    fprintf(f, "min_prominence_db: %.10g\nmax_peaks_per_spectrum: %zu\n", cfg->min_prominence_db,
            o->max_peaks);
    fprintf(f, "prominence: \"scipy.signal.peak_prominences on 10 log10 PSD, whole "
               "spectrum\"\n");
    fprintf(f, "refinement: \"parabola through the dB values of the 3 bins at the maximum\"\n");
    fprintf(f, "damping_ratio: \"half-power (-3.0103 dB) bandwidth / (2 f), linear "
               "interpolation in dB; doubled one side when only one is reached\"\n");
    fprintf(f, "match_tolerance_hz: %.10g\nmatch_tolerance_rel: %.10g\n", o->tol_hz, o->tol_rel);
}

void cli_peaks_thresholds(FILE *f, const cli_spectra *s)
{
    fprintf(f, "thresholds:  # effective prominence threshold per spectrum\n");
    for (size_t i = 0; i < s->n; i++) {
        const cli_spectrum *sp = &s->sp[i];
        fprintf(f, "  - {run: \"%s\", channel: \"%s\", ", sp->run, sp->channel);
        if (sp->unit) {
            fprintf(f, "unit_measured: \"%s\", ", sp->unit);
        }
        if (sp->segments > 0) {
            fprintf(f, "segments: %zu, ", sp->segments);
        } else {
            fprintf(f, "segments: null, ");
        }
        if (isnan(sp->k_eff)) {
            fprintf(f, "k_eff: null, scatter_db: null, ");
        } else {
            fprintf(f, "k_eff: %.6g, scatter_db: %.6g, ", sp->k_eff, sp->scatter_db);
        }
        fprintf(f, "bins_searched: %zu, min_prominence_db: %.6g, peaks: %zu}\n", sp->band_bins,
                sp->threshold_db, sp->n_peaks);
    }
}

/* ---- Opening and selecting ----------------------------------------------------------------- */

int cli_select(pw_context *ctx, const char *cmd, const cli_input *in, const char *const *outputs,
               size_t n_out, cli_selection *sel)
{
    memset(sel, 0, sizeof *sel);
    if (cli_open_campaign(ctx, in, &sel->campaign) != PW_OK) {
        return cli_report(ctx);
    }
    /* Before any work: no output may replace an input (the run CSVs are known now). */
    int rc = cli_check_outputs(cmd, sel->campaign, in->path, outputs, n_out);
    if (rc != 0) {
        return rc;
    }
    size_t run_count = pw_campaign_run_count(sel->campaign);
    sel->runs = calloc(run_count ? run_count : 1, sizeof *sel->runs);
    sel->info = calloc(run_count ? run_count : 1, sizeof *sel->info);
    if (!sel->runs || !sel->info) {
        return CLI_EX_SOFTWARE;
    }
    if (cli_select_runs(ctx, in, sel->campaign, sel->runs, run_count, &sel->n_runs) != PW_OK ||
        cli_select_channels(ctx, in, sel->campaign, sel->channels, CLI_MAX_CHANNELS, &sel->n_ch) !=
            PW_OK) {
        return cli_report(ctx);
    }
    if (sel->n_runs == 0) {
        fprintf(stderr, "polywear: %s: error: no run to process\n", in->path);
        return CLI_EX_DATAERR;
    }
    return 0;
}

void cli_selection_free(cli_selection *sel)
{
    free(sel->runs);
    free(sel->info);
    pw_campaign_destroy(sel->campaign);
    memset(sel, 0, sizeof *sel);
}
