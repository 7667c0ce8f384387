/*
 * cli_sim.c — the simulation settings on the command line: options that are aliases of table
 * keys (--rtol = solver.rtol), the generic --set KEY=VALUE, the --preset rule (options given
 * explicitly win), their --help lines, --list-settings and the sidecar lines, all from the
 * settings tables of lib/dynamics (pw_sim_*_settings, docs/settings.md).
 */
#include "cli.h"

#include <stdlib.h>
#include <string.h>

void cli_sim_init(cli_sim *s, const char *cmd, pw_sim_config *cfg)
{
    memset(s, 0, sizeof *s);
    s->cmd = cmd;
    s->cfg = cfg;
}

static void remember(cli_sim *s, const pw_setting *row)
{
    for (size_t i = 0; i < s->n_explicit; i++) {
        if (s->explicit_rows[i] == row) {
            return;
        }
    }
    if (s->n_explicit < CLI_SIM_MAX_EXPLICIT) {
        s->explicit_rows[s->n_explicit++] = row;
    }
}

int cli_sim_set(cli_sim *s, const char *opt, const char *key, const char *text)
{
    pw_context *ctx = pw_context_create();
    if (!ctx) {
        fprintf(stderr, "polywear: %s: error: out of memory\n", s->cmd);
        return CLI_EX_SOFTWARE;
    }
    int rc = 0;
    if (pw_sim_config_set(ctx, s->cfg, key, text) != PW_OK) {
        rc = cli_usage_error(s->cmd, "option %s: %s", opt, pw_context_message(ctx));
    } else {
        remember(s, pw_sim_settings_find(key, NULL));
    }
    pw_context_destroy(ctx);
    return rc;
}

int cli_sim_set_option(cli_sim *s, const char *assignment)
{
    const char *eq = strchr(assignment, '=');
    char key[128];
    if (!eq || eq == assignment || (size_t)(eq - assignment) >= sizeof key) {
        return cli_usage_error(s->cmd, "option --set: expected KEY=VALUE, got '%s'", assignment);
    }
    memcpy(key, assignment, (size_t)(eq - assignment));
    key[eq - assignment] = '\0';
    return cli_sim_set(s, "--set", key, eq + 1);
}

int cli_sim_is_explicit(const cli_sim *s, const char *key)
{
    const pw_setting *row = pw_sim_settings_find(key, NULL);
    for (size_t i = 0; row && i < s->n_explicit; i++) {
        if (s->explicit_rows[i] == row) {
            return 1;
        }
    }
    return 0;
}

static size_t field_size(pw_setting_type t)
{
    switch (t) {
    case PW_SETTING_DOUBLE:
        return sizeof(double);
    case PW_SETTING_SIZE:
        return sizeof(size_t);
    case PW_SETTING_LONG:
        return sizeof(long);
    case PW_SETTING_U64:
        return sizeof(unsigned long long);
    case PW_SETTING_FLAGS:
        return sizeof(unsigned);
    case PW_SETTING_INT:
    case PW_SETTING_BOOL:
    case PW_SETTING_ENUM:
        return sizeof(int);
    }
    return 0;
}

void cli_sim_apply_under(cli_sim *s, const pw_sim_config *preset)
{
    for (size_t p = 0; p < pw_sim_settings_part_count(); p++) {
        const pw_setting *rows;
        size_t n;
        pw_sim_settings_part(p, &rows, &n);
        char *dst = pw_sim_config_part(s->cfg, p);
        const char *src = pw_sim_config_part_const(preset, p);
        for (size_t i = 0; i < n; i++) {
            if (!cli_sim_is_explicit(s, rows[i].key)) {
                memcpy(dst + rows[i].offset, src + rows[i].offset, field_size(rows[i].type));
            }
        }
    }
}

/* Print text wrapped at WIDTH columns, the first line after `lead` (padded to INDENT), the
 * others indented by INDENT. */
#define HELP_INDENT 27
#define HELP_WIDTH  92

static void wrap(FILE *f, const char *lead, const char *text, int indent);

void cli_help_line(FILE *f, const char *lead, const char *text)
{
    wrap(f, lead, text, HELP_INDENT);
}

static void wrap(FILE *f, const char *lead, const char *text, int indent)
{
    int col = fprintf(f, "%s", lead);
    if (col >= indent) {
        fputc('\n', f);
        col = 0;
    }
    fprintf(f, "%*s", indent - col, "");
    col = indent;
    const char *p = text;
    while (*p) {
        size_t w = strcspn(p, " ");
        if (col > indent && col + 1 + (int)w > HELP_WIDTH) {
            fprintf(f, "\n%*s", indent, "");
            col = indent;
        } else if (col > indent) {
            fputc(' ', f);
            col++;
        }
        fwrite(p, 1, w, f);
        col += (int)w;
        p += w;
        while (*p == ' ') {
            p++;
        }
    }
    fputc('\n', f);
}

void cli_sim_help(FILE *f, const cli_sim_alias *aliases, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        const pw_setting *row = pw_sim_settings_find(aliases[i].key, NULL);
        char lead[96], help[512], text[640];
        snprintf(lead, sizeof lead, "  %s%s%s", aliases[i].option, aliases[i].arg ? " " : "",
                 aliases[i].arg ? aliases[i].arg : "");
        if (!row) {
            continue;
        }
        pw_setting_format_help(row, help, sizeof help);
        snprintf(text, sizeof text, "%s (%s)", help, row->key);
        wrap(f, lead, text, HELP_INDENT);
    }
    wrap(f, "  --set KEY=VALUE",
         "set any simulation setting by its key, e.g. --set solver.rtol=1e-7 (values in the "
         "listed units; repeatable, the last one wins)",
         HELP_INDENT);
    wrap(f, "  --list-settings", "list every simulation setting with unit, range and default",
         HELP_INDENT);
}

void cli_sim_list_settings(FILE *f)
{
    fprintf(f, "Simulation settings (--set KEY=VALUE; sidecar lines KEY: VALUE):\n");
    for (size_t p = 0; p < pw_sim_settings_part_count(); p++) {
        const pw_setting *rows;
        size_t n;
        const char *name = pw_sim_settings_part(p, &rows, &n);
        fprintf(f, "\n%s:\n", name);
        for (size_t i = 0; i < n; i++) {
            char lead[96], help[512];
            snprintf(lead, sizeof lead, "  %s", rows[i].key);
            pw_setting_format_help(&rows[i], help, sizeof help);
            wrap(f, lead, help, 34);
        }
    }
}

int cli_sim_sidecar(FILE *f, const pw_sim_config *cfg, int with_speed)
{
    char buf[8192];
    for (size_t p = 0; p < pw_sim_settings_part_count(); p++) {
        const pw_setting *rows;
        size_t n;
        const char *name = pw_sim_settings_part(p, &rows, &n);
        if (!with_speed && strcmp(name, "speed") == 0) {
            continue;
        }
        size_t len =
            pw_settings_format_yaml(rows, n, pw_sim_config_part_const(cfg, p), "", buf, sizeof buf);
        if (len >= sizeof buf) {
            return -1;
        }
        fputs(buf, f);
    }
    return 0;
}
