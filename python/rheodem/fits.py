"""The paper's constitutive fits, with parameter uncertainties.

- viscosity divergence: eta/eta_f = alpha (1 - phi/phi_c)^(-beta)     (paper Fig. 3)
- volume fraction:      phi(I') = phi_c / (1 + I'^(1/2))               (paper eq. 10/12)
- stress ratio:         tau'(I') = mu1 + (mu2 - mu1)/(1 + I0/I') + I' + 2.5 phi_c I'^(1/2)

Every fit returns a dict of best values and one-sigma uncertainties (square roots of
the diagonal of scipy's covariance; with `sigma` given the errors are taken as
absolute), the reduced chi-square and the number of points. Fits are made in log
space where the quantity spans decades (the viscosity), so each point weighs by its
relative error.
"""
import math

import numpy as np
from scipy.optimize import curve_fit

# The paper's fitted values (MODEL.md), for comparison curves and reports.
PAPER = {
    "viscosity": {0.0: {"alpha": 1.25, "beta": 1.6, "phi_c": 0.644},
                  1.0: {"alpha": 1.1, "beta": 2.0, "phi_c": 0.575}},
    "stress_ratio": {0.0: {"mu1": 0.1, "mu2": 0.7, "I0": 0.005},
                     1.0: {"mu1": 0.32, "mu2": 0.7, "I0": 0.005}},
}


def viscosity_model(phi, alpha, beta, phi_c):
    return alpha * (1.0 - np.asarray(phi) / phi_c) ** (-beta)


def phi_model(i, phi_c):
    return phi_c / (1.0 + np.sqrt(np.asarray(i)))


def stress_ratio_model(i, mu1, mu2, i0, phi_c):
    i = np.asarray(i, dtype=float)
    return mu1 + (mu2 - mu1) / (1.0 + i0 / i) + i + 2.5 * phi_c * np.sqrt(i)


def _result(names, popt, pcov, resid, dof):
    err = np.sqrt(np.diag(pcov)) if np.all(np.isfinite(pcov)) else np.full(len(popt), math.nan)
    out = {n: float(v) for n, v in zip(names, popt)}
    out.update({n + "_err": float(e) for n, e in zip(names, err)})
    out["chi2_reduced"] = float(np.sum(resid ** 2) / dof) if dof > 0 else math.nan
    out["points"] = len(resid)
    return out


def fit_viscosity(phi, eta, eta_err=None, fix_beta=None, p0=None):
    """Fits eta/eta_f = alpha (1 - phi/phi_c)^(-beta) in log space.

    eta_err (optional) are standard errors of eta; fix_beta holds beta at a value
    (the paper's 1.6 or 2) so that phi_c is found with fewer free parameters."""
    phi = np.asarray(phi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    if phi.size < (2 if fix_beta is not None else 3) + 1:
        raise ValueError(f"{phi.size} points are too few for this fit")
    if np.any(eta <= 0):
        raise ValueError("viscosities must be positive")
    sigma = None if eta_err is None else np.asarray(eta_err, dtype=float) / eta
    phi_c0 = (p0 or {}).get("phi_c", max(phi.max() + 0.02, 0.6))
    if fix_beta is None:
        def f(x, la, beta, phi_c):
            return la - beta * np.log(np.clip(1.0 - x / phi_c, 1e-12, None))
        start = [0.0, 2.0, phi_c0]
        bounds = ([-5, 0.1, phi.max() + 1e-6], [5, 10, 1.0])
        names = ["log_alpha", "beta", "phi_c"]
    else:
        def f(x, la, phi_c):
            return la - fix_beta * np.log(np.clip(1.0 - x / phi_c, 1e-12, None))
        start = [0.0, phi_c0]
        bounds = ([-5, phi.max() + 1e-6], [5, 1.0])
        names = ["log_alpha", "phi_c"]
    popt, pcov = curve_fit(f, phi, np.log(eta), p0=start, sigma=sigma, absolute_sigma=sigma is not None,
                           bounds=bounds, maxfev=20000)
    resid = (np.log(eta) - f(phi, *popt)) / (sigma if sigma is not None else 1.0)
    out = _result(names, popt, pcov, resid, phi.size - len(popt))
    out["alpha"] = math.exp(out["log_alpha"])
    out["alpha_err"] = out["alpha"] * out["log_alpha_err"]
    if fix_beta is not None:
        out["beta"], out["beta_err"] = float(fix_beta), 0.0
    return out


def fit_phi(i, phi, phi_err=None):
    """phi(I') = phi_c / (1 + I'^(1/2)): one parameter."""
    i, phi = np.asarray(i, dtype=float), np.asarray(phi, dtype=float)
    popt, pcov = curve_fit(phi_model, i, phi, p0=[phi.max()], sigma=phi_err,
                           absolute_sigma=phi_err is not None)
    resid = (phi - phi_model(i, *popt)) / (np.asarray(phi_err) if phi_err is not None else 1.0)
    return _result(["phi_c"], popt, pcov, resid, i.size - 1)


def fit_stress_ratio(i, tau, phi_c, tau_err=None, fix=None):
    """tau'(I') with phi_c given (from fit_phi); `fix` may hold any of mu1, mu2, I0."""
    i, tau = np.asarray(i, dtype=float), np.asarray(tau, dtype=float)
    fix = dict(fix or {})
    names = [n for n in ("mu1", "mu2", "I0") if n not in fix]
    start = {"mu1": max(tau.min() - 0.05, 0.01), "mu2": 0.7, "I0": 0.005}

    def f(x, *p):
        v = dict(fix)
        v.update(zip(names, p))
        return stress_ratio_model(x, v["mu1"], v["mu2"], v["I0"], phi_c)

    lower = {"mu1": 0.0, "mu2": 0.0, "I0": 1e-6}
    upper = {"mu1": 2.0, "mu2": 5.0, "I0": 10.0}
    popt, pcov = curve_fit(f, i, tau, p0=[start[n] for n in names], sigma=tau_err,
                           absolute_sigma=tau_err is not None,
                           bounds=([lower[n] for n in names], [upper[n] for n in names]), maxfev=20000)
    resid = (tau - f(i, *popt)) / (np.asarray(tau_err) if tau_err is not None else 1.0)
    out = _result(names, popt, pcov, resid, i.size - len(popt))
    for n, v in fix.items():
        out[n], out[n + "_err"] = float(v), 0.0
    out["phi_c"] = float(phi_c)
    return out
