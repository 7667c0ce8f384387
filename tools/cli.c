/*
 * cli.c — shared plumbing of the polywear subcommands (see cli.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

int cli_verbosity = 1;

static void unmap_temporaries(const char *in, char *out, size_t size);

static void message_to_stderr(void *user, pw_message_level level, const char *text)
{
    (void)user;
    char mapped[2048];
    unmap_temporaries(text, mapped, sizeof mapped);
    text = mapped;
    if (level == PW_MSG_WARNING) {
        fprintf(stderr, "polywear: warning: %s\n", text);
    } else if (level == PW_MSG_NOTE && cli_verbosity >= 1) {
        fprintf(stderr, "polywear: note: %s\n", text);
    } else if (level == PW_MSG_PROGRESS && cli_verbosity >= 2) {
        fprintf(stderr, "polywear: %s\n", text);
    }
}

pw_context *cli_context_create(void)
{
    pw_context *ctx = pw_context_create();
    if (!ctx) {
        fprintf(stderr, "polywear: error: out of memory\n");
        return NULL;
    }
    pw_context_set_message_handler(ctx, message_to_stderr, NULL);
    return ctx;
}

int cli_report(pw_context *ctx)
{
    char raw[2048], buf[2048];
    pw_context_format_error(ctx, raw, sizeof raw);
    unmap_temporaries(raw, buf, sizeof buf);
    fprintf(stderr, "polywear: %s\n", buf);
    if (cli_verbosity >= 2) {
        fprintf(stderr, "polywear: (raised at %s:%d)\n", pw_context_source_file(ctx),
                pw_context_source_line(ctx));
    }
    pw_status st = pw_context_status(ctx);
    return st == PW_OK ? CLI_EX_SOFTWARE : pw_status_exit_code(st);
}

int cli_usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "polywear: %s: error: ", cmd);
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\nTry 'polywear %s --help'.\n", cmd);
    va_end(ap);
    return CLI_EX_USAGE;
}

void cli_warn(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "polywear: warning: ");
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

void cli_note(const char *fmt, ...)
{
    if (cli_verbosity < 1) {
        return;
    }
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "polywear: note: ");
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

int cli_parse_double(const char *cmd, const char *opt, const char *text, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *end != '\0' || errno == ERANGE || !isfinite(v)) {
        cli_usage_error(cmd, "option %s: '%s' is not a finite number", opt, text);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_parse_size(const char *cmd, const char *opt, const char *text, size_t *out)
{
    char *end = NULL;
    errno = 0;
    if (text[0] == '-') {
        cli_usage_error(cmd, "option %s: '%s' is not a non-negative integer", opt, text);
        return -1;
    }
    unsigned long long v = strtoull(text, &end, 10);
    if (end == text || *end != '\0' || errno == ERANGE) {
        cli_usage_error(cmd, "option %s: '%s' is not a non-negative integer", opt, text);
        return -1;
    }
    *out = (size_t)v;
    return 0;
}

void cli_print_version(void)
{
    printf("polywear %s\n", pw_version());
}

int cli_input_option(cli_input *in, const char *cmd, int c, const char *arg)
{
    switch (c) {
    case CLI_OPT_RUN:
        in->run = arg;
        return 1;
    case CLI_OPT_TIME_COLUMN:
        in->time_column = arg;
        if (in->fs_hz > 0) {
            cli_usage_error(cmd, "--time-column and --fs exclude each other (the time column "
                                 "gives the sample rate)");
            return -1;
        }
        return 1;
    case CLI_OPT_FS:
        if (cli_parse_double(cmd, "--fs", arg, &in->fs_hz) != 0) {
            return -1;
        }
        if (!(in->fs_hz > 0)) {
            cli_usage_error(cmd, "option --fs: sample rate must be > 0 Hz, got %s", arg);
            return -1;
        }
        if (in->time_column) {
            cli_usage_error(cmd, "--time-column and --fs exclude each other (the time column "
                                 "gives the sample rate)");
            return -1;
        }
        return 1;
    case CLI_OPT_SPEED_COLUMN:
        in->speed_column = arg;
        return 1;
    case 'c':
        if (in->n_channels >= CLI_MAX_CHANNELS) {
            cli_usage_error(cmd, "too many channels (at most %d)", CLI_MAX_CHANNELS);
            return -1;
        }
        in->channels[in->n_channels++] = arg;
        return 1;
    case CLI_OPT_QUIET:
        cli_verbosity = 0;
        return 1;
    case CLI_OPT_VERBOSE:
        cli_verbosity = 2;
        return 1;
    case CLI_OPT_VERSION:
        cli_print_version();
        return 2;
    default:
        return 0;
    }
}

static int has_suffix(const char *s, const char *suffix)
{
    size_t ls = strlen(s), lx = strlen(suffix);
    return ls >= lx && strcmp(s + ls - lx, suffix) == 0;
}

pw_status cli_open_campaign(pw_context *ctx, const cli_input *in, pw_campaign **out)
{
    if (has_suffix(in->path, ".yaml") || has_suffix(in->path, ".yml")) {
        return pw_campaign_load(ctx, in->path, out);
    }
    pw_plain_csv_config cfg;
    pw_plain_csv_config_init(&cfg);
    cfg.csv_path = in->path;
    cfg.time_column = in->time_column;
    cfg.fs_hz = in->fs_hz;
    cfg.speed_column = in->speed_column;
    cfg.channel_columns = in->n_channels ? in->channels : NULL;
    cfg.n_channel_columns = in->n_channels;
    return pw_campaign_from_csv(ctx, &cfg, out);
}

pw_status cli_select_runs(pw_context *ctx, const cli_input *in, const pw_campaign *campaign,
                          size_t *runs, size_t max_runs, size_t *n)
{
    *n = 0;
    if (in->run) {
        size_t idx;
        pw_status st = pw_campaign_find_run(ctx, campaign, in->run, &idx);
        if (st != PW_OK) {
            return st;
        }
        runs[(*n)++] = idx;
        return PW_OK;
    }
    size_t count = pw_campaign_run_count(campaign);
    for (size_t i = 0; i < count && i < max_runs; i++) {
        runs[(*n)++] = i;
    }
    return PW_OK;
}

pw_status cli_select_channels(pw_context *ctx, const cli_input *in, const pw_campaign *campaign,
                              size_t *channels, size_t max_channels, size_t *n)
{
    *n = 0;
    if (in->n_channels == 0) {
        size_t count = pw_campaign_channel_count(campaign);
        for (size_t i = 0; i < count && i < max_channels; i++) {
            channels[(*n)++] = i;
        }
        return PW_OK;
    }
    for (size_t i = 0; i < in->n_channels && i < max_channels; i++) {
        pw_status st = pw_campaign_find_channel(ctx, campaign, in->channels[i], &channels[i]);
        if (st != PW_OK) {
            return st;
        }
        (*n)++;
    }
    return PW_OK;
}

/* ---- Outputs of one command commit together ----------------------------------------- */

