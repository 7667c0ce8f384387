/*
 * settings.c — settings tables: one row per setting of a configuration struct (key, field
 * offset, type, SI unit, input unit, range, default, help) drives the defaults, the parsing of
 * text values, the range checks of the library, the help lines and the YAML sidecar lines
 * (polywear/core.h). Nothing here allocates or prints.
 */
#include "pw_internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- text buffer ------------------------------------------------------------------------------
 */

typedef struct {
    char *buf;
    size_t size;
    size_t len; /* the length wanted so far */
} text_buf;

static void tb_printf(text_buf *t, const char *fmt, ...) PW_PRINTF_LIKE(2, 3);

static void tb_printf(text_buf *t, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    char *dst = t->len < t->size ? t->buf + t->len : NULL;
    size_t room = t->len < t->size ? t->size - t->len : 0;
    int k = vsnprintf(dst, room, fmt, ap);
    va_end(ap);
    if (k > 0) {
        t->len += (size_t)k;
    }
}

static void tb_init(text_buf *t, char *buf, size_t size)
{
    t->buf = buf;
    t->size = buf ? size : 0;
    t->len = 0;
    if (t->size > 0) {
        buf[0] = '\0';
    }
}

/* ---- field access -----------------------------------------------------------------------------
 */

static void *field(void *obj, const pw_setting *s)
{
    return (char *)obj + s->offset;
}

static const void *cfield(const void *obj, const pw_setting *s)
{
    return (const char *)obj + s->offset;
}

static double factor(const pw_setting *s)
{
    return s->input_unit && s->input_factor > 0 ? s->input_factor : 1.0;
}

static const char *in_unit(const pw_setting *s)
{
    return s->input_unit ? s->input_unit : (s->unit ? s->unit : "");
}

/* The field as a double (SI), for range checks and formatting. */
static double get_value(const pw_setting *s, const void *obj)
{
    const void *p = cfield(obj, s);
    switch (s->type) {
    case PW_SETTING_DOUBLE:
        return *(const double *)p;
    case PW_SETTING_SIZE:
        if ((s->flags & PW_SETTING_NAN_AUTO) && *(const size_t *)p == (size_t)-1) {
            return NAN;
        }
        return (double)*(const size_t *)p;
    case PW_SETTING_INT:
    case PW_SETTING_BOOL:
    case PW_SETTING_ENUM:
        return (double)*(const int *)p;
    case PW_SETTING_LONG:
        return (double)*(const long *)p;
    case PW_SETTING_U64:
        return (double)*(const unsigned long long *)p;
    case PW_SETTING_FLAGS:
        return (double)*(const unsigned *)p;
    }
    return NAN;
}

static int is_integer_type(pw_setting_type t)
{
    return t == PW_SETTING_SIZE || t == PW_SETTING_INT || t == PW_SETTING_LONG ||
           t == PW_SETTING_U64 || t == PW_SETTING_BOOL;
}

static int has_names(const pw_setting *s)
{
    return s->type == PW_SETTING_ENUM || s->type == PW_SETTING_FLAGS;
}

static int in_range(const pw_setting *s, double v)
{
    if (isnan(v)) {
        return (s->flags & PW_SETTING_NAN_AUTO) != 0;
    }
    int lo = (s->flags & PW_SETTING_MIN_OPEN) ? v > s->min : v >= s->min;
    int hi = (s->flags & PW_SETTING_MAX_OPEN) ? v < s->max : v <= s->max;
    return lo && hi;
}

/* "in [lo, hi]", ">= lo", "finite and > lo", ... in the input unit, then " UNIT" when unit is
 * not NULL/empty, then " or auto" for NAN_AUTO rows. */
static void format_range(text_buf *t, const pw_setting *s, const char *unit)
{
    double f = factor(s);
    double lo = s->min * f, hi = s->max * f;
    int lo_open = (s->flags & PW_SETTING_MIN_OPEN) != 0;
    int hi_open = (s->flags & PW_SETTING_MAX_OPEN) != 0;
    int lo_inf = isinf(s->min), hi_inf = isinf(s->max);
    if (!lo_inf && !hi_inf) {
        tb_printf(t, "in %c%.10g, %.10g%c", lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']');
    } else if (!lo_inf) {
        tb_printf(t, "%s%s %.10g", hi_open ? "finite and " : "", lo_open ? ">" : ">=", lo);
    } else if (!hi_inf) {
        tb_printf(t, "%s %.10g", hi_open ? "<" : "<=", hi);
    } else {
        tb_printf(t, "%s", hi_open || lo_open ? "finite" : "a number");
    }
    if (unit && unit[0]) {
        tb_printf(t, " %s", unit);
    }
    if (s->flags & PW_SETTING_NAN_AUTO) {
        tb_printf(t, " or auto");
    }
}

