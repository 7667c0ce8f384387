/*
 * context.c — pw_context: last error with locations, message handler, allocator hooks.
 */
#include "pw_internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PW_MSG_MAX   1024
#define PW_PATH_MAX  1024
#define PW_FIELD_MAX 256

struct pw_context {
    pw_status status;
    char message[PW_MSG_MAX];
    char data_file[PW_PATH_MAX];
    size_t data_line;
    size_t data_column;
    char field[PW_FIELD_MAX];
    const char *src_file;
    int src_line;
    pw_message_fn msg_fn;
    void *msg_user;
    pw_allocator alloc;
    int has_alloc;
};

static const char *const status_texts[] = {
#define PW_STATUS_TEXT_(name, text, exit_code) text,
    PW_STATUS_LIST(PW_STATUS_TEXT_)
#undef PW_STATUS_TEXT_
};

static const int status_exits[] = {
#define PW_STATUS_EXIT_(name, text, exit_code) exit_code,
    PW_STATUS_LIST(PW_STATUS_EXIT_)
#undef PW_STATUS_EXIT_
};

const char *pw_status_str(pw_status status)
{
    if ((int)status < 0 || status >= PW_STATUS_COUNT_) {
        return "unknown status";
    }
    return status_texts[status];
}

int pw_status_exit_code(pw_status status)
{
    if ((int)status < 0 || status >= PW_STATUS_COUNT_) {
        return 70;
    }
    return status_exits[status];
}

const char *pw_version(void)
{
    return PW_VERSION_STRING;
}

pw_context *pw_context_create(void)
{
    pw_context *ctx = calloc(1, sizeof *ctx);
    return ctx;
}

void pw_context_destroy(pw_context *ctx)
{
    free(ctx);
}

void pw_context_set_allocator(pw_context *ctx, const pw_allocator *allocator)
{
    if (allocator && allocator->malloc_fn && allocator->realloc_fn && allocator->free_fn) {
        ctx->alloc = *allocator;
        ctx->has_alloc = 1;
    } else {
        ctx->has_alloc = 0;
    }
}

void pw_context_set_message_handler(pw_context *ctx, pw_message_fn fn, void *user)
{
    ctx->msg_fn = fn;
    ctx->msg_user = user;
}

static void copy_str(char *dst, size_t size, const char *src)
{
    if (!src) {
        dst[0] = '\0';
        return;
    }
    size_t n = strlen(src);
    if (n >= size) {
        n = size - 1;
    }
    memcpy(dst, src, n);
    dst[n] = '\0';
}

pw_status pw_error_set(pw_context *ctx, pw_status code, const char *src_file, int src_line,
                       const char *data_file, size_t line, size_t column, const char *field,
                       const char *fmt, ...)
{
    if (!ctx) {
        return code;
    }
    /* The data file/field may alias the old context strings; copy via temporaries. */
    char tmp_file[PW_PATH_MAX];
    char tmp_field[PW_FIELD_MAX];
    copy_str(tmp_file, sizeof tmp_file, data_file);
    copy_str(tmp_field, sizeof tmp_field, field);
    ctx->status = code;
    ctx->src_file = src_file;
    ctx->src_line = src_line;
    memcpy(ctx->data_file, tmp_file, sizeof tmp_file);
    memcpy(ctx->field, tmp_field, sizeof tmp_field);
    ctx->data_line = line;
    ctx->data_column = column;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(ctx->message, sizeof ctx->message, fmt, ap);
    va_end(ap);
    return code;
}

