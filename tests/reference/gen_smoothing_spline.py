#!/usr/bin/python3
"""Reference data for tests/signal/suite_harmonics.c: the periodic cubic smoothing spline and the
periodic cubic interpolating spline on a uniform grid, computed without Fourier methods.

Run from the repository root:  /usr/bin/python3 tests/reference/gen_smoothing_spline.py
(numpy and scipy: scripts/install-deps --bench). Writes

  tests/reference/harmonics/smoothing_spline.csv
      case,n,lambda_rad4,k,theta_rad,y,s_knot,theta_mid_rad,s_mid
      For each case (grid of n points theta_k = 2 pi k / n, data y_k) and each lambda [rad^4]:
      the minimiser s of
          J(s) = (1/n) sum_k (y_k - s(theta_k))^2 + (lambda / 2 pi) int_0^{2 pi} s''(theta)^2 dtheta
      over the periodic cubic splines with knots theta_k, at the knots (s_knot) and inside each
      interval at theta_mid = (k + 0.37) h (s_mid).
  tests/reference/harmonics/periodic_spline.csv
      case,n,k,y,theta_rad,value,slope,curvature
      The periodic cubic interpolating spline through y (scipy.interpolate.CubicSpline,
      bc_type='periodic'), evaluated at one point per row: theta (any real: some rows lie a few
      periods away from [0, 2 pi) to exercise the periodic reduction).

Independence from the C implementation (which filters the DFT with the exact discrete gain):
the smoothing problem is solved here in the space of the periodic cubic B-splines B_j (scipy's
BSpline for the cardinal cubic B-spline and its second derivative), with the design matrix
A_kj = B_j(theta_k), the penalty Gram matrix Omega_ij = int B_i'' B_j'' by Gauss-Legendre
quadrature on every knot interval (exact: B'' is linear on each interval), and a dense
numpy.linalg.solve of the normal equations (A^T A / n + lambda / (2 pi) Omega) c = A^T y / n.
"""
import os

import numpy as np
import scipy
from scipy.interpolate import BSpline, CubicSpline

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "harmonics")

# The cardinal cubic B-spline on the integer knots -2..2 and its second derivative.
CARD = BSpline.basis_element(np.arange(-2.0, 3.0), extrapolate=False)
CARD2 = CARD.derivative(2)


def wrapped(x, n):
    """x (in units of the knot spacing) moved into [-n/2, n/2): the periodic distance."""
    return (x + n / 2.0) % n - n / 2.0


def card(f, x):
    v = f(x)
    return np.where(np.isnan(v), 0.0, v)


def basis(theta, n):
    """Matrix B[p, j] = B_j(theta_p) of the n periodic cubic B-splines centred on the knots."""
    h = 2.0 * np.pi / n
    x = theta[:, None] / h - np.arange(n)[None, :]
    return card(CARD, wrapped(x, n))


def penalty(n):
    """Omega_ij = int_0^{2 pi} B_i''(theta) B_j''(theta) dtheta by 4-point Gauss-Legendre per
    interval (B'' is linear on each interval, so 2 points would already be exact)."""
    h = 2.0 * np.pi / n
    g, w = np.polynomial.legendre.leggauss(4)
    om = np.zeros((n, n))
    for k in range(n):
        th = (k + 0.5 * (g + 1.0)) * h  # quadrature points on [theta_k, theta_k+1]
        x = th[:, None] / h - np.arange(n)[None, :]
        d2 = card(CARD2, wrapped(x, n)) / h**2  # d^2/dtheta^2 = (1/h^2) d^2/dx^2
        om += d2.T @ (d2 * (0.5 * h * w)[:, None])
    return om


def smoothing_spline(y, lam):
    n = len(y)
    theta = 2.0 * np.pi * np.arange(n) / n
    a = basis(theta, n)
    lhs = a.T @ a / n + lam / (2.0 * np.pi) * penalty(n)
    c = np.linalg.solve(lhs, a.T @ y / n)
    h = 2.0 * np.pi / n
    mid = (np.arange(n) + 0.37) * h
    return theta, a @ c, mid, basis(mid, n) @ c


def profile(n, rng):
    """High-entropy test profile [m]: a few wheel orders plus a broad-band roughness."""
    theta = 2.0 * np.pi * np.arange(n) / n
    y = 4.56e-6 + 37.1e-6 * np.cos(4 * theta - 1.234) + 87.3e-6 * np.cos(9 * theta + 2.1)
    y += 12.3e-6 * np.cos(theta - 0.3)
    y += 3.7e-6 * rng.standard_normal(n)
    return y


def main():
    os.makedirs(OUT, exist_ok=True)
    rng = np.random.RandomState(2385)
    cases = {"n64": profile(64, rng), "n45": profile(45, rng), "n128": profile(128, rng)}
    lambdas = [0.0, 3.7e-7, 2.385e-4, 1.0 / 6.0**4, 1.713e-2]
    rows = []
    for name, y in cases.items():
        n = len(y)
        for lam in lambdas:
            theta, s, mid, smid = smoothing_spline(y, lam)
            for k in range(n):
                rows.append(f"{name},{n},{lam:.17g},{k},{theta[k]:.17g},{y[k]:.17g},"
                            f"{s[k]:.17g},{mid[k]:.17g},{smid[k]:.17g}")
    with open(os.path.join(OUT, "smoothing_spline.csv"), "w") as f:
        f.write("case,n,lambda_rad4,k,theta_rad,y,s_knot,theta_mid_rad,s_mid\n")
        f.write("\n".join(rows) + "\n")

    rows = []
    fracs = [0.0, 0.29, 0.5, 0.83, 0.999]
    periods = [0, 0, 3, -2, 17]
    for name, y in cases.items():
        n = len(y)
        h = 2.0 * np.pi / n
        knots = np.arange(n + 1) * h
        cs = CubicSpline(knots, np.append(y, y[0]), bc_type="periodic", extrapolate="periodic")
        for k in range(n):
            th = (k + fracs[k % len(fracs)]) * h + 2.0 * np.pi * periods[(k // 5) % len(periods)]
            rows.append(f"{name},{n},{k},{y[k]:.17g},{th:.17g},{float(cs(th)):.17g},"
                        f"{float(cs(th, 1)):.17g},{float(cs(th, 2)):.17g}")
    with open(os.path.join(OUT, "periodic_spline.csv"), "w") as f:
        f.write("case,n,k,y,theta_rad,value,slope,curvature\n")
        f.write("\n".join(rows) + "\n")
    print(f"wrote {OUT} (numpy {np.__version__}, scipy {scipy.__version__})")


if __name__ == "__main__":
    main()
