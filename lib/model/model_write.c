/*
 * model_write.c — write a model back as YAML by editing its source text in place.
 *
 * Why in place: a model file is a documented engineering artefact (every number tagged with
 * where it comes from). Regenerating it from the in-memory model would lose the comments, the
 * anchors and the layout, so instead the original text is copied and only the scalars of the
 * parameters whose values changed are replaced, at the line:column the YAML tree recorded.
 * The new text of a value is the shortest %.Ng (N = 1..17) that reads back to the same double,
 * so a written model reloads bit for bit.
 */
#include "model_impl.h"

#include "yaml_tree.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PATH_SEGMENTS_MAX 16

static pw_status read_text(pw_context *ctx, const char *path, char **text, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        return PW_FAIL_AT(ctx, PW_ENOENT, path, 0, 0, NULL, "cannot open model source '%s'", path);
    }
    size_t cap = 65536, n = 0;
    char *buf = pw_alloc(ctx, cap + 1);
    while (buf) {
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (n < cap) {
            break;
        }
        char *nb = pw_realloc(ctx, buf, 2 * cap + 1);
        if (!nb) {
            pw_free(ctx, buf);
            buf = NULL;
            break;
        }
        buf = nb;
        cap *= 2;
    }
    int err = ferror(f);
    fclose(f);
    if (!buf) {
        return PW_ENOMEM;
    }
    if (err) {
        pw_free(ctx, buf);
        return PW_FAIL_AT(ctx, PW_EIO, path, 0, 0, NULL, "read error on '%s'", path);
    }
    buf[n] = '\0';
    *text = buf;
    *len = n;
    return PW_OK;
}

/* Sequence index of a path segment: a number, or an axis name of a 3- or 6-vector. */
static int segment_index(const char *seg, size_t *index)
{
    static const char *const axes[6] = {"x", "y", "z", "rx", "ry", "rz"};
    for (size_t a = 0; a < 6; a++) {
        if (strcmp(seg, axes[a]) == 0) {
            *index = a;
            return 1;
        }
    }
    if (!*seg) {
        return 0;
    }
    char *end = NULL;
    unsigned long v = strtoul(seg, &end, 10);
    if (*end != '\0' || !isdigit((unsigned char)seg[0])) {
        return 0;
    }
    *index = (size_t)v;
    return 1;
}

/* The scalar node that holds parameter `path`, or NULL (the value is a default). */
static const pw_yaml_node *resolve(const pw_yaml_doc *doc, const char *path)
{
    char buf[512];
    size_t len = strlen(path);
    if (len >= sizeof buf) {
        return NULL;
    }
    memcpy(buf, path, len + 1);
    const pw_yaml_node *node = pw_yaml_root(doc);
    char *save = buf;
    for (char *seg = buf; node && seg; seg = save) {
        char *dot = strchr(seg, '.');
        save = dot ? dot + 1 : NULL;
        if (dot) {
            *dot = '\0';
        }
        if (pw_yaml_type(node) == PW_YAML_MAPPING) {
            node = pw_yaml_get(node, seg);
        } else if (pw_yaml_type(node) == PW_YAML_SEQUENCE) {
            size_t idx;
            node = segment_index(seg, &idx) && idx < pw_yaml_size(node) ? pw_yaml_item(node, idx)
                                                                        : NULL;
        } else {
            node = NULL;
        }
    }
    return node && pw_yaml_type(node) == PW_YAML_SCALAR ? node : NULL;
}

/* Shortest decimal text that reads back to v exactly. */
static void shortest_text(double v, char *buf, size_t size)
{
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, size, "%.*g", prec, v);
        if (strtod(buf, NULL) == v) {
            return;
        }
    }
}

typedef struct {
    const pw_yaml_node *node;
    size_t offset, length; /* bytes of the scalar's source text */
    double value;
    size_t param;
    char text[40];
} replacement;

static int cmp_replacement(const void *a, const void *b)
{
    const replacement *x = a, *y = b;
    return (x->offset > y->offset) - (x->offset < y->offset);
}

/* Byte offset of a 1-based line and (character) column: libyaml counts columns in
 * characters, so multi-byte UTF-8 sequences earlier on the line count once. */
static int locate(const char *text, size_t len, size_t line, size_t column, size_t *offset)
{
    size_t pos = 0, l = 1;
    while (l < line && pos < len) {
        if (text[pos++] == '\n') {
            l++;
        }
    }
    if (l != line) {
        return 0;
    }
    for (size_t c = 1; c < column; c++) {
        if (pos >= len || text[pos] == '\n') {
            return 0;
        }
        pos++;
        while (pos < len && ((unsigned char)text[pos] & 0xC0) == 0x80) {
            pos++;
        }
    }
    *offset = pos;
    return 1;
}

static size_t scalar_extent(const char *text, size_t len, size_t offset, const char *scalar)
{
    char q = text[offset];
    if (q == '"' || q == '\'') {
        for (size_t p = offset + 1; p < len; p++) {
            if (q == '"' && text[p] == '\\') {
                p++;
            } else if (text[p] == q) {
                if (q == '\'' && p + 1 < len && text[p + 1] == '\'') {
                    p++;
                    continue;
                }
                return p + 1 - offset;
            }
        }
        return 0;
    }
    size_t n = strlen(scalar);
    return offset + n <= len && memcmp(text + offset, scalar, n) == 0 ? n : 0;
}