static void format_names(text_buf *t, const pw_setting *s, const char *sep)
{
    for (size_t i = 0; i < s->n_choices; i++) {
        tb_printf(t, "%s%s", i ? sep : "", s->choices[i].name);
    }
}

/* Name of an enum value, NULL if none. */
static const char *enum_name(const pw_setting *s, int v)
{
    for (size_t i = 0; i < s->n_choices; i++) {
        if (s->choices[i].value == v) {
            return s->choices[i].name;
        }
    }
    return NULL;
}

/* Flags as the comma list of the single-bit names that cover them (first name per bit, in
 * table order), or the name of the value 0; 0 when some bit has no name. */
static int format_flags(text_buf *t, const pw_setting *s, unsigned v)
{
    if (v == 0) {
        const char *z = enum_name(s, 0);
        tb_printf(t, "%s", z ? z : "0");
        return z != NULL;
    }
    unsigned covered = 0;
    int first = 1;
    for (size_t i = 0; i < s->n_choices; i++) {
        unsigned b = (unsigned)s->choices[i].value;
        if (b && (b & (b - 1)) == 0 && (v & b) && !(covered & b)) {
            tb_printf(t, "%s%s", first ? "" : ",", s->choices[i].name);
            covered |= b;
            first = 0;
        }
    }
    return covered == v;
}

/* The shortest of %.15g, %.16g, %.17g of x * f that reads back (divided by f) to x. */
static void format_double(text_buf *t, double x, double f)
{
    if (isnan(x)) {
        tb_printf(t, "auto");
        return;
    }
    double y = x * f;
    char tmp[40];
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(tmp, sizeof tmp, "%.*g", prec, y);
        double back = strtod(tmp, NULL);
        if ((f == 1.0 ? back : back / f) == x) {
            break;
        }
    }
    tb_printf(t, "%s", tmp);
}

static void format_value(text_buf *t, const pw_setting *s, const void *obj)
{
    const void *p = cfield(obj, s);
    switch (s->type) {
    case PW_SETTING_DOUBLE:
        format_double(t, *(const double *)p, factor(s));
        break;
    case PW_SETTING_SIZE:
        if ((s->flags & PW_SETTING_NAN_AUTO) && *(const size_t *)p == (size_t)-1) {
            tb_printf(t, "auto");
        } else {
            tb_printf(t, "%zu", *(const size_t *)p);
        }
        break;
    case PW_SETTING_INT:
    case PW_SETTING_BOOL:
        tb_printf(t, "%d", *(const int *)p);
        break;
    case PW_SETTING_LONG:
        tb_printf(t, "%ld", *(const long *)p);
        break;
    case PW_SETTING_U64:
        tb_printf(t, "%llu", *(const unsigned long long *)p);
        break;
    case PW_SETTING_ENUM: {
        const char *name = enum_name(s, *(const int *)p);
        if (name) {
            tb_printf(t, "%s", name);
        } else {
            tb_printf(t, "%d", *(const int *)p);
        }
        break;
    }
    case PW_SETTING_FLAGS:
        format_flags(t, s, *(const unsigned *)p);
        break;
    }
}

/* "KEY = VALUE UNIT: must be RANGE UNIT" (PW_EINVAL: a struct field out of its range is an
 * invalid argument of the call that checks it). */
static pw_status range_error(pw_context *ctx, const pw_setting *s, const void *obj)
{
    char val[64], range[160];
    text_buf tv, tr;
    tb_init(&tv, val, sizeof val);
    format_value(&tv, s, obj);
    tb_init(&tr, range, sizeof range);
    format_range(&tr, s, in_unit(s));
    const char *u = in_unit(s);
    return PW_FAIL(ctx, PW_EINVAL, "%s = %s%s%s: must be %s", s->key, val, u[0] ? " " : "", u,
                   range);
}

