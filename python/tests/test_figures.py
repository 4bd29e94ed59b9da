"""The sweep figures and report from a small synthetic results table whose numbers
follow the paper's laws: every panel is written, images are not blank, and the report
recovers the volume fractions the table was made with."""
import csv
import math
import os
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rheodem import cli, figures, fits  # noqa: E402

TR_P = {"shear": 1.0, "planar": 2.0, "uniaxial": math.sqrt(3), "biaxial": 2 * math.sqrt(3)}
TR = {"shear": 1.0, "planar": 4.0, "uniaxial": 3.0, "biaxial": 6.0}


def synthetic_results(path):
    rng = np.random.default_rng(1)
    cols = ["run", "param.flow", "param.mu", "param.phi", "param.rate", "param.eta_f", "param.seed",
            "eta_rel", "eta_rel_sem", "lub_xy", "contact_xy", "A_scalar", "A_scalar_sem",
            "I_v", "tau", "I_v_prime", "tau_prime", "P"]
    rows = []
    for mu in (0.0, 1.0):
        law = fits.PAPER["viscosity"][mu]
        for flow in ("shear", "planar", "uniaxial", "biaxial"):
            for phi in (0.40, 0.45, 0.50, 0.53, 0.55):
                for seed in (1, 2):
                    eta = TR[flow] * fits.viscosity_model(phi, law["alpha"], law["beta"], law["phi_c"])
                    eta *= 1 + 0.02 * rng.standard_normal()
                    rate, eta_f = 0.02, 0.1
                    # P from phi(I') = phi_c/(1 + sqrt(I')) with I' = eta_f |E| / P.
                    ivp = (law["phi_c"] / phi - 1) ** 2
                    e_mag = TR_P[flow] * rate
                    P = eta_f * e_mag / ivp
                    sigma = eta * eta_f * rate
                    rows.append({"run": f"{flow}_{mu}_{phi}_{seed}", "param.flow": flow, "param.mu": mu,
                                 "param.phi": phi, "param.rate": rate, "param.eta_f": eta_f, "param.seed": seed,
                                 "eta_rel": eta, "eta_rel_sem": 0.02 * eta, "lub_xy": 0.3 * sigma,
                                 "contact_xy": 0.6 * sigma, "A_scalar": -0.02 - 0.1 * mu * phi,
                                 "A_scalar_sem": 0.002, "I_v": eta_f * rate / P, "tau": sigma / P,
                                 "I_v_prime": ivp, "tau_prime": (sigma / TR[flow]) / (P / TR_P[flow]), "P": P})
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)


class Figures(unittest.TestCase):
    def test_every_panel_and_the_report_come_out_of_a_results_table(self):
        import matplotlib.image as mpimg
        with tempfile.TemporaryDirectory() as d:
            synthetic_results(os.path.join(d, "results.csv"))
            self.assertEqual(cli.main(["plot", d]), 0)
            out = os.path.join(d, "figures")
            names = os.listdir(out)
            for stem in ("fig2a_viscosity_mu0", "fig2b_viscosity_mu1", "fig2c_trouton_mu0", "fig2d_trouton_mu1",
                         "fig3a_fabric_mu0", "fig3b_fabric_mu1", "fig4a_phi_mu0", "fig4b_phi_mu1",
                         "fig4c_tau_mu0", "fig4d_tau_mu1"):
                for ext in ("png", "pdf"):
                    self.assertIn(f"{stem}.{ext}", names)
                img = mpimg.imread(os.path.join(out, stem + ".png"))
                self.assertGreater(img[..., :3].std(), 0.05, stem)  # not a blank canvas
                self.assertGreater(os.path.getsize(os.path.join(out, stem + ".pdf")), 5000)
            with open(os.path.join(out, "report.md")) as fh:
                report = fh.read()
            # Shear at mu = 1 was made with phi_c = 0.575: the fit must find it.
            line = next(l for l in report.splitlines() if l.startswith("| shear | 1 |"))
            phi_c = float(line.split("|")[5].split("+-")[0])
            self.assertAlmostEqual(phi_c, 0.575, delta=0.01)
            self.assertIn("0.575", line)  # the paper's value printed next to it

    def test_fit_prints_the_report(self):
        with tempfile.TemporaryDirectory() as d:
            synthetic_results(os.path.join(d, "results.csv"))
            self.assertEqual(cli.main(["fit", d]), 0)
            with open(os.path.join(d, "fits.md")) as fh:
                text = fh.read()
            self.assertIn("| uniaxial | 0 |", text)
            line = next(l for l in text.splitlines() if l.startswith("| 1 |"))
            self.assertAlmostEqual(float(line.split("|")[2].split("+-")[0]), 0.575, delta=0.005)