/* One command per process: the active group is process state of the tool, not the library. */
static pw_output_group *active_group = NULL;

/* Figures being drawn into a member's temporary. The plot module names the file it was given
 * in its errors ("plot 'x.png.tmp-123-0.png' was not written completely"); the user asked for
 * x.png, so cli_report and the message handler show the target instead (lib/plot knows
 * nothing of groups). A figure is live from cli_plot_open to cli_plot_close: few at a time. */
#define CLI_MAX_LIVE_PLOTS 8
static struct {
    const pw_output *out; /* identifies the entry only (never dereferenced) */
    char *tmp, *target;
} live_plots[CLI_MAX_LIVE_PLOTS];

/* Output folders created by this command: removed again when it fails (they are empty then,
 * since nothing was renamed into them). */
#define CLI_MAX_NEW_DIRS 4
static char *new_dirs[CLI_MAX_NEW_DIRS];
static size_t n_new_dirs = 0;

/* Copy `in` to `out` with every live figure's temporary replaced by its target. */
static void unmap_temporaries(const char *in, char *out, size_t size)
{
    size_t k = 0;
    while (*in && k + 1 < size) {
        const char *tmp = NULL, *target = NULL;
        for (size_t i = 0; i < CLI_MAX_LIVE_PLOTS && !tmp; i++) {
            const char *w = live_plots[i].tmp;
            if (w && w[0] && strncmp(in, w, strlen(w)) == 0) {
                tmp = w;
                target = live_plots[i].target;
            }
        }
        if (tmp) {
            for (const char *t = target; *t && k + 1 < size; t++) {
                out[k++] = *t;
            }
            in += strlen(tmp);
        } else {
            out[k++] = *in++;
        }
    }
    out[k] = '\0';
}