static pw_status names_error(pw_context *ctx, const pw_setting *s, const char *word,
                             const char *what)
{
    const char *best = NULL;
    unsigned best_d = 0;
    size_t len = strlen(word);
    unsigned limit = (unsigned)(len / 3 > 2 ? len / 3 : 2);
    /* A prefix relation ("hanning" for "hann") beats a small edit distance, so that "hanning"
     * suggests "hann", not "hamming". */
    for (size_t i = 0; i < s->n_choices && len > 0; i++) {
        size_t ln = strlen(s->choices[i].name);
        if (strncmp(word, s->choices[i].name, len < ln ? len : ln) == 0) {
            best = s->choices[i].name;
            break;
        }
    }
    int prefixed = best != NULL;
    for (size_t i = 0; i < s->n_choices && !prefixed; i++) {
        unsigned d = pw_edit_distance(word, s->choices[i].name);
        if (d <= limit && (!best || d < best_d)) {
            best = s->choices[i].name;
            best_d = d;
        }
    }
    char names[256];
    text_buf tn;
    tb_init(&tn, names, sizeof names);
    format_names(&tn, s, ", ");
    return PW_FAIL(ctx, PW_EINVAL, "%s: %s '%s' is not one of %s%s%s%s", s->key, what, word, names,
                   best ? " (did you mean '" : "", best ? best : "", best ? "'?)" : "");
}

/* ---- public ------------------------------------------------------------------------------------
 */

const pw_setting *pw_settings_find(const pw_setting *table, size_t n, const char *key)
{
    if (!table || !key) {
        return NULL;
    }
    for (size_t i = 0; i < n; i++) {
        if (strcmp(table[i].key, key) == 0) {
            return &table[i];
        }
    }
    return NULL;
}

static void store(const pw_setting *s, void *obj, double v)
{
    void *p = field(obj, s);
    switch (s->type) {
    case PW_SETTING_DOUBLE:
        *(double *)p = v;
        break;
    case PW_SETTING_SIZE:
        /* NaN ("auto") of a size_t setting is stored as (size_t)-1. */
        *(size_t *)p = isnan(v) ? (size_t)-1 : (size_t)v;
        break;
    case PW_SETTING_INT:
    case PW_SETTING_BOOL:
    case PW_SETTING_ENUM:
        *(int *)p = (int)v;
        break;
    case PW_SETTING_LONG:
        *(long *)p = (long)v;
        break;
    case PW_SETTING_U64:
        *(unsigned long long *)p = (unsigned long long)v;
        break;
    case PW_SETTING_FLAGS:
        *(unsigned *)p = (unsigned)v;
        break;
    }
}

/* A parsed value: v as a double (SI, for the range check), and the exact integer of integer
 * types (u for SIZE and U64, k for INT, LONG, BOOL), so that 64-bit seeds are not rounded. */
typedef struct {
    double v;
    int exact;
    unsigned long long u;
    long long k;
} parsed;

static void store_parsed(const pw_setting *s, void *obj, const parsed *p)
{
    void *f = field(obj, s);
    if (p->exact && s->type == PW_SETTING_U64) {
        *(unsigned long long *)f = p->u;
    } else if (p->exact && s->type == PW_SETTING_SIZE) {
        *(size_t *)f = (size_t)p->u;
    } else if (p->exact && s->type == PW_SETTING_LONG) {
        *(long *)f = (long)p->k;
    } else if (p->exact && (s->type == PW_SETTING_INT || s->type == PW_SETTING_BOOL)) {
        *(int *)f = (int)p->k;
    } else {
        store(s, obj, p->v);
    }
}

void pw_settings_defaults(const pw_setting *table, size_t n, void *obj)
{
    for (size_t i = 0; i < n; i++) {
        store(&table[i], obj, table[i].def);
    }
}

/* Range check of one row (enums: the value has a name; flags: every bit has one). */
static pw_status check_row(pw_context *ctx, const pw_setting *s, const void *obj)
{
    if (s->type == PW_SETTING_ENUM) {
        int v = *(const int *)cfield(obj, s);
        if (!enum_name(s, v)) {
            char names[256];
            text_buf tn;
            tb_init(&tn, names, sizeof names);
            format_names(&tn, s, ", ");
            return PW_FAIL(ctx, PW_EINVAL, "%s = %d: not one of %s", s->key, v, names);
        }
        return PW_OK;
    }
    if (s->type == PW_SETTING_FLAGS) {
        unsigned v = *(const unsigned *)cfield(obj, s);
        text_buf tn;
        tb_init(&tn, NULL, 0);
        if (!format_flags(&tn, s, v)) {
            char names[256];
            tb_init(&tn, names, sizeof names);
            format_names(&tn, s, ", ");
            return PW_FAIL(ctx, PW_EINVAL, "%s = %#x: not a combination of %s", s->key, v, names);
        }
        return PW_OK;
    }
    if (!in_range(s, get_value(s, obj))) {
        return range_error(ctx, s, obj);
    }
    return PW_OK;
}

