/*
 * campaign_write.c — the campaign YAML writer, counterpart of the loader in campaign.c
 * (schema: docs/campaign.md). `polywear synth` writes its campaigns through it; what it writes
 * loads back with pw_campaign_load to the same description.
 */
#include "io_impl.h"

#include <math.h>
#include <string.h>

void pw_campaign_spec_init(pw_campaign_spec *spec)
{
    memset(spec, 0, sizeof *spec);
    spec->wheel_diameter_m = NAN;
    spec->fs_hz = NAN;
}

static int given(const char *s)
{
    return s && s[0];
}

/* YAML double-quoted scalar: quotes and backslashes escaped, control characters as \xNN. */
static void put_quoted(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\') {
            fputc('\\', f);
            fputc(*p, f);
        } else if (*p < 0x20) {
            fprintf(f, "\\x%02X", *p);
        } else {
            fputc(*p, f);
        }
    }
    fputc('"', f);
}

/* A word that YAML reads back as the same plain string (column names, units, enum words). */
static int plain_word(const char *s)
{
    if (!s[0] || strchr("-?:,[]{}#&*!|>'\"%@` ", s[0])) {
        return 0;
    }
    for (const char *p = s; *p; p++) {
        if (!(*p == '_' || *p == '/' || *p == '^' || *p == '.' || *p == '-' ||
              (*p >= '0' && *p <= '9') || (*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z'))) {
            return 0;
        }
    }
    /* Words YAML 1.1 would read as something else. */
    static const char *const special[] = {"true", "false", "yes", "no", "on", "off", "null", "~"};
    for (size_t i = 0; i < sizeof special / sizeof special[0]; i++) {
        if (strcmp(s, special[i]) == 0) {
            return 0;
        }
    }
    return !(s[0] >= '0' && s[0] <= '9') && s[0] != '.';
}

static void put_word(FILE *f, const char *s)
{
    if (plain_word(s)) {
        fputs(s, f);
    } else {
        put_quoted(f, s);
    }
}

/* "key: "value"\n" with the given indentation, when the value is given. */
static void put_text(FILE *f, const char *indent, const char *key, const char *value)
{
    if (given(value)) {
        fprintf(f, "%s%s: ", indent, key);
        put_quoted(f, value);
        fputc('\n', f);
    }
}

static pw_status check_spec(pw_context *ctx, const pw_campaign_spec *s)
{
    if (s->n_channels == 0 || !s->channels) {
        return PW_FAIL(ctx, PW_EINVAL, "campaign: no channels to write");
    }
    if (s->n_runs == 0 || !s->runs) {
        return PW_FAIL(ctx, PW_EINVAL, "campaign: no runs to write");
    }
    if (!given(s->time_column) && !(s->fs_hz > 0 && isfinite(s->fs_hz))) {
        return PW_FAIL(ctx, PW_EINVAL, "campaign: needs a time column or fs_hz > 0, got %g Hz",
                       s->fs_hz);
    }
    if (!isnan(s->wheel_diameter_m) &&
        !(s->wheel_diameter_m >= 0.1 && s->wheel_diameter_m <= 3.0)) {
        return PW_FAIL(ctx, PW_EINVAL, "campaign: wheel diameter %g m is outside 0.1..3 m",
                       s->wheel_diameter_m);
    }
    if (s->speed_column &&
        (!s->speed_unit || pw_unit_lookup(s->speed_unit, NULL, NULL) != PW_QTY_SPEED)) {
        return PW_FAIL(ctx, PW_EINVAL, "campaign: unknown speed unit '%s'; accepted: km/h | m/s",
                       s->speed_unit ? s->speed_unit : "");
    }
    for (size_t i = 0; i < s->n_channels; i++) {
        const pw_channel_info *c = &s->channels[i];
        if (!given(c->name) || !given(c->column) || !c->unit ||
            pw_unit_lookup(c->unit, NULL, NULL) != PW_QTY_ACCEL) {
            return PW_FAIL(ctx, PW_EINVAL,
                           "campaign: channel %zu needs a name, a column and an acceleration "
                           "unit (m/s^2 | g | mg), got unit '%s'",
                           i + 1, c->unit ? c->unit : "");
        }
    }
    for (size_t i = 0; i < s->n_runs; i++) {
        if (!given(s->runs[i].name) || !given(s->runs[i].csv_path)) {
            return PW_FAIL(ctx, PW_EINVAL, "campaign: run %zu needs a name and a file", i + 1);
        }
    }
    return PW_OK;
}

pw_status pw_campaign_save(pw_context *ctx, const pw_campaign_spec *s, FILE *f)
{
    pw_status st = check_spec(ctx, s);
    if (st != PW_OK) {
        return st;
    }
    if (s->comment) {
        const char *p = s->comment;
        while (*p) {
            const char *e = strchr(p, '\n');
            size_t n = e ? (size_t)(e - p) : strlen(p);
            fprintf(f, "# %.*s\n", (int)n, p);
            p += n + (e != NULL);
        }
    }
    put_text(f, "", "campaign", s->name);
    put_text(f, "", "description", s->description);
    if (given(s->vehicle_name) || !isnan(s->wheel_diameter_m)) {
        fputs("vehicle:\n", f);
        put_text(f, "  ", "name", s->vehicle_name);
        if (!isnan(s->wheel_diameter_m)) {
            fprintf(f, "  wheel_diameter_m: %.10g\n", s->wheel_diameter_m);
        }
    }
    fputs("time:\n", f);
    if (given(s->time_column)) {
        fputs("  column: ", f);
        put_word(f, s->time_column);
        fputc('\n', f);
    } else {
        fprintf(f, "  fs_hz: %.10g\n", s->fs_hz);
    }
    if (s->speed_column) {
        fputs("speed:\n  column: ", f);
        put_word(f, s->speed_column);
        fputs("\n  unit: ", f);
        put_word(f, s->speed_unit);
        fputc('\n', f);
    }
    fputs("channels:\n", f);
    for (size_t i = 0; i < s->n_channels; i++) {
        const pw_channel_info *c = &s->channels[i];
        fputs("  - name: ", f);
        put_quoted(f, c->name);
        fputs("\n    column: ", f);
        put_quoted(f, c->column);
        fputs("\n    unit: ", f);
        put_word(f, c->unit);
        fprintf(f, "\n    location: %s\n    direction: %s\n", pw_location_name(c->location),
                pw_direction_name(c->direction));
        put_text(f, "    ", "position", c->position);
    }
    fputs("runs:\n", f);
    for (size_t i = 0; i < s->n_runs; i++) {
        const pw_run_info *r = &s->runs[i];
        fputs("  - name: ", f);
        put_quoted(f, r->name);
        fputs("\n    file: ", f);
        put_quoted(f, r->csv_path);
        fputc('\n', f);
        put_text(f, "    ", "date", r->date);
        if (!isnan(r->months_since_reprofiling)) {
            fprintf(f, "    months_since_reprofiling: %.10g\n", r->months_since_reprofiling);
        }
        put_text(f, "    ", "zone", r->zone);
        put_text(f, "    ", "notes", r->notes);
    }
    return ferror(f) ? PW_FAIL(ctx, PW_EIO, "campaign: write failed") : PW_OK;
}
