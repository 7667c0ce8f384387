/*
 * irfft.c — real inverse FFT as a harmonic synthesiser: the sum of harmonics with given
 * coefficients on a uniform periodic grid, in O(n log n).
 *
 * A layout adapter over the periodic-profile core (harmonics.c): the interleaved coefficients
 * c[2k] = a_k, c[2k+1] = b_k of the convention a_k cos + b_k sin go to pw_harmonics_inverse with
 * stride 2, on the core's FFTW plan. This is where the dynamics module's track generator
 * (lib/dynamics/track.c) meets FFTW without seeing it: FFTW stays inside lib/signal.
 */
#include "signal_impl.h"

struct pw_irfft {
    pw_context *ctx;
    pw_harmonics *core;
};

pw_status pw_irfft_create(pw_context *ctx, size_t n, pw_irfft **out)
{
    if (!out) {
        return PW_FAIL(ctx, PW_EINVAL, "NULL output pointer");
    }
    *out = NULL;
    if (n < 2 || n > ((size_t)1 << 30)) {
        return PW_FAIL(ctx, PW_EINVAL, "irfft length %zu: must be in [2, 2^30]", n);
    }
    pw_irfft *p = pw_calloc(ctx, 1, sizeof *p);
    if (!p) {
        return PW_ENOMEM;
    }
    p->ctx = ctx;
    pw_status st = pw_harmonics_create(ctx, n, &p->core);
    if (st != PW_OK) {
        pw_free(ctx, p);
        return st;
    }
    *out = p;
    return PW_OK;
}

size_t pw_irfft_size(const pw_irfft *p)
{
    return p ? pw_harmonics_size(p->core) : 0;
}

void pw_irfft_execute(pw_irfft *p, const double *c, double *x)
{
    pw_harmonics_inverse_strided_(p->core, c, c + 1, 2, pw_harmonics_size(p->core) / 2, x);
}

pw_status pw_irfft_once(pw_context *ctx, size_t n, const double *c, double *x)
{
    pw_irfft *p = NULL;
    pw_status st = pw_irfft_create(ctx, n, &p);
    if (st != PW_OK) {
        return st;
    }
    pw_irfft_execute(p, c, x);
    pw_irfft_destroy(p);
    return PW_OK;
}

void pw_irfft_destroy(pw_irfft *p)
{
    if (!p) {
        return;
    }
    pw_harmonics_destroy(p->core);
    pw_free(p->ctx, p);
}