pw_status pw_settings_check(pw_context *ctx, const pw_setting *table, size_t n, const void *obj)
{
    for (size_t i = 0; i < n; i++) {
        pw_status st = check_row(ctx, &table[i], obj);
        if (st != PW_OK) {
            return st;
        }
    }
    return PW_OK;
}

/* Parse text into the double v (SI) of row s; PW_EINVAL for text that is not a value. */
static pw_status parse_text(pw_context *ctx, const pw_setting *s, const char *text, parsed *out)
{
    double *v = &out->v;
    out->exact = 0;
    char *end = NULL;
    errno = 0;
    switch (s->type) {
    case PW_SETTING_DOUBLE:
        if ((s->flags & PW_SETTING_NAN_AUTO) &&
            (strcmp(text, "auto") == 0 || strcmp(text, "nan") == 0)) {
            *v = NAN;
            return PW_OK;
        }
        *v = strtod(text, &end);
        if (end == text || *end != '\0') {
            return PW_FAIL(ctx, PW_EINVAL, "%s: '%s' is not a number", s->key, text);
        }
        *v /= factor(s);
        return PW_OK;
    case PW_SETTING_BOOL: {
        static const char *const t_[] = {"1", "true", "yes", "on"};
        static const char *const f_[] = {"0", "false", "no", "off"};
        for (size_t i = 0; i < 4; i++) {
            if (strcmp(text, t_[i]) == 0 || strcmp(text, f_[i]) == 0) {
                *v = strcmp(text, t_[i]) == 0;
                out->exact = 1;
                out->k = (long long)*v;
                return PW_OK;
            }
        }
        return PW_FAIL(ctx, PW_EINVAL, "%s: '%s' is not 0/1, true/false, yes/no or on/off", s->key,
                       text);
    }
    case PW_SETTING_SIZE:
    case PW_SETTING_U64: {
        if (s->type == PW_SETTING_SIZE && (s->flags & PW_SETTING_NAN_AUTO) &&
            strcmp(text, "auto") == 0) {
            *v = NAN;
            return PW_OK;
        }
        if (text[0] == '-' || text[0] == '+' || text[0] == ' ' || text[0] == '\0') {
            return PW_FAIL(ctx, PW_EINVAL, "%s: '%s' is not a non-negative integer", s->key, text);
        }
        unsigned long long u = strtoull(text, &end, 10);
        if (*end != '\0' || (s->type == PW_SETTING_SIZE && u > (unsigned long long)(size_t)-1)) {
            return PW_FAIL(ctx, PW_EINVAL, "%s: '%s' is not a non-negative integer", s->key, text);
        }
        *v = errno == ERANGE ? HUGE_VAL : (double)u;
        out->exact = errno != ERANGE;
        out->u = u;
        return PW_OK;
    }
    case PW_SETTING_INT:
    case PW_SETTING_LONG: {
        long long k = strtoll(text, &end, 10);
        if (end == text || *end != '\0') {
            return PW_FAIL(ctx, PW_EINVAL, "%s: '%s' is not an integer", s->key, text);
        }
        *v = errno == ERANGE ? (k < 0 ? -HUGE_VAL : HUGE_VAL) : (double)k;
        out->exact = errno != ERANGE;
        out->k = k;
        return PW_OK;
    }
    case PW_SETTING_ENUM:
        for (size_t i = 0; i < s->n_choices; i++) {
            if (strcmp(text, s->choices[i].name) == 0) {
                *v = s->choices[i].value;
                return PW_OK;
            }
        }
        return names_error(ctx, s, text, "value");
    case PW_SETTING_FLAGS: {
        unsigned acc = 0;
        const char *p = text;
        for (;;) {
            size_t len = strcspn(p, ",");
            char word[64];
            if (len == 0 || len >= sizeof word) {
                return PW_FAIL(ctx, PW_EINVAL, "%s: '%s' is not a comma list of names", s->key,
                               text);
            }
            memcpy(word, p, len);
            word[len] = '\0';
            size_t i = 0;
            while (i < s->n_choices && strcmp(word, s->choices[i].name) != 0) {
                i++;
            }
            if (i == s->n_choices) {
                return names_error(ctx, s, word, "name");
            }
            acc |= (unsigned)s->choices[i].value;
            if (p[len] == '\0') {
                break;
            }
            p += len + 1;
        }
        *v = acc;
        return PW_OK;
    }
    }
    return PW_FAIL(ctx, PW_EINTERNAL, "%s: unknown setting type %d", s->key, (int)s->type);
}

