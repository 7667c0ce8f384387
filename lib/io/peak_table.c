/*
 * peak_table.c — the PSD peak table (CSV of `polywear peaks` and `polywear analyze`), both
 * directions: the writer the commands use and the reader of the calibration's `peaks:` block
 * (docs/formats.md). Same CSV dialect as every polywear table (libcsv: quotes, delimiter
 * detection, BOM, CRLF, comment and blank lines skipped).
 */
#define _POSIX_C_SOURCE 200809L
#include "io_impl.h"

#include <csv.h>
#include <math.h>
#include <string.h>

enum {
    COL_RUN,
    COL_CHANNEL,
    COL_FREQ,
    COL_PSD,
    COL_PROM,
    COL_ZETA,
    COL_LEVEL,
    COL_BW,
    COL_FLOW,
    COL_FHIGH,
    COL_SIDES,
    N_COLS
};

static const char *const col_names[N_COLS] = {
    "run",      "channel",      "frequency_hz", "psd",       "prominence_db",   "damping_ratio",
    "level_db", "bandwidth_hz", "f_low_hz",     "f_high_hz", "half_power_sides"};

struct pw_peak_table {
    pw_context *ctx;
    pw_strpool pool;
    const char *path;
    pw_peak_row *rows;
    size_t n, cap;
    size_t *lines;   /* per row, NULL for a created table */
    size_t *columns; /* N_COLS per row: character column of the cell, 0 when absent */
    int has[N_COLS];
};

static int col_index(const char *name)
{
    for (int k = 0; k < N_COLS; k++) {
        if (strcmp(name, col_names[k]) == 0) {
            return k;
        }
    }
    return -1;
}

static pw_peak_table *table_new(pw_context *ctx)
{
    pw_peak_table *t = pw_calloc(ctx, 1, sizeof *t);
    if (t) {
        t->ctx = ctx;
        t->path = "";
    }
    return t;
}

/* Room for one more row (and its locations when `located`). */
static pw_status table_grow(pw_peak_table *t, int located)
{
    if (t->n < t->cap) {
        return PW_OK;
    }
    size_t nc = t->cap ? 2 * t->cap : 64;
    pw_peak_row *r = pw_realloc(t->ctx, t->rows, nc * sizeof *r);
    if (!r) {
        return PW_ENOMEM;
    }
    t->rows = r;
    if (located) {
        size_t *l = pw_realloc(t->ctx, t->lines, nc * sizeof *l);
        if (!l) {
            return PW_ENOMEM;
        }
        t->lines = l;
        size_t *c = pw_realloc(t->ctx, t->columns, nc * N_COLS * sizeof *c);
        if (!c) {
            return PW_ENOMEM;
        }
        t->columns = c;
    }
    t->cap = nc;
    return PW_OK;
}

pw_status pw_peak_table_create(pw_context *ctx, pw_peak_table **out)
{
    *out = table_new(ctx);
    if (!*out) {
        return PW_ENOMEM;
    }
    for (int k = 0; k < N_COLS; k++) {
        (*out)->has[k] = 1;
    }
    return PW_OK;
}

pw_status pw_peak_table_add(pw_peak_table *t, const pw_peak_row *row)
{
    if (!row->run || !row->channel) {
        return PW_FAIL(t->ctx, PW_EINVAL, "peak row without a run or channel name");
    }
    if (table_grow(t, 0) != PW_OK) {
        return PW_ENOMEM;
    }
    pw_peak_row r = *row;
    r.run = pw_pool_strdup(t->ctx, &t->pool, row->run);
    r.channel = pw_pool_strdup(t->ctx, &t->pool, row->channel);
    if (!r.run || !r.channel) {
        return PW_ENOMEM;
    }
    t->rows[t->n++] = r;
    return PW_OK;
}

/* ---- Loading ------------------------------------------------------------------------------- */

typedef struct {
    pw_context *ctx;
    pw_peak_table *t;
    const char *path;
    const pw_csv_header *hdr;
    const int *map; /* file column -> COL_*, -1: ignored */
    size_t n_cols;
    size_t skip;  /* header (and units) rows still to skip */
    size_t field; /* fields of the current row so far */
    char *buf;    /* the current row's cells, NUL-separated */
    size_t len, cap;
    size_t *off; /* n_cols offsets into buf */
    const pw_linesrc *src;
    const char *line; /* raw line being parsed */
    size_t line_len;
    pw_status err;
} pload;

static void p_field(void *s, size_t len, void *data)
{
    pload *p = data;
    size_t i = p->field++;
    if (p->err || p->skip || i >= p->n_cols) {
        return;
    }
    if (p->len + len + 1 > p->cap) {
        size_t nc = p->cap ? p->cap : 256;
        while (nc < p->len + len + 1) {
            nc *= 2;
        }
        char *b = pw_realloc(p->ctx, p->buf, nc);
        if (!b) {
            p->err = PW_ENOMEM;
            return;
        }
        p->buf = b;
        p->cap = nc;
    }
    p->off[i] = p->len;
    if (len) {
        memcpy(p->buf + p->len, s, len);
    }
    p->len += len;
    p->buf[p->len++] = '\0';
}