int cli_outputs_begin(pw_context *ctx)
{
    if (active_group) {
        return 0;
    }
    if (pw_output_group_create(ctx, &active_group) != PW_OK) {
        return cli_report(ctx);
    }
    return 0;
}

pw_status cli_output_open(pw_context *ctx, const char *path, pw_output **out)
{
    return pw_output_open_in(ctx, active_group, path, out);
}

/* Remove the folders this command created (only empty ones go: rmdir refuses the others). */
static void remove_new_dirs(int failed)
{
    while (n_new_dirs > 0) {
        char *d = new_dirs[--n_new_dirs];
        if (failed) {
            rmdir(d);
        }
        free(d);
    }
}

int cli_outputs_end(pw_context *ctx, int rc)
{
    pw_output_group *g = active_group;
    active_group = NULL;
    for (size_t i = 0; i < CLI_MAX_LIVE_PLOTS; i++) {
        /* A figure whose cli_plot_close was skipped: the group removes its temporary. */
        free(live_plots[i].tmp);
        free(live_plots[i].target);
        live_plots[i].out = NULL;
        live_plots[i].tmp = live_plots[i].target = NULL;
    }
    if (!g) {
        remove_new_dirs(rc != 0);
        return rc;
    }
    if (rc != 0) {
        pw_output_group_abort(g);
        remove_new_dirs(1);
        return rc;
    }
    if (pw_output_group_commit(ctx, g) != PW_OK) {
        rc = cli_report(ctx);
        remove_new_dirs(1);
        return rc;
    }
    remove_new_dirs(0);
    return 0;
}

int cli_output_dir(const char *dir)
{
    struct stat st;
    if (stat(dir, &st) == 0) {
        if (S_ISDIR(st.st_mode)) {
            return 0;
        }
        fprintf(stderr, "polywear: %s: error: output folder exists and is not a folder\n", dir);
        return CLI_EX_CANTCREAT;
    }
    if (mkdir(dir, 0777) != 0) {
        fprintf(stderr, "polywear: %s: error: cannot create output folder: %s\n", dir,
                strerror(errno));
        return CLI_EX_CANTCREAT;
    }
    /* Without a group there is nothing to roll back: the folder stays. */
    if (active_group && n_new_dirs < CLI_MAX_NEW_DIRS) {
        size_t len = strlen(dir) + 1;
        char *copy = malloc(len);
        if (copy) {
            memcpy(copy, dir, len);
            new_dirs[n_new_dirs++] = copy;
        }
    }
    return 0;
}

int cli_plot_open(pw_context *ctx, const char *path, pw_output **out, const char **render_path)
{
    *out = NULL;
    *render_path = path;
    if (!active_group) {
        return 0; /* the plot module writes its own temporary and renames it */
    }
    if (cli_output_open(ctx, path, out) != PW_OK) {
        return cli_report(ctx);
    }
    const char *w = pw_output_write_path(*out);
    *render_path = w ? w : path;
    for (size_t i = 0; w && i < CLI_MAX_LIVE_PLOTS; i++) {
        if (!live_plots[i].out) {
            char *tmp = malloc(strlen(w) + 1), *target = malloc(strlen(path) + 1);
            if (tmp && target) {
                strcpy(tmp, w);
                strcpy(target, path);
                live_plots[i].out = *out;
                live_plots[i].tmp = tmp;
                live_plots[i].target = target;
            } else {
                free(tmp);
                free(target);
            }
            break;
        }
    }
    return 0;
}

int cli_plot_begin(pw_context *ctx, const char *path, const pw_plot_config *cfg, pw_plot **plot,
                   pw_output **member)
{
    *plot = NULL;
    const char *render = path;
    int rc = cli_plot_open(ctx, path, member, &render);
    if (rc != 0) {
        return rc;
    }
    if (pw_plot_create(ctx, render, cfg, plot) != PW_OK) {
        rc = cli_plot_close(ctx, *member, cli_report(ctx));
        *member = NULL;
        return rc;
    }
    return 0;
}