pw_status pw_settings_set(pw_context *ctx, const pw_setting *table, size_t n, void *obj,
                          const char *key, const char *text)
{
    if (!key || !text || !obj) {
        return PW_FAIL(ctx, PW_EINVAL, "NULL setting key, value or object");
    }
    const pw_setting *s = pw_settings_find(table, n, key);
    if (!s) {
        const char *best = NULL;
        unsigned best_d = 0;
        size_t len = strlen(key);
        unsigned limit = (unsigned)(len / 3 > 2 ? len / 3 : 2);
        for (size_t i = 0; i < n; i++) {
            unsigned d = pw_edit_distance(key, table[i].key);
            if (d <= limit && (!best || d < best_d)) {
                best = table[i].key;
                best_d = d;
            }
        }
        return PW_FAIL(ctx, PW_EINVAL, "unknown setting '%s'%s%s%s", key,
                       best ? " (did you mean '" : "", best ? best : "", best ? "'?)" : "");
    }
    parsed pv;
    memset(&pv, 0, sizeof pv);
    pw_status st = parse_text(ctx, s, text, &pv);
    double v = pv.v;
    if (st != PW_OK) {
        return st;
    }
    /* An integer setting takes only values its type can hold: the range check is made on the
     * parsed number before it is stored, so that an overflow cannot wrap into the range. */
    if (is_integer_type(s->type) || s->type == PW_SETTING_DOUBLE) {
        if (!in_range(s, v)) {
            char range[160];
            text_buf tr;
            tb_init(&tr, range, sizeof range);
            format_range(&tr, s, in_unit(s));
            const char *u = in_unit(s);
            return PW_FAIL(ctx, PW_ERANGE, "%s = %s%s%s: must be %s", s->key, text, u[0] ? " " : "",
                           u, range);
        }
    }
    store_parsed(s, obj, &pv);
    return PW_OK;
}

size_t pw_setting_format_value(const pw_setting *s, const void *obj, char *buf, size_t size)
{
    text_buf t;
    tb_init(&t, buf, size);
    format_value(&t, s, obj);
    return t.len;
}

size_t pw_setting_format_help(const pw_setting *s, char *buf, size_t size)
{
    text_buf t;
    tb_init(&t, buf, size);
    const char *u = in_unit(s);
    tb_printf(&t, "%s", s->help ? s->help : "");
    if (has_names(s)) {
        tb_printf(&t, "%s", s->type == PW_SETTING_FLAGS ? ", a comma list of " : ": ");
        format_names(&t, s, s->type == PW_SETTING_FLAGS ? ", " : " | ");
    } else if (s->type == PW_SETTING_BOOL) {
        tb_printf(&t, ": 0 or 1");
    } else {
        if (u[0]) {
            tb_printf(&t, " [%s]", u);
        }
        tb_printf(&t, ", ");
        format_range(&t, s, NULL);
    }
    /* The default, formatted from a scratch object that holds only it. */
    union {
        double d;
        size_t z;
        int i;
        long l;
        unsigned long long u;
        unsigned f;
    } scratch;
    memset(&scratch, 0, sizeof scratch);
    pw_setting at0 = *s;
    at0.offset = 0;
    store(&at0, &scratch, s->def);
    tb_printf(&t, "; default ");
    format_value(&t, &at0, &scratch);
    return t.len;
}

size_t pw_settings_format_yaml(const pw_setting *table, size_t n, const void *obj,
                               const char *indent, char *buf, size_t size)
{
    text_buf t;
    tb_init(&t, buf, size);
    for (size_t i = 0; i < n; i++) {
        const pw_setting *s = &table[i];
        const char *u = has_names(s) || s->type == PW_SETTING_BOOL ? "" : in_unit(s);
        tb_printf(&t, "%s%s: ", indent ? indent : "", s->key);
        format_value(&t, s, obj);
        if (u[0]) {
            tb_printf(&t, "  # %s", u);
        }
        tb_printf(&t, "\n");
    }
    return t.len;
}
