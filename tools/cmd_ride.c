/*
 * cmd_ride.c — `polywear ride`: Sperling ride index Wz per window (default 5 s) for each
 * selected channel, streamed from the run CSVs (docs/ride.md). Output CSV
 * `[run,]t_start_s,t_end_s,speed_kmh,<channel>_wz...` (the run column only when several runs
 * are processed: one table, rows in run order), a settings sidecar, and with --plot the
 * Fig. 14-style figure: ride index bars over time, the speed trace on the right-hand axis and
 * the 2.5 ("excellent") and 3.0 ("tolerable") limits.
 */
#define _POSIX_C_SOURCE 200809L
#include "stages.h"

#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define CMD "ride"

enum {
    OPT_PLOT = CLI_OPT_FIRST_FREE,
};

static const cli_alias aliases[] = {CLI_SPERLING_ALIASES};
#define N_ALIASES (sizeof aliases / sizeof *aliases)

static void usage(FILE *f)
{
    fprintf(f, "Usage: polywear ride INPUT [OPTIONS]\n"
               "\n"
               "Sperling ride index Wz per window for each channel (vertical or lateral\n"
               "weighting from the campaign channel's direction, or NAME:vertical|lateral).\n"
               "Output: CSV [run,]t_start_s,t_end_s,speed_kmh,<channel>_wz... (run column when\n"
               "several runs are processed).\n"
               "\n"
               "Ride index:\n"
               "  -c, --channel NAME[:vertical|:lateral]  channel and weighting direction;\n"
               "                       repeatable; default every vertical/lateral channel\n");
    cli_settings cs;
    pw_sperling_config cfg;
    cli_settings_init(&cs, CMD, aliases, N_ALIASES);
    cli_sperling_init(&cfg, &cs);
    cli_settings_help(f, &cs);
    fprintf(f,
            "Output:\n"
            "  -o, --output FILE    CSV file ('-' = stdout, the default); FILE.yaml records\n"
            "                       the settings\n"
            "  --plot FILE          ride index over time with the speed trace (.png/.svg)\n"
            "%s"
            "\n"
            "Scale: Wz < 2.5 excellent (operator's criterion), < 3.0 tolerable.\n"
            "Example: polywear ride campaign.yaml --run m06 -c carbody_z -c carbody_y "
            "-o ride.csv --plot ride.png\n"
            "Definitions and measured checks: docs/ride.md\n",
            CLI_INPUT_HELP);
}