static size_t cell_col(const pload *p, size_t field)
{
    return p->line ? pw_field_column(p->line, p->line_len, p->hdr->delim, field, 0) : 0;
}

static pw_status bad_cell(pload *p, size_t j, const char *what)
{
    const char *cell = p->buf + p->off[j];
    char shown[128];
    return PW_FAIL_AT(p->ctx, PW_EDATA, p->path, p->src->line_no, cell_col(p, j), p->hdr->cells[j],
                      "%s '%s' in column %s", what,
                      pw_escape_text(shown, sizeof shown, cell, strlen(cell), 60),
                      p->hdr->cells[j]);
}

static pw_status convert_row(pload *p, size_t nf)
{
    pw_peak_table *t = p->t;
    if (nf != p->n_cols) {
        return PW_FAIL_AT(p->ctx, PW_EDATA, p->path, p->src->line_no, 1, NULL,
                          "%zu fields, the header has %zu", nf, p->n_cols);
    }
    if (table_grow(t, 1) != PW_OK) {
        return PW_ENOMEM;
    }
    pw_peak_row r;
    r.run = "";
    r.channel = "";
    r.frequency_hz = r.psd = r.prominence_db = r.damping_ratio = r.level_db = NAN;
    r.bandwidth_hz = r.f_low_hz = r.f_high_hz = NAN;
    r.half_power_sides = -1;
    double *num[N_COLS] = {NULL,
                           NULL,
                           &r.frequency_hz,
                           &r.psd,
                           &r.prominence_db,
                           &r.damping_ratio,
                           &r.level_db,
                           &r.bandwidth_hz,
                           &r.f_low_hz,
                           &r.f_high_hz,
                           NULL};
    size_t *cols = t->columns + t->n * N_COLS;
    memset(cols, 0, N_COLS * sizeof *cols);
    for (size_t j = 0; j < p->n_cols; j++) {
        int k = p->map[j];
        if (k < 0) {
            continue;
        }
        const char *cell = p->buf + p->off[j];
        cols[k] = cell_col(p, j);
        if (k == COL_RUN || k == COL_CHANNEL) {
            const char *s = pw_pool_strdup(p->ctx, &t->pool, cell);
            if (!s) {
                return PW_ENOMEM;
            }
            *(k == COL_RUN ? &r.run : &r.channel) = s;
            continue;
        }
        double v;
        int ok = pw_parse_cell(cell, strlen(cell), &v);
        if (k == COL_FREQ) {
            if (ok != 1 || !(v > 0)) {
                char shown[128];
                return PW_FAIL_AT(p->ctx, PW_EDATA, p->path, p->src->line_no, cols[k],
                                  "frequency_hz", "bad frequency '%s'",
                                  pw_escape_text(shown, sizeof shown, cell, strlen(cell), 60));
            }
            r.frequency_hz = v;
        } else if (ok < 0) {
            return bad_cell(p, j, "non-numeric value");
        } else if (k == COL_SIDES) {
            if (ok == 1 && v != 0 && v != 1 && v != 2) {
                return bad_cell(p, j, "half_power_sides must be 0, 1 or 2, got");
            }
            r.half_power_sides = ok == 1 ? (int)v : -1;
        } else {
            *num[k] = v;
        }
    }
    t->lines[t->n] = p->src->line_no;
    t->rows[t->n++] = r;
    return PW_OK;
}

static void p_row(int c, void *data)
{
    (void)c;
    pload *p = data;
    size_t nf = p->field;
    p->field = 0;
    if (p->skip) {
        p->skip--;
        p->len = 0;
        return;
    }
    if (!p->err) {
        p->err = convert_row(p, nf);
    }
    p->len = 0;
}

