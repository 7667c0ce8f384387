/*
 * ride_out.c — the outputs of the Sperling ride index (`polywear ride`, `analyze`): table
 * (the library's pw_ride_table_write), Fig. 14-style figure, settings block and the summary
 * on stderr. The windows come from the library's pw_ride_consumer.
 */
#include "stages.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int cli_ride_consumer(pw_context *ctx, const pw_sperling_config *cfg, const pw_ride_direction *dirs,
                      const size_t *pos, size_t n, pw_sperling_fn on_window, void *user,
                      pw_stream *stream, pw_ride_consumer **out)
{
    pw_ride_consumer_config rc;
    pw_ride_consumer_config_init(&rc);
    rc.sperling = *cfg;
    rc.n_channels = n;
    rc.directions = dirs;
    rc.positions = pos;
    if (pw_ride_consumer_create(ctx, &rc, on_window, user, out) != PW_OK ||
        pw_ride_consumer_attach(*out, stream) != PW_OK) {
        return cli_report(ctx);
    }
    return 0;
}

int cli_ride_write_csv(pw_context *ctx, const char *path, const pw_campaign *campaign,
                       const size_t *runs, size_t n_runs, const size_t *channels, size_t n_ch,
                       const pw_ride_row *rows, size_t n_rows)
{
    pw_output *out = NULL;
    if (cli_output_open(ctx, path, &out) != PW_OK) {
        return cli_report(ctx);
    }
    if (pw_ride_table_write(ctx, pw_output_file(out), campaign, runs, n_runs, channels, n_ch, rows,
                            n_rows) != PW_OK) {
        pw_output_abort(out);
        return cli_report(ctx);
    }
    return pw_output_commit(ctx, out) == PW_OK ? 0 : cli_report(ctx);
}

int cli_ride_plot(pw_context *ctx, const char *path, const pw_campaign *campaign,
                  const size_t *runs, size_t n_runs, const size_t *channels, size_t n_ch,
                  const pw_ride_row *rows, size_t n_rows, const pw_sperling_config *cfg)
{
    if (!cli_plots_available()) {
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
             cli_campaign_title(campaign),
             cfg->weighting == PW_SPERLING_TABLE ? "table" : "rational",
             cfg->method == PW_SPERLING_LINES ? "lines" : "rms", cfg->window_s, cfg->band_lo_hz,
             cfg->band_hi_hz);
    pc.title = title;
    pw_plot *plot = NULL;
    pw_output *member = NULL;
    int rc = cli_plot_begin(ctx, path, &pc, &plot, &member);
    if (rc != 0) {
        return rc;
    }
    double *x0 = malloc((n_rows + 1) * sizeof *x0), *x1 = malloc((n_rows + 1) * sizeof *x1);
    double *y = malloc((n_rows + 1) * sizeof *y), *tm = malloc((2 * n_rows + 1) * sizeof *tm);
    double *vv = malloc((2 * n_rows + 1) * sizeof *vv);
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
        for (size_t i = 0; i < n_rows; i++) {
            if (n_runs > 1 && rows[i].slot != r) {
                continue;
            }
            x0[n] = rows[i].t_start_s;
            x1[n] = rows[i].t_end_s;
            y[n] = rows[i].wz[c];
            if (y[n] > ymax) {
                ymax = y[n];
            }
            n++;
            if (isfinite(rows[i].speed_mps)) {
                /* Window-mean speed as a step trace over each window. */
                tm[nv] = rows[i].t_start_s;
                vv[nv++] = 3.6 * rows[i].speed_mps;
                tm[nv] = rows[i].t_end_s;
                vv[nv++] = 3.6 * rows[i].speed_mps;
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

void cli_ride_windows(const pw_ride_row *rows, size_t n_rows, size_t n_runs, size_t *windows)
{
    for (size_t r = 0; r < n_runs; r++) {
        windows[r] = 0;
    }
    for (size_t i = 0; i < n_rows; i++) {
        if (rows[i].slot < n_runs) {
            windows[rows[i].slot]++;
        }
    }
}

void cli_sperling_yaml(FILE *f, const pw_sperling_config *cfg)
{
    /* One line per row of the table (pw_sperling_settings), the step as used. */
    pw_sperling_config used = *cfg;
    if (used.step_s == 0) {
        used.step_s = used.window_s;
    }
    size_t n;
    const pw_setting *rows = pw_sperling_settings(&n);
    cli_settings_yaml(f, rows, n, &used, "");
}

void cli_ride_settings(FILE *f, const cli_input *in, const pw_campaign *campaign,
                       const size_t *runs, size_t n_runs, const size_t *channels,
                       const pw_ride_direction *dirs, size_t n_ch, const pw_sperling_config *cfg,
                       const pw_stream_run *info, const size_t *windows, const char *plot_path)
{
    fprintf(f, "input: \"%s\"\n", in->path);
    fprintf(f, "definition: \"Sperling Wz per window, docs/ride.md\"\n");
    cli_sperling_yaml(f, cfg);
    fprintf(f, "spectrum: \"periodic Hann, window mean removed, one-sided density\"\n");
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
                ri->name, ri->csv_path, info[r].fs_hz, info[r].samples, windows[r],
                info[r].report.resampled ? "true" : "false", info[r].report.gaps_filled,
                info[r].report.missing_values);
    }
}

void cli_ride_print_summary(const char *cmd, const pw_campaign *campaign, const size_t *runs,
                            size_t n_runs, const size_t *channels, size_t n_ch,
                            const pw_ride_row *rows, size_t n_rows)
{
    /* Per run and channel: max and mean Wz and the share of windows meeting the 2.5
     * criterion. */
    for (size_t r = 0; r < n_runs && cli_verbosity >= 1; r++) {
        for (size_t k = 0; k < n_ch; k++) {
            pw_ride_stat st = pw_ride_rows_summary(rows, n_rows, r, k);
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