int cli_plot_close(pw_context *ctx, pw_output *out, int rc)
{
    if (!out) {
        return rc;
    }
    /* The figure is drawn: its errors are reported by now. The member's own commit errors
     * name the target already. */
    for (size_t i = 0; i < CLI_MAX_LIVE_PLOTS; i++) {
        if (live_plots[i].out == out) {
            free(live_plots[i].tmp);
            free(live_plots[i].target);
            live_plots[i].out = NULL;
            live_plots[i].tmp = live_plots[i].target = NULL;
        }
    }
    if (rc != 0) {
        pw_output_abort(out);
        return rc;
    }
    return pw_output_commit(ctx, out) == PW_OK ? 0 : cli_report(ctx);
}

struct cli_sidecar {
    pw_output *out;
};

cli_sidecar *cli_settings_open(pw_context *ctx, const char *yaml_path, const char *describes,
                               const char *command, int argc, char **argv)
{
    cli_sidecar *sc = malloc(sizeof *sc);
    if (!sc) {
        fprintf(stderr, "polywear: error: out of memory\n");
        return NULL;
    }
    if (cli_output_open(ctx, yaml_path, &sc->out) != PW_OK) {
        free(sc);
        cli_report(ctx);
        return NULL;
    }
    FILE *f = pw_output_file(sc->out);
    time_t now = time(NULL);
    struct tm tm_utc;
    char stamp[32] = "";
    if (gmtime_r(&now, &tm_utc)) {
        strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &tm_utc);
    }
    fprintf(f, "# Settings that produced %s (see docs/outputs.md)\n", describes);
    fprintf(f, "tool: polywear\nversion: \"%s\"\ncommand: %s\ncreated_utc: \"%s\"\n", pw_version(),
            command, stamp);
    fprintf(f, "argv: [");
    for (int i = 0; i < argc; i++) {
        fputc('"', f);
        for (const char *p = argv[i]; *p; p++) {
            if (*p == '"' || *p == '\\') {
                fputc('\\', f);
            }
            fputc(*p, f);
        }
        fprintf(f, "\"%s", i + 1 < argc ? ", " : "");
    }
    fprintf(f, "]\n");
    return sc;
}

int cli_wants_sidecar(const char *output_path)
{
    struct stat st;
    if (!output_path || strcmp(output_path, "-") == 0) {
        return 0;
    }
    /* A device or FIFO (e.g. -o /dev/null) gets no sidecar next to it. */
    return !(stat(output_path, &st) == 0 && !S_ISREG(st.st_mode));
}

cli_sidecar *cli_sidecar_open(pw_context *ctx, const char *output_path, const char *command,
                              int argc, char **argv)
{
    if (!cli_wants_sidecar(output_path)) {
        return NULL;
    }
    size_t len = strlen(output_path) + 6;
    char *path = malloc(len);
    if (!path) {
        fprintf(stderr, "polywear: error: out of memory\n");
        return NULL;
    }
    snprintf(path, len, "%s.yaml", output_path);
    cli_sidecar *sc = cli_settings_open(ctx, path, output_path, command, argc, argv);
    free(path);
    return sc;
}

FILE *cli_sidecar_file(cli_sidecar *sc)
{
    return pw_output_file(sc->out);
}

int cli_sidecar_close(pw_context *ctx, cli_sidecar *sc)
{
    if (!sc) {
        return 0;
    }
    pw_status st = pw_output_commit(ctx, sc->out);
    free(sc);
    return st == PW_OK ? 0 : cli_report(ctx);
}

static int progress_active = 0;
static time_t progress_start = 0;

void cli_progress(const char *what, double done, double total)
{
    if (cli_verbosity < 1) {
        return;
    }
    double frac = total > 0 ? done / total : 0;
    if (frac < 0) {
        frac = 0;
    }
    if (frac > 1) {
        frac = 1;
    }
    if (!progress_active) {
        progress_start = time(NULL);
        progress_active = 1;
    }
    if (isatty(fileno(stderr))) {
        double elapsed = difftime(time(NULL), progress_start);
        double eta = frac > 0.01 ? elapsed * (1 - frac) / frac : 0;
        int width = 30, filled = (int)(frac * width);
        fprintf(stderr, "\r%-20.20s [", what);
        for (int i = 0; i < width; i++) {
            fputc(i < filled ? '#' : '.', stderr);
        }
        fprintf(stderr, "] %5.1f%% ETA %4.0f s", 100 * frac, eta);
        fflush(stderr);
    } else {
        fprintf(stderr, "polywear: %s: %.1f%%\n", what, 100 * frac);
    }
}

