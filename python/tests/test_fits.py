import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
from rheodem import fits  # noqa: E402


class Fits(unittest.TestCase):
    def test_viscosity_divergence_parameters_are_recovered_from_noisy_data(self):
        # The paper's mu = 1 law with 3 % multiplicative noise on 9 volume fractions.
        rng = np.random.default_rng(11)
        phi = np.linspace(0.40, 0.56, 9)
        true = fits.viscosity_model(phi, 1.1, 2.0, 0.575)
        eta = true * np.exp(0.03 * rng.standard_normal(phi.size))
        r = fits.fit_viscosity(phi, eta, eta_err=0.03 * eta)
        # Within three of the fit's own standard errors, and the errors are honest:
        # chi^2 per degree of freedom near 1 for correctly stated noise.
        for name, value in (("alpha", 1.1), ("beta", 2.0), ("phi_c", 0.575)):
            self.assertLess(abs(r[name] - value), 3 * r[name + "_err"], name)
        self.assertLess(r["phi_c_err"], 0.01)
        self.assertGreater(r["chi2_reduced"], 0.2)
        self.assertLess(r["chi2_reduced"], 3.0)
        fixed = fits.fit_viscosity(phi, eta, eta_err=0.03 * eta, fix_beta=2.0)
        self.assertLess(abs(fixed["phi_c"] - 0.575), 3 * fixed["phi_c_err"])
        self.assertLess(fixed["phi_c_err"], r["phi_c_err"])

    def test_phi_of_viscous_number(self):
        rng = np.random.default_rng(2)
        i = np.logspace(-4, -0.5, 12)
        phi = fits.phi_model(i, 0.644) + 0.002 * rng.standard_normal(i.size)
        r = fits.fit_phi(i, phi, phi_err=np.full(i.size, 0.002))
        self.assertLess(abs(r["phi_c"] - 0.644), 3 * r["phi_c_err"])
        self.assertLess(r["phi_c_err"], 0.002)

    def test_stress_ratio_of_viscous_number(self):
        rng = np.random.default_rng(4)
        i = np.logspace(-4, -0.5, 14)
        tau = fits.stress_ratio_model(i, 0.32, 0.7, 0.005, 0.575)
        tau_noisy = tau * (1 + 0.01 * rng.standard_normal(i.size))
        r = fits.fit_stress_ratio(i, tau_noisy, 0.575, tau_err=0.01 * tau)
        for name, value in (("mu1", 0.32), ("mu2", 0.7), ("I0", 0.005)):
            self.assertLess(abs(r[name] - value), 3 * r[name + "_err"], name)
        self.assertLess(abs(r["mu1"] - 0.32), 0.02)

    def test_too_few_points_are_refused(self):
        with self.assertRaises(ValueError):
            fits.fit_viscosity([0.4, 0.5, 0.55], [5, 10, 30])


if __name__ == "__main__":
    unittest.main()
