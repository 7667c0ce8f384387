/*
 * pw_check.h — the tiny check framework of the polywear test programs.
 *
 * PW_CHECK(cond, fmt, ...) and PW_CHECK_TOL(got, ref, rtol, atol, fmt, ...) print one line per
 * failed check with file:line and count failures. PW_CHECK_TOL passes iff got and ref are
 * finite and |got - ref| <= rtol*|ref| + atol with finite tolerances rtol, atol >= 0; the only
 * non-finite pass is an infinite ref matched by the same infinity (ref = INFINITY states the
 * expectation). A NaN never passes PW_CHECK_TOL, not even against a NaN ref: a test that
 * expects NaN says so with PW_CHECK_NAN(got, fmt, ...). A test program returns
 * pw_check_summary(name) from main, which fails when no check was made.
 */
#ifndef PW_CHECK_H
#define PW_CHECK_H

#include <math.h>
#include <stdio.h>

static int pw_check_failures_ = 0;
static int pw_check_count_ = 0;

static inline int pw_check_tol_ok_(double got, double ref, double rtol, double atol)
{
    /* A tolerance that is negative, NaN or infinite accepts nothing (or everything): refuse. */
    if (!(rtol >= 0 && atol >= 0 && isfinite(rtol) && isfinite(atol))) {
        return 0;
    }
    if (isnan(got) || isnan(ref)) {
        return 0;
    }
    if (isinf(ref)) {
        return got == ref;
    }
    if (isinf(got)) {
        return 0;
    }
    return fabs(got - ref) <= rtol * fabs(ref) + atol;
}

#define PW_CHECK(cond, ...)                                                                        \
    do {                                                                                           \
        pw_check_count_++;                                                                         \
        if (!(cond)) {                                                                             \
            pw_check_failures_++;                                                                  \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond);               \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fputc('\n', stderr);                                                                   \
        }                                                                                          \
    } while (0)

#define PW_CHECK_TOL(got, ref, rtol, atol, ...)                                                    \
    do {                                                                                           \
        double pw_got_ = (got), pw_ref_ = (ref);                                                   \
        pw_check_count_++;                                                                         \
        if (!pw_check_tol_ok_(pw_got_, pw_ref_, (rtol), (atol))) {                                 \
            pw_check_failures_++;                                                                  \
            fprintf(stderr,                                                                        \
                    "%s:%d: got %.17g, want %.17g (rtol %g, atol %g, diff %.3g): ", __FILE__,      \
                    __LINE__, pw_got_, pw_ref_, (double)(rtol), (double)(atol),                    \
                    fabs(pw_got_ - pw_ref_));                                                      \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fputc('\n', stderr);                                                                   \
        }                                                                                          \
    } while (0)

/* The value is expected to be NaN (e.g. an undefined ratio the API documents as NaN). */
#define PW_CHECK_NAN(got, ...)                                                                     \
    do {                                                                                           \
        double pw_got_ = (got);                                                                    \
        pw_check_count_++;                                                                         \
        if (!isnan(pw_got_)) {                                                                     \
            pw_check_failures_++;                                                                  \
            fprintf(stderr, "%s:%d: got %.17g, want NaN: ", __FILE__, __LINE__, pw_got_);          \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fputc('\n', stderr);                                                                   \
        }                                                                                          \
    } while (0)

static inline int pw_check_summary(const char *name)
{
    fprintf(stderr, "%s: %d checks, %d failed\n", name, pw_check_count_, pw_check_failures_);
    if (pw_check_count_ == 0) {
        fprintf(stderr, "%s: no check was made\n", name);
        return 1;
    }
    return pw_check_failures_ ? 1 : 0;
}

#endif
