"""Checks our exact GP (signcom::facetrain::ExactGp) against scikit-learn's GaussianProcessRegressor.

Usage: face_exact_gp.py PATH/TO/face_gp_dump
The dump program prints a small multi-output problem, its kernel hyperparameters and our posterior
mean, variance and log marginal likelihood. scikit-learn gets the same kernel
(ConstantKernel(s2) * RBF(l)), the noise as `alpha`, optimizer=None, normalize_y=False; everything
must agree to 1e-6.
"""
import json
import subprocess
import sys

import numpy as np
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel

TOL = 1e-6  # tests/support/tolerances.h kFaceSklearn


def main() -> int:
    out = subprocess.run([sys.argv[1]], check=True, capture_output=True, text=True).stdout
    d = json.loads(out)
    kernel = ConstantKernel(d["signal_variance"], constant_value_bounds="fixed") * RBF(
        d["length_scale"], length_scale_bounds="fixed")
    gpr = GaussianProcessRegressor(kernel=kernel, alpha=d["noise_variance"], optimizer=None, normalize_y=False)
    x, y, xt = np.array(d["x"]), np.array(d["y"]), np.array(d["x_test"])
    gpr.fit(x, y)
    mean, std = gpr.predict(xt, return_std=True)
    ours_mean = np.array(d["mean"])
    ours_var = np.array(d["variance"])
    var = std[:, 0] ** 2 if std.ndim == 2 else std ** 2
    lml = gpr.log_marginal_likelihood_value_
    errors = {
        "mean": float(np.max(np.abs(mean - ours_mean))),
        "variance": float(np.max(np.abs(var - ours_var))),
        "log_marginal_likelihood": abs(lml - d["log_marginal_likelihood"]) / max(1.0, abs(lml)),
    }
    print(json.dumps(errors))
    bad = {k: v for k, v in errors.items() if not v <= TOL}
    if bad:
        print("FAILED: differences above", TOL, bad)
        return 1
    print("ok: exact GP agrees with scikit-learn", __import__("sklearn").__version__)
    return 0


if __name__ == "__main__":
    sys.exit(main())