int cmd_ride(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_INPUT_LONG_OPTIONS,
        CLI_SPERLING_LONG_OPTIONS,
        CLI_SETTINGS_LONG_OPTIONS,
        {"output", required_argument, NULL, 'o'},
        {"plot", required_argument, NULL, OPT_PLOT},
        {NULL, 0, NULL, 0},
    };
    cli_input in;
    memset(&in, 0, sizeof in);
    cli_channel_args ca;
    memset(&ca, 0, sizeof ca);
    cli_settings cs;
    pw_sperling_config cfg;
    cli_settings_init(&cs, CMD, aliases, N_ALIASES);
    cli_sperling_init(&cfg, &cs);
    const char *output = "-", *plot_path = NULL;

    optind = 1;
    opterr = 0;
    int c, rc = 0;
    while ((c = getopt_long(argc, argv, ":c:o:h", longopts, NULL)) != -1) {
        rc = CLI_EX_USAGE; /* cli_common_option sets its own code */
        int used = c == 'c' ? cli_ride_channel_option(&ca, &in, CMD, optarg)
                            : cli_common_option(&in, CMD, c, optarg, argv, usage, &rc);
        if (used == 0) {
            used = cli_settings_option(&cs, c, optarg, &rc);
        }
        if (used < 0) {
            return rc;
        }
        if (used == 1) {
            continue;
        }
        if (c == 'o') {
            output = optarg;
        } else if (c == OPT_PLOT) {
            plot_path = optarg;
        }
    }
    if ((rc = cli_one_operand(CMD, argc, argv, &in.path)) != 0 ||
        (rc = cli_sperling_finish(&cfg, CMD)) != 0 ||
        (rc = cli_check_plot_path(CMD, "--plot", plot_path)) != 0) {
        return rc;
    }

    pw_context *ctx = cli_context_create();
    if (!ctx) {
        return CLI_EX_SOFTWARE;
    }
    /* Every output of the command commits together, or none does (docs/outputs.md). */
    if ((rc = cli_outputs_begin(ctx)) != 0) {
        pw_context_destroy(ctx);
        return rc;
    }
    cli_selection sel;
    size_t *windows = NULL;
    pw_stream *stream = NULL;
    pw_ride_consumer *ride = NULL;
    size_t channels[CLI_MAX_CHANNELS];
    pw_ride_direction dirs[CLI_MAX_CHANNELS];
    size_t n_ch = 0;

    const char *outs[] = {output, plot_path};
    if ((rc = cli_select(ctx, CMD, &in, outs, 2, &sel)) != 0) {
        goto done;
    }
    const pw_campaign *campaign = sel.campaign;
    const size_t *runs = sel.runs, *all = sel.channels;
    size_t n_runs = sel.n_runs, n_all = sel.n_ch;
    pw_stream_run *info = sel.info;
    windows = calloc(n_runs, sizeof *windows);
    if (!windows) {
        rc = CLI_EX_SOFTWARE;
        goto done;
    }
    if ((rc = cli_ride_channels(CMD, &in, &ca, campaign, all, n_all, 1, channels, NULL, dirs,
                                &n_ch)) != 0) {
        goto done;
    }
    if (n_ch == 0) {
        fprintf(stderr,
                "polywear: %s: error: no vertical or lateral channel to process (name them as "
                "-c NAME:vertical or -c NAME:lateral)\n",
                in.path);
        rc = CLI_EX_DATAERR;
        goto done;
    }
    if ((rc = cli_stream_create(ctx, &stream)) != 0 ||
        (rc = cli_ride_consumer(ctx, &cfg, dirs, NULL, n_ch, NULL, NULL, stream, &ride)) != 0 ||
        (rc = cli_stream_runs(ctx, stream, campaign, runs, n_runs, channels, n_ch, CMD, info)) !=
            0) {
        goto done;
    }
    size_t n_rows = 0;
    const pw_ride_row *rows = pw_ride_consumer_rows(ride, &n_rows);
    rc = cli_ride_write_csv(ctx, output, campaign, runs, n_runs, channels, n_ch, rows, n_rows);
    if (rc == 0 && plot_path) {
        rc = cli_ride_plot(ctx, plot_path, campaign, runs, n_runs, channels, n_ch, rows, n_rows,
                           &cfg);
    }
    if (rc == 0) {
        cli_ride_print_summary(CMD, campaign, runs, n_runs, channels, n_ch, rows, n_rows);
    }
    const char *sidecar_for[2] = {output, plot_path};
    for (int k = 0; k < 2 && rc == 0; k++) {
        if (!cli_wants_sidecar(sidecar_for[k])) {
            continue;
        }
        cli_sidecar *sc = cli_sidecar_open(ctx, sidecar_for[k], CMD, argc, argv);
        if (!sc) {
            rc = CLI_EX_CANTCREAT;
            break;
        }
        cli_ride_windows(rows, n_rows, n_runs, windows);
        cli_ride_settings(cli_sidecar_file(sc), &in, campaign, runs, n_runs, channels, dirs, n_ch,
                          &cfg, info, windows, plot_path);
        rc = cli_sidecar_close(ctx, sc);
    }
done:
    pw_ride_consumer_destroy(ride);
    pw_stream_destroy(stream);
    free(windows);
    cli_selection_free(&sel);
    rc = cli_outputs_end(ctx, rc);
    pw_context_destroy(ctx);
    return rc;
}