pw_status pw_model_write_yaml(pw_context *ctx, const pw_model *model, const char *source_path,
                              const char *header, FILE *f)
{
    if (!model || !f) {
        return PW_FAIL(ctx, PW_EINVAL, "pw_model_write_yaml: NULL model or stream");
    }
    const char *src = source_path ? source_path : model->file;
    char *text = NULL;
    size_t len = 0;
    pw_model *orig = NULL;
    pw_yaml_doc *doc = NULL;
    replacement *rep = NULL;
    const pw_yaml_node **nodes = NULL;
    size_t n_rep = 0;
    pw_status st = read_text(ctx, src, &text, &len);
    if (st != PW_OK) {
        return st;
    }
    if ((st = pw_model_load_string(ctx, src, text, len, &orig)) != PW_OK ||
        (st = pw_yaml_load_string(ctx, src, text, len, &doc)) != PW_OK) {
        goto cleanup;
    }
    size_t np = model->n_params;
    if (orig->n_params != np) {
        st = PW_FAIL(ctx, PW_EINVAL, "model source '%s' has another structure than the model", src);
        goto cleanup;
    }
    rep = pw_calloc(ctx, np ? np : 1, sizeof *rep);
    nodes = pw_calloc(ctx, np ? np : 1, sizeof *nodes);
    if (!rep || !nodes) {
        st = PW_ENOMEM;
        goto cleanup;
    }
    for (size_t i = 0; i < np; i++) {
        if (strcmp(orig->params[i].path, model->params[i].path) != 0) {
            st = PW_FAIL(ctx, PW_EINVAL, "model source '%s' has another structure than the model",
                         src);
            goto cleanup;
        }
        nodes[i] = resolve(doc, model->params[i].path);
    }
    for (size_t i = 0; i < np; i++) {
        double v = *model->params[i].ptr, v0 = *orig->params[i].ptr;
        if (v == v0) {
            continue;
        }
        if (!nodes[i]) {
            st = PW_FAIL(ctx, PW_EUNSUPPORTED,
                         "parameter %s changed but has no value in '%s' (a default): add it to "
                         "the source model first",
                         model->params[i].path, src);
            goto cleanup;
        }
        /* Several parameters can share one scalar (a YAML anchor or merge key); the shared
         * text can only take one value. */
        size_t k;
        for (k = 0; k < n_rep && rep[k].node != nodes[i]; k++) {
        }
        if (k < n_rep) {
            continue;
        }
        replacement *r = &rep[n_rep];
        r->node = nodes[i];
        r->value = v;
        r->param = i;
        shortest_text(v, r->text, sizeof r->text);
        if (!locate(text, len, pw_yaml_line(nodes[i]), pw_yaml_column(nodes[i]), &r->offset) ||
            (r->length = scalar_extent(text, len, r->offset, pw_yaml_scalar(nodes[i]))) == 0) {
            st = PW_FAIL_AT(ctx, PW_EUNSUPPORTED, src, pw_yaml_line(nodes[i]),
                            pw_yaml_column(nodes[i]), model->params[i].path,
                            "cannot locate the text of %s in the source", model->params[i].path);
            goto cleanup;
        }
        n_rep++;
    }
    for (size_t i = 0; i < np; i++) {
        for (size_t k = 0; k < n_rep; k++) {
            if (nodes[i] == rep[k].node && *model->params[i].ptr != rep[k].value) {
                st = PW_FAIL_AT(ctx, PW_EUNSUPPORTED, src, pw_yaml_line(rep[k].node),
                                pw_yaml_column(rep[k].node), model->params[i].path,
                                "parameters %s (%.10g) and %s (%.10g) share one YAML value "
                                "(anchor or merge key) but now differ; tie them (one factor) or "
                                "give each its own value in the source",
                                model->params[rep[k].param].path, rep[k].value,
                                model->params[i].path, *model->params[i].ptr);
                goto cleanup;
            }
        }
    }
    qsort(rep, n_rep, sizeof *rep, cmp_replacement);
    if (header) {
        const char *p = header;
        while (*p) {
            const char *nl = strchr(p, '\n');
            size_t n = nl ? (size_t)(nl - p) : strlen(p);
            fprintf(f, "#%s%.*s\n", n ? " " : "", (int)n, p);
            p += n + (nl ? 1 : 0);
        }
    }
    size_t pos = 0;
    for (size_t k = 0; k < n_rep; k++) {
        fwrite(text + pos, 1, rep[k].offset - pos, f);
        fputs(rep[k].text, f);
        pos = rep[k].offset + rep[k].length;
        /* Keep a trailing comment in its column: absorb or add padding (at least one space
         * stays between the value and the '#'). */
        size_t sp = 0;
        while (pos + sp < len && text[pos + sp] == ' ') {
            sp++;
        }
        if (sp > 0 && pos + sp < len && text[pos + sp] == '#') {
            size_t old_len = rep[k].length, new_len = strlen(rep[k].text);
            size_t pad = new_len > old_len ? (sp > new_len - old_len ? sp - (new_len - old_len) : 1)
                                           : sp + (old_len - new_len);
            fprintf(f, "%*s", (int)pad, "");
            pos += sp;
        }
    }
    fwrite(text + pos, 1, len - pos, f);
    if (ferror(f)) {
        st = PW_FAIL(ctx, PW_EIO, "write error");
    }
cleanup:
    pw_free(ctx, rep);
    pw_free(ctx, nodes);
    pw_yaml_destroy(doc);
    pw_model_destroy(orig);
    pw_free(ctx, text);
    return st;
}