pw_status pw_context_set_error(pw_context *ctx, pw_status code, const char *data_file,
                               const char *fmt, ...)
{
    if (!ctx) {
        return code;
    }
    char text[PW_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    return pw_error_set(ctx, code, NULL, 0, data_file, 0, 0, NULL, "%s", text);
}

pw_context *pw_context_create_child(const pw_context *parent)
{
    pw_context *ctx = pw_context_create();
    if (ctx) {
        ctx->msg_fn = parent->msg_fn;
        ctx->msg_user = parent->msg_user;
    }
    return ctx;
}

void pw_context_copy_error(pw_context *dst, const pw_context *src)
{
    if (dst == src) {
        return;
    }
    dst->status = src->status;
    memcpy(dst->message, src->message, sizeof dst->message);
    memcpy(dst->data_file, src->data_file, sizeof dst->data_file);
    memcpy(dst->field, src->field, sizeof dst->field);
    dst->data_line = src->data_line;
    dst->data_column = src->data_column;
    dst->src_file = src->src_file;
    dst->src_line = src->src_line;
}

void pw_message(pw_context *ctx, pw_message_level level, const char *fmt, ...)
{
    if (!ctx || !ctx->msg_fn) {
        return;
    }
    char text[PW_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    ctx->msg_fn(ctx->msg_user, level, text);
}

pw_status pw_context_status(const pw_context *ctx)
{
    return ctx->status;
}

const char *pw_context_message(const pw_context *ctx)
{
    return ctx->message;
}

const char *pw_context_data_file(const pw_context *ctx)
{
    return ctx->data_file;
}

size_t pw_context_data_line(const pw_context *ctx)
{
    return ctx->data_line;
}

size_t pw_context_data_column(const pw_context *ctx)
{
    return ctx->data_column;
}

const char *pw_context_data_field(const pw_context *ctx)
{
    return ctx->field;
}

const char *pw_context_source_file(const pw_context *ctx)
{
    return ctx->src_file ? ctx->src_file : "";
}

int pw_context_source_line(const pw_context *ctx)
{
    return ctx->src_line;
}

size_t pw_context_format_error(const pw_context *ctx, char *buf, size_t size)
{
    char loc[PW_PATH_MAX + 64];
    loc[0] = '\0';
    if (ctx->data_file[0]) {
        if (ctx->data_line && ctx->data_column) {
            snprintf(loc, sizeof loc, "%s:%zu:%zu: ", ctx->data_file, ctx->data_line,
                     ctx->data_column);
        } else if (ctx->data_line) {
            snprintf(loc, sizeof loc, "%s:%zu: ", ctx->data_file, ctx->data_line);
        } else {
            snprintf(loc, sizeof loc, "%s: ", ctx->data_file);
        }
    }
    int n = snprintf(buf, size, "%serror: %s", loc,
                     ctx->message[0] ? ctx->message : pw_status_str(ctx->status));
    return n < 0 ? 0 : (size_t)n;
}

void pw_context_clear(pw_context *ctx)
{
    ctx->status = PW_OK;
    ctx->message[0] = '\0';
    ctx->data_file[0] = '\0';
    ctx->field[0] = '\0';
    ctx->data_line = 0;
    ctx->data_column = 0;
    ctx->src_file = NULL;
    ctx->src_line = 0;
}

void *pw_alloc(pw_context *ctx, size_t size)
{
    if (size == 0) {
        size = 1;
    }
    void *p = ctx->has_alloc ? ctx->alloc.malloc_fn(ctx->alloc.user, size) : malloc(size);
    if (!p) {
        PW_FAIL(ctx, PW_ENOMEM, "out of memory (%zu bytes)", size);
    }
    return p;
}

void *pw_calloc(pw_context *ctx, size_t n, size_t size)
{
    if (size != 0 && n > (size_t)-1 / size) {
        PW_FAIL(ctx, PW_ENOMEM, "allocation size overflow (%zu x %zu bytes)", n, size);
        return NULL;
    }
    void *p = pw_alloc(ctx, n * size);
    if (p) {
        memset(p, 0, n * size == 0 ? 1 : n * size);
    }
    return p;
}

void *pw_realloc(pw_context *ctx, void *ptr, size_t size)
{
    if (size == 0) {
        size = 1;
    }
    void *p =
        ctx->has_alloc ? ctx->alloc.realloc_fn(ctx->alloc.user, ptr, size) : realloc(ptr, size);
    if (!p) {
        PW_FAIL(ctx, PW_ENOMEM, "out of memory (%zu bytes)", size);
    }
    return p;
}

void pw_free(pw_context *ctx, void *ptr)
{
    if (!ptr) {
        return;
    }
    if (ctx->has_alloc) {
        ctx->alloc.free_fn(ctx->alloc.user, ptr);
    } else {
        free(ptr);
    }
}

char *pw_strdup(pw_context *ctx, const char *s)
{
    size_t n = strlen(s) + 1;
    char *p = pw_alloc(ctx, n);
    if (p) {
        memcpy(p, s, n);
    }
    return p;
}