void cli_progress_end(void)
{
    if (progress_active && cli_verbosity >= 1 && isatty(fileno(stderr))) {
        fputc('\n', stderr);
    }
    progress_active = 0;
}

/* ---- Option parsing shared by the commands ------------------------------------------- */

int cli_common_option(cli_input *in, const char *cmd, int c, const char *arg, char **argv,
                      void (*usage)(FILE *), int *exit_code)
{
    switch (c) {
    case 'h':
    case CLI_OPT_HELP:
        usage(stdout);
        *exit_code = CLI_EX_OK;
        return -1;
    case ':':
        *exit_code = cli_usage_error(cmd, "option %s needs a value", argv[optind - 1]);
        return -1;
    case '?':
        *exit_code = cli_usage_error(cmd, "unknown option '%s'", argv[optind - 1]);
        return -1;
    default:
        break;
    }
    int used = cli_input_option(in, cmd, c, arg);
    if (used < 0) {
        *exit_code = CLI_EX_USAGE;
        return -1;
    }
    if (used == 2) {
        *exit_code = CLI_EX_OK;
        return -1;
    }
    return used;
}

int cli_one_operand(const char *cmd, int argc, char **argv, const char **path)
{
    if (optind >= argc) {
        return cli_usage_error(cmd, "missing INPUT (campaign YAML or CSV)");
    }
    if (optind + 1 < argc) {
        return cli_usage_error(cmd, "one INPUT expected, got '%s' too", argv[optind + 1]);
    }
    struct stat st;
    if (stat(argv[optind], &st) == 0 && S_ISDIR(st.st_mode)) {
        fprintf(stderr, "polywear: %s: error: is a folder; give a campaign YAML or a CSV file\n",
                argv[optind]);
        return CLI_EX_NOINPUT;
    }
    *path = argv[optind];
    return 0;
}

/* 1 when a and b name the same existing file (device and inode), or the same path text. */
static int same_file(const char *a, const char *b)
{
    if (strcmp(a, b) == 0) {
        return 1;
    }
    struct stat sa, sb;
    return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
           sa.st_ino == sb.st_ino;
}

int cli_check_outputs(const char *cmd, const pw_campaign *campaign, const char *input,
                      const char *const *outputs, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        const char *o = outputs[i];
        if (!o || strcmp(o, "-") == 0) {
            continue;
        }
        /* The sidecar <o>.yaml is an output too: `-o campaign` must not replace
         * campaign.yaml. */
        char side[4096];
        snprintf(side, sizeof side, "%s.yaml", o);
        const char *mine[2] = {o, side};
        for (int m = 0; m < 2; m++) {
            if (input && same_file(mine[m], input)) {
                return cli_usage_error(cmd, "output %s would overwrite the input %s", mine[m],
                                       input);
            }
            size_t runs = campaign ? pw_campaign_run_count(campaign) : 0;
            for (size_t r = 0; r < runs; r++) {
                const char *csv = pw_campaign_run(campaign, r)->csv_path;
                if (same_file(mine[m], csv)) {
                    return cli_usage_error(cmd, "output %s would overwrite the run file %s",
                                           mine[m], csv);
                }
            }
        }
        for (size_t j = 0; j < i; j++) {
            if (outputs[j] && strcmp(outputs[j], "-") != 0 && same_file(o, outputs[j])) {
                return cli_usage_error(cmd, "two outputs are the same file %s", o);
            }
        }
    }
    return 0;
}

int cli_check_plot_path(const char *cmd, const char *opt, const char *path)
{
    if (!path) {
        return 0;
    }
    size_t len = strlen(path);
    if (len < 4 ||
        (strcasecmp(path + len - 4, ".png") != 0 && strcasecmp(path + len - 4, ".svg") != 0)) {
        return cli_usage_error(cmd, "option %s: '%s' needs a .png or .svg name", opt, path);
    }
    /* The folder must exist now, not after the tables are written (nothing half-done). */
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash) {
        *(slash == dir ? slash + 1 : slash) = '\0';
        struct stat st;
        if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
            fprintf(stderr, "polywear: %s: error: option %s: no folder %s\n", cmd, opt, dir);
            return CLI_EX_CANTCREAT;
        }
    }
    return 0;
}

