/*
 * psd_settings.c — the reader of the settings sidecar that `polywear psd` writes next to a
 * PSD table (command, column naming, Welch settings, runs with their segment counts, channel
 * units), on the io module's YAML tree.
 */
#include "io_impl.h"

#include "yaml_tree.h"

#include <math.h>
#include <string.h>

struct pw_psd_settings {
    pw_context *ctx;
    pw_strpool pool;
    pw_psd_settings_info info;
    const char **runs;
    size_t *segments;
    const char **channels;
    const char **units;
};

static int whole(pw_context *ctx, const pw_yaml_doc *doc, const pw_yaml_node *node, const char *key,
                 size_t *out)
{
    const pw_yaml_node *v = pw_yaml_get(node, key);
    double d = 0;
    if (!v) {
        pw_yaml_fail(ctx, PW_EDATA, doc, node, key, "missing key '%s'", key);
        return -1;
    }
    if (pw_yaml_double(ctx, doc, v, key, &d) != PW_OK) {
        return -1;
    }
    if (d < 0 || d != floor(d)) {
        pw_yaml_fail(ctx, PW_EDATA, doc, v, key, "'%s' must be a whole number >= 0", key);
        return -1;
    }
    *out = (size_t)d;
    return 0;
}

static const char *text_of(const pw_yaml_node *node, const char *key)
{
    const pw_yaml_node *v = pw_yaml_get(node, key);
    return v ? pw_yaml_scalar(v) : NULL;
}

static int one_of(const char *s, const char *a, const char *b, const char *c)
{
    return strcmp(s, a) == 0 || strcmp(s, b) == 0 || (c && strcmp(s, c) == 0);
}

