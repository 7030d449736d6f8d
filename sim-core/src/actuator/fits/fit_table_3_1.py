#!/usr/bin/env python3
"""Fits behind sim_core::actuator::electromagnet (run once; numbers copied into the Rust code).

1. k of f = k i^2 / w0^2 (eq 3.1 at the 1 mm test gap) by least squares on Table 3.1's
   "Electromagnet Force" column (absolute residuals). The Rust test
   `table_3_1_k_least_squares` repeats this fit.
2. The transmission eta(i) = eta_inf + (eta_0 - eta_inf) / (1 + exp((i - i_h) / s)) of the
   force reaching the blade (Table 3.1 "Force at MR Patch Side"), least squares on the
   relative error of eta(i) * k i^2 / w0^2 against the load-cell column for i >= 1 A
   (the 0.5 A row, 0.10 N, is at the load cell's resolution and not used).
"""
import numpy as np
from scipy.optimize import least_squares

i = np.array([5, 4.5, 4, 3.5, 3, 2.5, 2, 1.5, 1, 0.5])
ft = np.array([6.91, 5.73, 4.52, 3.43, 2.58, 1.87, 1.29, 0.78, 0.34, 0.10])
fe = np.array([10.71, 8.70, 6.89, 5.28, 3.88, 2.69, 1.71, 0.96, 0.43, 0.12])
w0 = 1e-3
x = i**2 / w0**2
k = (x @ fe) / (x @ x)
print("k =", k, "N m^2/A^2; residuals % =", np.round((k * x - fe) / fe * 100, 2))


def eta(p, cur):
    e0, einf, ih, s = p
    return einf + (e0 - einf) / (1 + np.exp((cur - ih) / s))


m = i >= 1


def res(p):
    return ((eta(p, i) * k * x - ft) / ft)[m]


r = least_squares(res, [0.81, 0.655, 2.1, 0.35], bounds=([0, 0, 0.1, 0.05], [1, 1, 5, 2]))
print("eta_0, eta_inf, i_h, s =", r.x)
print("transmitted residuals % =", np.round((eta(r.x, i) * k * x - ft) / ft * 100, 2))
