/*
 * periodic_spline.c — the periodic cubic interpolating spline on a uniform grid of one period
 * 2π: the C² closed curve through the knot values, with value, slope and curvature at any
 * angle. The simulation interpolates wheel profiles and track grids with it (lib/dynamics).
 *
 * On the grid θ_k = kh, h = 2π/n, the piece on [θ_k, θ_{k+1}] with t = (θ − θ_k)/h, s = 1 − t
 * is  S = s y_k + t y_{k+1} + (h²/6) ((s³ − s) m_k + (t³ − t) m_{k+1}),  m_k = S''(θ_k); the
 * continuity of S' at every knot gives the cyclic tridiagonal system
 * m_{k−1} + 4 m_k + m_{k+1} = 6 (y_{k−1} − 2 y_k + y_{k+1}) / h² (de Boor, A Practical Guide to
 * Splines, 1978, ch. IV). It is solved by the Thomas algorithm with the Sherman–Morrison
 * correction for the two corner entries (Press et al., Numerical Recipes, §2.7 "cyclic
 * tridiagonal systems"). The matrix is strictly diagonally dominant, so no pivoting is needed.
 * The closed curve is C² across 0/2π by construction, so an integrator sees a smooth
 * excitation. The arithmetic is fixed: every simulated output, and the committed sample
 * campaign, depend on it bit for bit.
 */
#include "signal_impl.h"

#include <math.h>
#include <string.h>

pw_status pw_periodic_spline_fit(pw_context *ctx, const double *y, size_t n, double *m,
                                 double *work)
{
    if (!y || !m || !work) {
        return PW_FAIL(ctx, PW_EINVAL,
                       "periodic spline: NULL knot, second-derivative or work "
                       "array");
    }
    if (n < 3) {
        return PW_FAIL(ctx, PW_EINVAL, "periodic spline: %zu knots (need at least 3)", n);
    }
    const double h = 2.0 * PW_PI / (double)n;
    double *gam = work, *z = work + n;
    double *rhs = m;
    for (size_t k = 0; k < n; k++) {
        double ym = y[(k + n - 1) % n], yp = y[(k + 1) % n];
        rhs[k] = 6.0 * (ym - 2.0 * y[k] + yp) / (h * h);
    }
    /* Sherman–Morrison: A = T + u v^T with T tridiagonal of diagonal (4 - g, 4, ..., 4,
     * 4 - 1/g), g = -4, u = (g, 0, ..., 0, 1), v = (1, 0, ..., 0, 1/g). */
    const double g = -4.0;
    double bet;
    /* Thomas on T for the right-hand side (in place in m) and for u (in z). */
    for (int pass = 0; pass < 2; pass++) {
        double *x = pass == 0 ? m : z;
        if (pass == 1) {
            memset(z, 0, n * sizeof *z);
            z[0] = g;
            z[n - 1] = 1.0;
        }
        bet = 4.0 - g;
        x[0] /= bet;
        for (size_t k = 1; k < n; k++) {
            gam[k] = 1.0 / bet;
            bet = (k == n - 1 ? 4.0 - 1.0 / g : 4.0) - gam[k];
            x[k] = (x[k] - x[k - 1]) / bet;
        }
        for (size_t k = n - 1; k-- > 0;) {
            x[k] -= gam[k + 1] * x[k + 1];
        }
    }
    double fact = (m[0] + m[n - 1] / g) / (1.0 + z[0] + z[n - 1] / g);
    for (size_t k = 0; k < n; k++) {
        m[k] -= fact * z[k];
    }
    return PW_OK;
}

/* floor(u) mod n in [0, n) for the integer-valued fl = floor(u), |fl| < 2^52: the interval of
 * the periodic grid. The callers pass the unreduced angle (it grows with the distance run),
 * so this is the mathematical modulo of a large integer. Two integer divisions per call
 * were 3.5 % of a simulation's time (docs/dynamics.md "Performance"); a power-of-two n takes
 * a mask, any other n one division by an estimate of the quotient and at most a few
 * corrections. Either gives exactly the remainder that (long)fl % n (+ n if negative) gave. */
static size_t grid_index(double fl, size_t n)
{
    const long L = (long)fl, nn = (long)n;
    if ((n & (n - 1)) == 0) {
        return (size_t)(L & (nn - 1)); /* two's complement: the non-negative remainder */
    }
    long k = L - nn * (long)(fl / (double)n); /* |quotient error| <= 1 for |fl| < 2^52 */
    while (k < 0) {
        k += nn;
    }
    while (k >= nn) {
        k -= nn;
    }
    return (size_t)k;
}

double pw_periodic_spline_eval(const double *y, const double *m, size_t n, double theta)
{
    double h = 2.0 * PW_PI / (double)n;
    double u = theta / h;
    double fl = floor(u);
    double t = u - fl;
    size_t k0 = grid_index(fl, n), k1 = k0 + 1 == n ? 0 : k0 + 1;
    double s = 1.0 - t;
    return s * y[k0] + t * y[k1] +
           h * h / 6.0 * ((s * s * s - s) * m[k0] + (t * t * t - t) * m[k1]);
}

double pw_periodic_spline_eval_d(const double *y, const double *m, size_t n, double theta,
                                 double *dy)
{
    double h = 2.0 * PW_PI / (double)n;
    double u = theta / h;
    double fl = floor(u);
    double t = u - fl;
    size_t k0 = grid_index(fl, n), k1 = k0 + 1 == n ? 0 : k0 + 1;
    double s = 1.0 - t;
    /* d/dtheta of the piece below: (1/h) d/dt, with ds/dt = -1. */
    *dy =
        (y[k1] - y[k0]) / h + h / 6.0 * ((3.0 * t * t - 1.0) * m[k1] - (3.0 * s * s - 1.0) * m[k0]);
    return s * y[k0] + t * y[k1] +
           h * h / 6.0 * ((s * s * s - s) * m[k0] + (t * t * t - t) * m[k1]);
}

double pw_periodic_spline_eval_d2(const double *y, const double *m, size_t n, double theta,
                                  double *dy, double *d2y)
{
    double h = 2.0 * PW_PI / (double)n;
    double u = theta / h;
    double fl = floor(u);
    double t = u - fl;
    size_t k0 = grid_index(fl, n), k1 = k0 + 1 == n ? 0 : k0 + 1;
    double s = 1.0 - t;
    *dy =
        (y[k1] - y[k0]) / h + h / 6.0 * ((3.0 * t * t - 1.0) * m[k1] - (3.0 * s * s - 1.0) * m[k0]);
    /* The second derivative is linear between the knot values m (the spline's definition). */
    *d2y = s * m[k0] + t * m[k1];
    return s * y[k0] + t * y[k1] +
           h * h / 6.0 * ((s * s * s - s) * m[k0] + (t * t * t - t) * m[k1]);
}
