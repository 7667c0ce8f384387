/*
 * polywear/core.h — context, status codes, error locations, allocator hooks.
 *
 * Every fallible polywear call takes a pw_context and returns a pw_status. On failure the
 * context keeps the last error: its code, a message, the library source file:line that raised
 * it and, for bad input, the data file, 1-based line and column and the field (column or key)
 * name. The library never prints, exits or aborts; diagnostics that are not errors (repairs,
 * warnings, progress) go to an optional message handler.
 *
 * A context is not thread-safe; use one per thread. Objects created with a context keep a
 * pointer to it and must be destroyed before it.
 */
#ifndef POLYWEAR_CORE_H
#define POLYWEAR_CORE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define PW_VERSION_MAJOR  0
#define PW_VERSION_MINOR  1
#define PW_VERSION_PATCH  0
#define PW_VERSION_STRING "0.1.0"

/* Status codes: one list generates the enum and the texts, so they cannot drift. The last
 * column is the sysexits(3) code a command-line front end should exit with. */
#define PW_STATUS_LIST(X)                                                                          \
    X(PW_OK, "success", 0)                                                                         \
    X(PW_EINVAL, "invalid argument", 64)                                                           \
    X(PW_ENOMEM, "out of memory", 70)                                                              \
    X(PW_ENOENT, "cannot open input", 66)                                                          \
    X(PW_EIO, "input/output error", 74)                                                            \
    X(PW_EDATA, "bad input data", 65)                                                              \
    X(PW_ECONFIG, "bad configuration", 78)                                                         \
    X(PW_ECREATE, "cannot create output", 73)                                                      \
    X(PW_ERANGE, "value out of range", 65)                                                         \
    X(PW_ECONVERGE, "no convergence", 70)                                                          \
    X(PW_EEXTERNAL, "third-party library failure", 70)                                             \
    X(PW_EUNSUPPORTED, "not supported", 69)                                                        \
    X(PW_EINTERNAL, "internal error", 70)

typedef enum {
#define PW_STATUS_ENUM_(name, text, exit_code) name,
    PW_STATUS_LIST(PW_STATUS_ENUM_)
#undef PW_STATUS_ENUM_
        PW_STATUS_COUNT_
} pw_status;

/* Human-readable text of a status code ("bad input data"). Never NULL. */
const char *pw_status_str(pw_status status);

/* sysexits(3) code for a status (0 ok, 64 usage, 65 data, 66 no input, 70 internal,
 * 73 cannot create, 74 I/O, 78 config). */
int pw_status_exit_code(pw_status status);

/* Library version "MAJOR.MINOR.PATCH". */
const char *pw_version(void);

typedef struct pw_context pw_context;

/* Severity of a non-error diagnostic sent to the message handler. */
typedef enum { PW_MSG_NOTE, PW_MSG_WARNING, PW_MSG_PROGRESS } pw_message_level;

/* Message handler: called by the library for notes (e.g. repairs made to input data),
 * warnings and progress. `text` is a complete sentence without trailing newline. */
typedef void (*pw_message_fn)(void *user, pw_message_level level, const char *text);

/* Allocator hooks (for allocation-failure injection in tests). All three or none. */
typedef struct {
    void *(*malloc_fn)(void *user, size_t size);
    void *(*realloc_fn)(void *user, void *ptr, size_t size);
    void (*free_fn)(void *user, void *ptr);
    void *user;
} pw_allocator;

/* Create a context with the C library allocator and no message handler. NULL if out of
 * memory. */
pw_context *pw_context_create(void);

/* Destroy a context. NULL is a no-op. */
void pw_context_destroy(pw_context *ctx);

/* Replace the allocator (NULL restores malloc/realloc/free). Objects must be freed with the
 * allocator that made them: set it before creating anything. */
void pw_context_set_allocator(pw_context *ctx, const pw_allocator *allocator);

/* Install a message handler (NULL: messages are dropped). */
void pw_context_set_message_handler(pw_context *ctx, pw_message_fn fn, void *user);

/* Last error. pw_context_status() is PW_OK when no error has been recorded since the last
 * pw_context_clear(). The message is the bare text ("non-numeric value 'x' in column
 * acc_z"); pw_context_format_error() adds the location. */
pw_status pw_context_status(const pw_context *ctx);
const char *pw_context_message(const pw_context *ctx);

/* Data location of the last error: file ("" if none), line and column (1-based, 0 if
 * unknown) and field name ("" if none). */
const char *pw_context_data_file(const pw_context *ctx);
size_t pw_context_data_line(const pw_context *ctx);
size_t pw_context_data_column(const pw_context *ctx);
const char *pw_context_data_field(const pw_context *ctx);

/* Library source location (file:line) that raised the last error, for bug reports. */
const char *pw_context_source_file(const pw_context *ctx);
int pw_context_source_line(const pw_context *ctx);

/* Write "FILE:LINE:COL: error: MESSAGE" (location parts omitted when unknown) into buf of
 * size `size` (always NUL-terminated when size > 0). Returns the length it wanted. */
size_t pw_context_format_error(const pw_context *ctx, char *buf, size_t size);

/* Record an error from user code called by the library (a stream consumer, a window
 * callback), so that the caller sees it as the library's own: code, message (printf format)
 * and, when data_file is not NULL, the data file it concerns (no line or column). Returns
 * code, so a callback can `return pw_context_set_error(ctx, PW_EDATA, NULL, "...")`. */
pw_status pw_context_set_error(pw_context *ctx, pw_status code, const char *data_file,
                               const char *fmt, ...)
#if defined(__GNUC__) || defined(__clang__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* Forget the last error. */
void pw_context_clear(pw_context *ctx);

#ifdef __cplusplus
}
#endif

#endif /* POLYWEAR_CORE_H */
