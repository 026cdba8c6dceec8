"""Design of the streaming flicker (pink/blue) IIR of crates/noise/src/stream.rs.

Fits the top NT first-order sections (x + a)/(x + b), x = 1 - z^-1, of an approximation of
(1 - z^-1)^(-1/2) -- i.e. |H|^2 = G (2 sin(theta/2))^-1 -- by least squares in dB on
theta in [pi 1e-7, pi], with a geometric lattice of PER_DECADE sections per decade continuing
below the fitted ones. Prints the constants PINK_A, PINK_B, PINK_LN_GAIN and LATTICE_RATIO
pasted into stream.rs. Needs numpy and scipy; not used at build or test time.

    python design_flicker.py [PER_DECADE]     (default 1.5)
"""
import sys

import numpy as np
from scipy.optimize import least_squares

PER_DECADE = float(sys.argv[1]) if len(sys.argv) > 1 else 1.5
R = 10 ** (1 / PER_DECADE)  # lattice ratio
NT = 8  # fitted sections
NL = 40  # lattice sections below them in the fit


def build(params):
    la, lb = params[:NT], params[NT:2 * NT]
    a, b = list(np.exp(la)), list(np.exp(lb))
    for j in range(1, NL + 1):
        a.append(np.exp(la[-1]) * R ** -j)
        b.append(np.exp(lb[-1]) * R ** -j)
    return np.array(a), np.array(b)


def log_h2(a, b, th):
    x = 1 - np.exp(-1j * th)
    return sum(np.log(np.abs((x + ai) / (x + bi)) ** 2) for ai, bi in zip(a, b))


th = np.pi * np.logspace(-7, 0, 3000)
target = -np.log(2 * np.sin(th / 2))


def residual(p):
    a, b = build(p[:-1])
    return (log_h2(a, b, th) - target - p[-1]) * 10 / np.log(10)


b0 = np.pi * R ** -np.arange(NT) * 0.5
a0 = b0 * R ** 0.5
fit = least_squares(residual, np.concatenate([np.log(a0), np.log(b0), [0.0]]),
                    xtol=1e-14, ftol=1e-14, gtol=1e-14)
print("max deviation (dB):", np.abs(residual(fit.x)).max())
print("PINK_A =", [float(v) for v in np.exp(fit.x[:NT])])
print("PINK_B =", [float(v) for v in np.exp(fit.x[NT:2 * NT])])
print("PINK_LN_GAIN =", float(fit.x[-1]))
print("LATTICE_RATIO =", R)