class ContactTakeover(unittest.TestCase):
    def test_the_crossing_of_one_half_is_interpolated_between_the_volume_fractions_around_it(self):
        # Shear: contacts carry 0.2, 0.4, 0.6 of sigma_xy at phi 0.50, 0.55, 0.60 (the rest is
        # lubrication and the fluid): the share reaches 1/2 halfway from 0.55 to 0.60.
        points = {}
        for phi, c in ((0.50, 0.2), (0.55, 0.4), (0.60, 0.6)):
            points[("shear", 0.0, phi)] = {"contact_xy": c, "lub_xy": 0.9 - c, "fluid_xy": 0.1}
        rows, crossing = figures.contact_takeover(points)[("shear", 0.0)]
        self.assertAlmostEqual(crossing, 0.575, places=12)
        self.assertEqual([round(x, 12) for _, x in rows], [0.2, 0.4, 0.6])
        # Planar extension reads its normal stress difference yy - xx (flow_observables.cpp).
        planar = {"contact_xx": -3.0, "contact_yy": -1.0, "lub_xx": -2.0, "lub_yy": 0.0, "contact_xy": 5.0}
        self.assertAlmostEqual(figures.contact_share(planar, "planar"), 0.5, places=12)
        # Above one half everywhere: no crossing inside the points, and the report says so.
        above = {("shear", 1.0, 0.45): {"contact_xy": 0.8, "lub_xy": 0.2},
                 ("shear", 1.0, 0.50): {"contact_xy": 0.9, "lub_xy": 0.1}}
        _, none = figures.contact_takeover(above)[("shear", 1.0)]
        self.assertIsNone(none)
        with tempfile.TemporaryDirectory() as d:
            path = figures.report({}, {}, os.path.join(d, "r.md"), takeover=figures.contact_takeover(above))
            with open(path) as fh:
                line = next(l for l in fh.read().splitlines() if l.startswith("| shear | 1 |"))
            self.assertIn("below 0.45", line)
            self.assertIn("0.4 |", line)  # the paper's value beside it


if __name__ == "__main__":
    unittest.main()


class Table(unittest.TestCase):
    def test_a_relative_run_directory_is_read_against_the_table(self):
        # The sweep writes each run's directory relative to its output directory (where the
        # table lives), so a committed table finds its runs from any checkout.
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "results.csv")
            with open(path, "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["run", "directory", "eta_rel"])
                w.writerow(["a", "a", "2.5"])
                w.writerow(["b", "/elsewhere/b", "3.5"])
            rows = figures.read_table(path)
            self.assertEqual(rows[0]["directory"], os.path.join(d, "a"))
            self.assertEqual(rows[1]["directory"], "/elsewhere/b")
            self.assertEqual(rows[0]["eta_rel"], 2.5)


class RunLevelFigures(unittest.TestCase):
    def test_strain_series_and_contact_directions_come_from_the_run_directories(self):
        import matplotlib.image as mpimg
        from test_render import write_dump
        with tempfile.TemporaryDirectory() as d:
            rows = []
            rng = np.random.default_rng(0)
            for flow, tr in (("shear", 1.0), ("planar", 4.0)):
                run = os.path.join(d, flow)
                os.makedirs(run)
                strain = np.linspace(0, 2, 41)
                with open(os.path.join(run, "timeseries.csv"), "w") as f:
                    f.write("step,strain,eta_rel\n")
                    for k, s in enumerate(strain):
                        f.write(f"{k},{s},{tr * (20 + rng.standard_normal())}\n")
                # A dense random cloud so there are contacts in every direction.
                x = rng.uniform(-4, 4, size=(400, 3))
                write_dump(os.path.join(run, "trajectory.lammpstrj"), [(8.0, 0.0, x, [0.5] * 400)])
                rows.append({"param.flow": flow, "param.mu": 1.0, "param.phi": 0.5, "param.seed": 1.0,
                             "directory": run})
            out = os.path.join(d, "figures")
            written = figures.figure1_strain(rows, out) + figures.figure3_directions(rows, out)
            names = [os.path.basename(w) for w in written]
            for stem in ("fig1h_viscosity_strain_phi0.5_mu1", "fig1i_trouton_strain_phi0.5_mu1",
                         "fig3e_contact_directions_shear_mu1", "fig3f_contact_directions_planar_mu1"):
                self.assertIn(stem + ".png", names)
                self.assertGreater(mpimg.imread(os.path.join(out, stem + ".png"))[..., :3].std(), 0.02, stem)
            # Shear alone: panel (h), and no empty Trouton panel (i).
            alone = os.path.join(d, "alone")
            names = [os.path.basename(w) for w in figures.figure1_strain(rows[:1], alone)]
            self.assertIn("fig1h_viscosity_strain_phi0.5_mu1.png", names)
            self.assertFalse(any(n.startswith("fig1i") for n in names), names)
            angles = figures.contact_angles(rows[0]["directory"])
            self.assertGreater(angles.size, 50)
            # Re-windowing recomputes the steady means from the time series.
            for r in rows:
                r.update({"param.rate": 0.02, "param.eta_f": 0.1, "P": 1.0})
            late = figures.rewindow(rows, 1.0, 2.0)
            self.assertEqual(len(late), 2)
            ts = figures._read_timeseries(rows[1]["directory"])
            want = ts["eta_rel"][(ts["strain"] >= 1.0 - 1e-9)].mean()
            self.assertAlmostEqual(late[1]["eta_rel"], want, places=12)
            self.assertEqual(figures.rewindow(rows, 1.0, 3.0), [])  # the runs never got there