/* Levenshtein distance of two short option values (at most 63 characters counted). */
static size_t edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    la = la > 63 ? 63 : la;
    lb = lb > 63 ? 63 : lb;
    size_t row[64];
    for (size_t j = 0; j <= lb; j++) {
        row[j] = j;
    }
    for (size_t i = 1; i <= la; i++) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= lb; j++) {
            size_t up = row[j];
            size_t best = diag + (a[i - 1] != b[j - 1]);
            best = up + 1 < best ? up + 1 : best;
            best = row[j - 1] + 1 < best ? row[j - 1] + 1 : best;
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}

int cli_parse_choice(const char *cmd, const char *opt, const char *arg, const char *const *names,
                     size_t n, int *out)
{
    for (size_t i = 0; i < n; i++) {
        if (strcmp(arg, names[i]) == 0) {
            *out = (int)i;
            return 0;
        }
    }
    /* A prefix relation ("hanning" for "hann") beats a small edit distance, so that
     * "hanning" suggests "hann", not "hamming" (distance 2). */
    const char *hint = NULL;
    size_t best = 3;
    for (size_t i = 0; i < n && arg[0]; i++) {
        size_t la = strlen(arg), ln = strlen(names[i]);
        if (strncmp(arg, names[i], la < ln ? la : ln) == 0) {
            hint = names[i];
            break;
        }
        size_t d = edit_distance(arg, names[i]);
        if (d < best) {
            best = d;
            hint = names[i];
        }
    }
    if (hint) {
        cli_usage_error(cmd, "option %s: unknown value '%s' (did you mean '%s'?)", opt, arg, hint);
        return -1;
    }
    char list[256] = "";
    size_t used = 0;
    for (size_t i = 0; i < n && used < sizeof list; i++) {
        int w = snprintf(list + used, sizeof list - used, "%s%s",
                         i == 0 ? "" : (i + 1 == n ? " or " : ", "), names[i]);
        used += w > 0 ? (size_t)w : 0;
    }
    cli_usage_error(cmd, "option %s: unknown value '%s' (expected %s)", opt, arg, list);
    return -1;
}

int cli_parse_range(const char *cmd, const char *opt, const char *arg, const char *unit, double *lo,
                    double *hi)
{
    char buf[128];
    snprintf(buf, sizeof buf, "%s", arg);
    char *colon = strchr(buf, ':');
    if (!colon) {
        cli_usage_error(cmd, "option %s: expected LO:HI in %s, got '%s'", opt, unit, arg);
        return -1;
    }
    *colon = '\0';
    if (cli_parse_double(cmd, opt, buf, lo) != 0 ||
        cli_parse_double(cmd, opt, colon + 1, hi) != 0) {
        return -1;
    }
    if (!(*lo >= 0) || !(*hi > *lo)) {
        cli_usage_error(cmd, "option %s: need 0 <= LO < HI, got '%s'", opt, arg);
        return -1;
    }
    return 0;
}

int cli_channel_option(cli_channel_args *ca, cli_input *in, const char *cmd, const char *arg,
                       const char *const *suffixes, const int *values, size_t n_suffixes,
                       const char *what)
{
    if (ca->n >= CLI_MAX_CHANNELS) {
        /* cli_input_option reports the limit. */
        return cli_input_option(in, cmd, 'c', arg);
    }
    char *name = ca->names[ca->n];
    snprintf(name, sizeof ca->names[0], "%s", arg);
    ca->forced[ca->n] = -1;
    char *colon = strrchr(name, ':');
    if (colon) {
        size_t k = 0;
        while (k < n_suffixes && strcmp(colon + 1, suffixes[k]) != 0) {
            k++;
        }
        if (k == n_suffixes) {
            cli_usage_error(cmd, "option -c %s: %s", arg, what);
            return -1;
        }
        ca->forced[ca->n] = values[k];
        *colon = '\0';
    }
    ca->n++;
    return cli_input_option(in, cmd, 'c', name);
}

