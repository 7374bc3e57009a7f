#!/usr/bin/python3
"""Reference vectors for the GP engine's tests, from independent implementations.

Run with Debian's interpreter (python3-sklearn, python3-scipy):
    /usr/bin/python3 tests/data/make_gp_reference.py tests/data
writes
    gp_sklearn_reference.txt : posterior mean, std and log marginal likelihood of scikit-learn's
                               GaussianProcessRegressor at fixed hyperparameters (optimizer=None,
                               normalize_y=True, noise as `alpha`), Matern 1/2, 3/2, 5/2 and RBF;
                               the latent transform T = D expm(S) enters as inputs X T^T with unit
                               lengthscale (expm from scipy).
    sobol_reference.txt      : scipy.stats.qmc.Sobol(scramble=False) points (Joe-Kuo 6.21201) and
                               scipy's centered L2 discrepancy of one point set.
"""
import sys

import numpy as np
import scipy.linalg
from scipy.stats import qmc
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, Matern

NU = {"matern12": 0.5, "matern32": 1.5, "matern52": 2.5}


def fmt(values):
    return " ".join(repr(float(v)) for v in np.ravel(values))


def case(out, name, radial, transform, d, n, q, outputscale, lengthscales, skew, noise, seed):
    rng = np.random.default_rng(seed)
    X = rng.uniform(size=(n, d))
    Xs = rng.uniform(size=(q, d))
    y = np.sin(6.0 * X[:, 0]) + X.sum(axis=1) ** 2 + 0.1 * rng.standard_normal(n) + 3.0
    ls = np.asarray(lengthscales, dtype=float)
    if transform == "latent":
        S = np.zeros((d, d))
        k = 0
        for i in range(d):
            for j in range(i + 1, d):
                S[i, j], S[j, i] = skew[k], -skew[k]
                k += 1
        T = np.diag(1.0 / ls) @ scipy.linalg.expm(S)
        Xk, Xsk, base_ls = X @ T.T, Xs @ T.T, 1.0
    else:
        Xk, Xsk = X, Xs
        base_ls = ls if transform == "ard" else float(ls[0])
    if radial == "rbf":
        radial_kernel = RBF(length_scale=base_ls, length_scale_bounds="fixed")
    else:
        radial_kernel = Matern(length_scale=base_ls, length_scale_bounds="fixed", nu=NU[radial])
    kernel = ConstantKernel(outputscale, constant_value_bounds="fixed") * radial_kernel
    gpr = GaussianProcessRegressor(kernel=kernel, alpha=noise, optimizer=None, normalize_y=True)
    gpr.fit(Xk, y)
    mean, std = gpr.predict(Xsk, return_std=True)
    lml = gpr.log_marginal_likelihood_value_
    out.write(f"case {name} {radial} {transform} {d} {n} {q}\n")
    out.write(f"outputscale {fmt([outputscale])}\n")
    out.write(f"lengthscales {fmt(ls)}\n")
    out.write(f"skew {fmt(skew)}\n")
    out.write(f"noise {fmt([noise])}\n")
    out.write(f"X {fmt(X)}\n")
    out.write(f"y {fmt(y)}\n")
    out.write(f"Xs {fmt(Xs)}\n")
    out.write(f"mean {fmt(mean)}\n")
    out.write(f"std {fmt(std)}\n")
    out.write(f"lml {fmt([lml])}\n")


def main(folder):
    with open(f"{folder}/gp_sklearn_reference.txt", "w") as out:
        case(out, "matern52_ard_3d", "matern52", "ard", 3, 20, 15, 1.7, [0.3, 0.5, 0.8], [], 0.01, 1)
        case(out, "matern32_isotropic_2d", "matern32", "isotropic", 2, 12, 9, 0.6, [0.4], [], 1e-3, 2)
        case(out, "matern12_ard_4d", "matern12", "ard", 4, 25, 10, 2.3, [0.5, 1.2, 0.7, 2.0], [], 0.05, 3)
        case(out, "rbf_ard_2d", "rbf", "ard", 2, 16, 12, 1.1, [0.25, 0.6], [], 1e-4, 4)
        case(out, "matern52_latent_3d", "matern52", "latent", 3, 24, 11, 0.9, [0.35, 0.7, 1.5],
             [0.4, -0.2, 0.7], 0.02, 5)
        case(out, "rbf_latent_2d", "rbf", "latent", 2, 14, 8, 1.4, [0.3, 0.9], [0.6], 1e-3, 6)
        case(out, "matern52_ard_1d_single_point", "matern52", "ard", 1, 1, 5, 1.0, [0.5], [], 0.01, 7)
    with open(f"{folder}/sobol_reference.txt", "w") as out:
        for d, n in ((21, 64), (40, 32)):
            pts = qmc.Sobol(d=d, scramble=False).random(n)
            out.write(f"sobol {d} {n}\n{fmt(pts)}\n")
        pts = qmc.Sobol(d=8, scramble=True, seed=3).random(64)
        out.write(f"discrepancy 8 64 {fmt([qmc.discrepancy(pts, method='CD')])}\n{fmt(pts)}\n")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