pw_status pw_peak_table_load(pw_context *ctx, const char *path, pw_peak_table **out)
{
    *out = NULL;
    pw_csv_header hdr;
    pw_status st = pw_csv_header_read(ctx, path, 0, 1 << 16, 0, &hdr);
    if (st != PW_OK) {
        return st;
    }
    pw_peak_table *t = table_new(ctx);
    int *map = pw_calloc(ctx, hdr.n_cols ? hdr.n_cols : 1, sizeof *map);
    size_t *off = pw_calloc(ctx, hdr.n_cols ? hdr.n_cols : 1, sizeof *off);
    pw_linesrc src;
    struct csv_parser cp;
    int have_src = 0, have_p = 0;
    pload p;
    memset(&p, 0, sizeof p);
    if (!t || !map || !off || !(t->path = pw_pool_strdup(ctx, &t->pool, path))) {
        st = PW_ENOMEM;
        goto done;
    }
    for (size_t j = 0; j < hdr.n_cols; j++) {
        int k = col_index(hdr.cells[j]);
        map[j] = k >= 0 && !t->has[k] ? k : -1; /* the first column of a name counts */
        if (k >= 0) {
            t->has[k] = 1;
        }
    }
    if (!t->has[COL_CHANNEL] || !t->has[COL_FREQ]) {
        st = PW_FAIL_AT(ctx, PW_EDATA, path, hdr.header_line, 1,
                        !t->has[COL_FREQ] ? "frequency_hz" : "channel",
                        "peaks CSV needs the columns channel and frequency_hz (the output of "
                        "polywear peaks)");
        goto done;
    }
    p.ctx = ctx;
    p.t = t;
    p.path = path;
    p.hdr = &hdr;
    p.map = map;
    p.n_cols = hdr.n_cols;
    p.skip = 1 + (size_t)hdr.has_units_row;
    p.off = off;
    p.src = &src;
    if ((st = pw_linesrc_open(ctx, &src, path, 1 << 16)) != PW_OK) {
        goto done;
    }
    have_src = 1;
    if (csv_init(&cp, CSV_APPEND_NULL) != 0) {
        st = PW_FAIL(ctx, PW_ENOMEM, "libcsv: cannot initialise the parser");
        goto done;
    }
    have_p = 1;
    csv_set_delim(&cp, (unsigned char)hdr.delim);
    const char *line = NULL;
    size_t len = 0;
    int k;
    while ((k = pw_linesrc_next(&src, &line, &len)) == 1) {
        if (cp.pstate == 0 && pw_line_is_skippable(line, len)) {
            continue;
        }
        p.line = line;
        p.line_len = len;
        csv_parse(&cp, line, len, p_field, p_row, &p);
        if (p.err) {
            break;
        }
    }
    if (k < 0) {
        st = (pw_status)-k;
        goto done;
    }
    if (!p.err) {
        csv_fini(&cp, p_field, p_row, &p);
    }
    st = p.err;
done:
    if (have_p) {
        csv_free(&cp);
    }
    if (have_src) {
        pw_linesrc_close(&src);
    }
    pw_free(ctx, p.buf);
    pw_free(ctx, map);
    pw_free(ctx, off);
    pw_csv_header_free(ctx, &hdr);
    if (st != PW_OK) {
        pw_peak_table_destroy(t);
        return st;
    }
    *out = t;
    return PW_OK;
}

/* ---- Saving -------------------------------------------------------------------------------- */

/* A value that may be unknown: "nan" for every non-finite value. */
static void put_num(FILE *f, double v)
{
    if (isfinite(v)) {
        fprintf(f, ",%.10g", v);
    } else {
        fputs(",nan", f);
    }
}

pw_status pw_peak_table_save(pw_context *ctx, const pw_peak_table *t, FILE *f)
{
    fputs("run,channel,frequency_hz,psd,prominence_db,damping_ratio,level_db,bandwidth_hz,"
          "f_low_hz,f_high_hz,half_power_sides\n",
          f);
    for (size_t i = 0; i < t->n; i++) {
        const pw_peak_row *p = &t->rows[i];
        fprintf(f, "%s,%s,%.10g,%.10g,%.10g", p->run, p->channel, p->frequency_hz, p->psd,
                p->prominence_db);
        put_num(f, p->damping_ratio);
        fprintf(f, ",%.10g", p->level_db);
        put_num(f, p->bandwidth_hz);
        put_num(f, p->f_low_hz);
        put_num(f, p->f_high_hz);
        if (p->half_power_sides >= 0) {
            fprintf(f, ",%d\n", p->half_power_sides);
        } else {
            fputs(",nan\n", f);
        }
    }
    return ferror(f) ? PW_FAIL(ctx, PW_EIO, "peak table: write failed") : PW_OK;
}

/* ---- Accessors ----------------------------------------------------------------------------- */

void pw_peak_table_destroy(pw_peak_table *t)
{
    if (!t) {
        return;
    }
    pw_context *ctx = t->ctx;
    pw_free(ctx, t->rows);
    pw_free(ctx, t->lines);
    pw_free(ctx, t->columns);
    pw_pool_free(ctx, &t->pool);
    pw_free(ctx, t);
}

size_t pw_peak_table_size(const pw_peak_table *t)
{
    return t->n;
}

const pw_peak_row *pw_peak_table_row(const pw_peak_table *t, size_t i)
{
    return i < t->n ? &t->rows[i] : NULL;
}

int pw_peak_table_has_column(const pw_peak_table *t, const char *name)
{
    int k = col_index(name);
    return k >= 0 && t->has[k];
}

size_t pw_peak_table_line(const pw_peak_table *t, size_t i)
{
    return t->lines && i < t->n ? t->lines[i] : 0;
}

size_t pw_peak_table_cell_column(const pw_peak_table *t, size_t i, const char *name)
{
    int k = col_index(name);
    return t->columns && i < t->n && k >= 0 ? t->columns[i * N_COLS + (size_t)k] : 0;
}

const char *pw_peak_table_path(const pw_peak_table *t)
{
    return t->path;
}