int cli_ride_channel_option(cli_channel_args *ca, cli_input *in, const char *cmd, const char *arg)
{
    static const char *const suffixes[] = {"vertical", "lateral"};
    static const int values[] = {PW_RIDE_VERTICAL, PW_RIDE_LATERAL};
    return cli_channel_option(ca, in, cmd, arg, suffixes, values, 2,
                              "direction must be vertical or lateral");
}

void cli_num(FILE *f, double v)
{
    if (isfinite(v)) {
        fprintf(f, "%.10g", v);
    } else {
        fputs("nan", f);
    }
}

void cli_csv_num(FILE *f, double v)
{
    fputc(',', f);
    cli_num(f, v);
}

/* ---- Welch options -------------------------------------------------------------------- */

void cli_welch_init(cli_welch *w)
{
    pw_psd_config_init(&w->cfg);
    w->cfg.nfft = 0;
    w->cfg.noverlap = (size_t)-1;
    w->nperseg_auto = 1;
    w->given = 0;
}

int cli_welch_option(cli_welch *w, const char *cmd, int c, const char *arg)
{
    static const char *const windows[] = {"hann", "hamming", "boxcar"};
    static const char *const detrends[] = {"constant", "linear", "none"};
    static const char *const averages[] = {"mean", "median"};
    int v = 0;
    switch (c) {
    case CLI_OPT_NPERSEG:
        if (cli_parse_size(cmd, "--nperseg", arg, &w->cfg.nperseg) != 0) {
            return -1;
        }
        if (w->cfg.nperseg == 0 || w->cfg.nperseg > ((size_t)1 << 26)) {
            cli_usage_error(cmd, "option --nperseg: must be in 1..%zu", (size_t)1 << 26);
            return -1;
        }
        w->nperseg_auto = 0;
        break;
    case CLI_OPT_NOVERLAP:
        if (cli_parse_size(cmd, "--noverlap", arg, &w->cfg.noverlap) != 0) {
            return -1;
        }
        break;
    case CLI_OPT_NFFT:
        if (cli_parse_size(cmd, "--nfft", arg, &w->cfg.nfft) != 0) {
            return -1;
        }
        if (w->cfg.nfft == 0) {
            cli_usage_error(cmd, "option --nfft: must be >= nperseg");
            return -1;
        }
        break;
    case CLI_OPT_WINDOW:
        if (cli_parse_choice(cmd, "--window", arg, windows, 3, &v) != 0) {
            return -1;
        }
        w->cfg.window = (pw_window)v;
        break;
    case CLI_OPT_DETREND:
        if (cli_parse_choice(cmd, "--detrend", arg, detrends, 3, &v) != 0) {
            return -1;
        }
        w->cfg.detrend = (pw_detrend)v;
        break;
    case CLI_OPT_AVERAGE:
        if (cli_parse_choice(cmd, "--average", arg, averages, 2, &v) != 0) {
            return -1;
        }
        w->cfg.average = (pw_average)v;
        break;
    default:
        return 0;
    }
    w->given = 1;
    return 1;
}

int cli_welch_check(const cli_welch *w, const char *cmd)
{
    const pw_psd_config *cfg = &w->cfg;
    if (cfg->noverlap != (size_t)-1 && !w->nperseg_auto && cfg->noverlap >= cfg->nperseg) {
        return cli_usage_error(cmd, "--noverlap %zu must be less than --nperseg %zu", cfg->noverlap,
                               cfg->nperseg);
    }
    if (cfg->nfft != 0 && !w->nperseg_auto && cfg->nfft < cfg->nperseg) {
        return cli_usage_error(cmd, "--nfft %zu must be >= --nperseg %zu", cfg->nfft, cfg->nperseg);
    }
    return 0;
}

void cli_welch_consumer_config(const cli_welch *w, pw_psd_consumer_config *cfg)
{
    pw_psd_consumer_config_init(cfg);
    cfg->welch = w->cfg;
    cfg->nperseg_auto = w->nperseg_auto;
    cfg->resolution_hz = CLI_DEFAULT_RESOLUTION_HZ;
}

/* ---- Sperling options ------------------------------------------------------------------ */

