#!/usr/bin/python3
"""Reference linearised Hertz normal stiffness k = 3N/(2 delta) for test_model.c.

Independent of the C code: scipy's complete elliptic integrals (scipy.special.ellipk/ellipe
take the parameter m = e^2) and brentq for the eccentricity. Hertz (Johnson, Contact
Mechanics, 1985, eqs. 3.63-3.66; docs/contact.md, "Hertz normal contact"):
  A = 1/(2 R_w), B = (1/R'_w + 1/R'_r)/2, B/A = (E(e)/g^2 - K(e))/(K(e) - E(e)), g = b/a,
  a^3 = 3 N E(e) / (2 pi g^2 (A+B) E*), E* = E/(2(1-nu^2)), delta = 3 N K(e)/(2 pi a E*).
Run: /usr/bin/python3 tests/model/hertz_reference.py > tests/model/hertz_reference.csv
"""
import math
import sys

from scipy.optimize import brentq
from scipy.special import ellipe, ellipk


def hertz_k(rw, wheel_curv, rail_r, load, young, nu):
    A = 1.0 / (2.0 * rw)
    B = 0.5 * (wheel_curv + 1.0 / rail_r)
    lo, hi = min(A, B), max(A, B)
    ratio = hi / lo
    if abs(ratio - 1.0) < 1e-14:
        g, K, E = 1.0, math.pi / 2, math.pi / 2
    else:
        def f(g):
            m = 1.0 - g * g
            return (ellipe(m) / g**2 - ellipk(m)) / (ellipk(m) - ellipe(m)) - ratio
        g = brentq(f, 1e-6, 1.0 - 1e-12, xtol=1e-16, rtol=1e-15, maxiter=500)
        K, E = ellipk(1.0 - g * g), ellipe(1.0 - g * g)
    Es = young / (2.0 * (1.0 - nu * nu))
    a = (3.0 * load * E / (2.0 * math.pi * g * g * (A + B) * Es)) ** (1.0 / 3.0)
    delta = 3.0 * load * K / (2.0 * math.pi * a * Es)
    return 1.5 * load / delta


cases = [
    # wheel radius, wheel transverse curvature, rail crown radius, load, E, nu
    (0.365, 0.0, 0.3, 45110.6, 2.1e11, 0.28),
    (0.46, 0.0, 0.3, 85000.0, 2.1e11, 0.3),
    (0.365, 1.0 / 0.5, 0.3, 30123.4, 2.06e11, 0.27),
    (0.43, -1.0 / 0.6, 0.08, 61234.5, 2.1e11, 0.28),
    (0.3, 0.0, 1.2, 12345.6, 2.0e11, 0.29),
]
w = sys.stdout
w.write("wheel_radius_m,wheel_transverse_curvature_1pm,rail_transverse_radius_m,load_n,"
        "young_modulus_pa,poisson_ratio,stiffness_n_per_m\n")
for c in cases:
    w.write(",".join("%.17g" % v for v in c) + ",%.17g\n" % hertz_k(*c))