static pw_status parse(pw_psd_settings *ps, const pw_yaml_doc *doc, double resolution_hz)
{
    pw_context *ctx = ps->ctx;
    pw_psd_settings_info *in = &ps->info;
    const pw_yaml_node *root = pw_yaml_root(doc);
    const char *cmd = text_of(root, "command");
    const char *naming = text_of(root, "column_naming");
    const char *window = text_of(root, "window");
    const char *average = text_of(root, "average");
    const pw_yaml_node *fsn = pw_yaml_get(root, "fs_hz");
    const pw_yaml_node *runs = pw_yaml_get(root, "runs");
    const pw_yaml_node *chans = pw_yaml_get(root, "channels");
    if (pw_yaml_type(root) != PW_YAML_MAPPING || !cmd || strcmp(cmd, "psd") != 0) {
        return pw_yaml_fail(ctx, PW_EDATA, doc, root, "command",
                            "not the settings of a `polywear psd` table (command: psd expected)");
    }
    if (!naming || !window || !average || !fsn || !runs || pw_yaml_type(runs) != PW_YAML_SEQUENCE) {
        return pw_yaml_fail(ctx, PW_EDATA, doc, root, NULL,
                            "incomplete: column_naming, window, average, fs_hz and runs are "
                            "needed");
    }
    if (pw_yaml_double(ctx, doc, fsn, "fs_hz", &in->fs_hz) != PW_OK ||
        whole(ctx, doc, root, "nperseg", &in->nperseg) != 0 ||
        whole(ctx, doc, root, "noverlap", &in->noverlap) != 0 ||
        whole(ctx, doc, root, "nfft", &in->nfft) != 0) {
        return pw_context_status(ctx);
    }
    if (!one_of(window, "hann", "hamming", "boxcar") || !one_of(average, "mean", "median", NULL) ||
        in->nperseg < 2 || in->noverlap >= in->nperseg || in->nfft < in->nperseg ||
        !(in->fs_hz > 0)) {
        return pw_yaml_fail(ctx, PW_EDATA, doc, root, NULL,
                            "Welch settings not understood (window '%s', average '%s', nperseg "
                            "%zu, noverlap %zu, nfft %zu)",
                            window, average, in->nperseg, in->noverlap, in->nfft);
    }
    /* A sidecar left from another table (stale): its resolution must be the table's. */
    double df = in->fs_hz / (double)in->nfft;
    if (!isnan(resolution_hz) && !(fabs(df - resolution_hz) <= 1e-6 * df)) {
        return pw_yaml_fail(ctx, PW_EDATA, doc, fsn, "fs_hz",
                            "describes a resolution fs/nfft = %.10g Hz, the table has %.10g Hz "
                            "(stale sidecar?)",
                            df, resolution_hz);
    }
    if (!(in->window = pw_pool_strdup(ctx, &ps->pool, window)) ||
        !(in->average = pw_pool_strdup(ctx, &ps->pool, average))) {
        return PW_ENOMEM;
    }
    in->plain_columns = strcmp(naming, "<channel>") == 0;
    size_t nr = pw_yaml_size(runs);
    ps->runs = pw_calloc(ctx, nr ? nr : 1, sizeof *ps->runs);
    ps->segments = pw_calloc(ctx, nr ? nr : 1, sizeof *ps->segments);
    if (!ps->runs || !ps->segments) {
        return PW_ENOMEM;
    }
    for (size_t i = 0; i < nr; i++) {
        const pw_yaml_node *r = pw_yaml_item(runs, i);
        const char *name = text_of(r, "name");
        if (!name) {
            return pw_yaml_fail(ctx, PW_EDATA, doc, r, "name", "run without a name");
        }
        if (whole(ctx, doc, r, "segments", &ps->segments[i]) != 0) {
            return pw_context_status(ctx);
        }
        if (!(ps->runs[i] = pw_pool_strdup(ctx, &ps->pool, name))) {
            return PW_ENOMEM;
        }
        in->n_runs = i + 1;
    }
    if (in->plain_columns && in->n_runs != 1) {
        return pw_yaml_fail(ctx, PW_EDATA, doc, runs, "runs",
                            "column_naming \"<channel>\" with %zu runs (one expected)", in->n_runs);
    }
    size_t nc = chans ? pw_yaml_size(chans) : 0;
    ps->channels = pw_calloc(ctx, nc ? nc : 1, sizeof *ps->channels);
    ps->units = pw_calloc(ctx, nc ? nc : 1, sizeof *ps->units);
    if (!ps->channels || !ps->units) {
        return PW_ENOMEM;
    }
    for (size_t i = 0; i < nc; i++) {
        const pw_yaml_node *c = pw_yaml_item(chans, i);
        const char *name = text_of(c, "name"), *unit = text_of(c, "unit");
        if (name && unit) {
            size_t k = in->n_channels;
            if (!(ps->channels[k] = pw_pool_strdup(ctx, &ps->pool, name)) ||
                !(ps->units[k] = pw_pool_strdup(ctx, &ps->pool, unit))) {
                return PW_ENOMEM;
            }
            in->n_channels = k + 1;
        }
    }
    in->runs = ps->runs;
    in->segments = ps->segments;
    in->channels = ps->channels;
    in->units = ps->units;
    return PW_OK;
}

pw_status pw_psd_settings_load(pw_context *ctx, const char *path, double resolution_hz,
                               pw_psd_settings **out)
{
    *out = NULL;
    pw_yaml_doc *doc = NULL;
    pw_status st = pw_yaml_load(ctx, path, &doc);
    if (st != PW_OK) {
        return st;
    }
    pw_psd_settings *ps = pw_calloc(ctx, 1, sizeof *ps);
    if (!ps) {
        pw_yaml_destroy(doc);
        return PW_ENOMEM;
    }
    ps->ctx = ctx;
    st = parse(ps, doc, resolution_hz);
    pw_yaml_destroy(doc);
    if (st != PW_OK) {
        pw_psd_settings_destroy(ps);
        return st;
    }
    *out = ps;
    return PW_OK;
}

const pw_psd_settings_info *pw_psd_settings_get(const pw_psd_settings *settings)
{
    return &settings->info;
}

void pw_psd_settings_destroy(pw_psd_settings *ps)
{
    if (!ps) {
        return;
    }
    pw_context *ctx = ps->ctx;
    pw_free(ctx, ps->runs);
    pw_free(ctx, ps->segments);
    pw_free(ctx, ps->channels);
    pw_free(ctx, ps->units);
    pw_pool_free(ctx, &ps->pool);
    pw_free(ctx, ps);
}