int cli_sperling_option(pw_sperling_config *cfg, const char *cmd, int c, const char *arg)
{
    static const char *const weightings[] = {"rational", "table"};
    static const char *const methods[] = {"rms", "lines"};
    int v = 0;
    switch (c) {
    case CLI_OPT_WINDOW_S:
        if (cli_parse_double(cmd, "--window-s", arg, &cfg->window_s) != 0) {
            return -1;
        }
        if (!(cfg->window_s > 0)) {
            cli_usage_error(cmd, "option --window-s: must be > 0 s");
            return -1;
        }
        return 1;
    case CLI_OPT_STEP_S:
        if (cli_parse_double(cmd, "--step-s", arg, &cfg->step_s) != 0) {
            return -1;
        }
        if (!(cfg->step_s > 0)) {
            cli_usage_error(cmd, "option --step-s: must be > 0 s");
            return -1;
        }
        return 1;
    case CLI_OPT_WEIGHTING:
        if (cli_parse_choice(cmd, "--weighting", arg, weightings, 2, &v) != 0) {
            return -1;
        }
        cfg->weighting = (pw_sperling_weighting)v;
        return 1;
    case CLI_OPT_METHOD:
        if (cli_parse_choice(cmd, "--method", arg, methods, 2, &v) != 0) {
            return -1;
        }
        cfg->method = (pw_sperling_method)v;
        return 1;
    case CLI_OPT_BAND:
        return cli_parse_range(cmd, "--band", arg, "Hz", &cfg->band_lo_hz, &cfg->band_hi_hz) == 0
                   ? 1
                   : -1;
    default:
        return 0;
    }
}

int cli_ride_channels(const char *cmd, const cli_input *in, const cli_channel_args *ca,
                      const pw_campaign *campaign, const size_t *all, size_t n_all, int strict,
                      size_t *channels, size_t *pos, pw_ride_direction *dirs, size_t *n)
{
    size_t off_carbody = 0;
    *n = 0;
    for (size_t k = 0; k < n_all; k++) {
        const pw_channel_info *ch = pw_campaign_channel(campaign, all[k]);
        int d = in->n_channels && k < ca->n ? ca->forced[k] : -1;
        if (d < 0) {
            if (ch->direction == PW_DIRECTION_VERTICAL) {
                d = PW_RIDE_VERTICAL;
            } else if (ch->direction == PW_DIRECTION_LATERAL) {
                d = PW_RIDE_LATERAL;
            } else if (in->n_channels && strict) {
                return cli_usage_error(cmd,
                                       "channel %s has direction %s: give -c %s:vertical or "
                                       "-c %s:lateral",
                                       ch->name, pw_direction_name(ch->direction), ch->name,
                                       ch->name);
            } else {
                cli_note("skipping channel %s (direction %s)%s", ch->name,
                         pw_direction_name(ch->direction), strict ? "" : " for the ride index");
                continue;
            }
        }
        channels[*n] = all[k];
        if (pos) {
            pos[*n] = k;
        }
        dirs[(*n)++] = (pw_ride_direction)d;
        off_carbody += ch->location != PW_LOCATION_CARBODY;
    }
    if (!in->n_channels && off_carbody) {
        /* QA: Sperling is a carbody index; its 0.5-30 Hz band hides bogie/motor modes. */
        cli_note("%zu bogie/axle/motor channel%s included: Sperling Wz is a carbody comfort "
                 "index (choose channels with -c; --band 0.5:100 for running-gear modes)",
                 off_carbody, off_carbody == 1 ? "" : "s");
    }
    return 0;
}

int cli_parse_polygon(const char *cmd, const char *text, pw_polygon *p)
{
    char *end;
    double v[3] = {0, 0, 0};
    const char *s = text;
    int k = 0;
    for (; k < 3; k++) {
        v[k] = strtod(s, &end);
        if (end == s) {
            break;
        }
        s = end;
        if (*s == ':') {
            s++;
        } else {
            k++;
            break;
        }
    }
    if (*s != '\0' || k < 2 || !(v[0] >= 1) || v[0] != floor(v[0]) || !(v[1] >= 0) ||
        !isfinite(v[1]) || !isfinite(v[2])) {
        return cli_usage_error(cmd,
                               "option --polygon: expected ORDER:DEPTH_MM[:PHASE_DEG] with an "
                               "integer order >= 1 and depth >= 0, got '%s'",
                               text);
    }
    p->order = v[0];
    p->depth = v[1] * 1e-3;                         /* mm -> m at the I/O edge */
    p->phase = v[2] * 3.14159265358979323846 / 180; /* deg -> rad */
    return 0;
}
