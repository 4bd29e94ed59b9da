"""The plotting helper reads rheodem's time series and averages windows correctly."""
import json
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
import rheodem_plot  # noqa: E402


def write_run(d, n=41):
    cols = ["step", "strain", "time"]
    for part in ("sigma", "fluid", "drag", "lub", "contact"):
        cols += [f"{part}_{c}" for c in ("xx", "yy", "zz", "xy", "xz", "yz")]
    cols += ["eta_rel", "N1", "N2", "P", "Z", "sliding_fraction", "max_overlap"]
    cols += [f"A_{c}" for c in ("xx", "yy", "zz", "xy", "xz", "yz")] + ["A_scalar", "L_x", "L_y", "L_z", "tilt_xy", "segment", "segment_strain", "rate"]
    with open(os.path.join(d, "timeseries.csv"), "w") as f:
        f.write(",".join(cols) + "\n")
        for k in range(n):
            strain = 0.1 * k
            row = {c: 0.0 for c in cols}
            row.update(step=k, strain=strain, time=strain / 0.01)
            row["sigma_xy"] = 0.01 * 0.1 * (2.0 + strain)  # eta/eta_f = 2 + strain
            row["Z"] = 3.0
            f.write(",".join(str(row[c]) for c in cols) + "\n")
    summary = {"parameters": {"rate": 0.01, "eta_f": 0.1, "flow": "shear", "N": 10, "phi": 0.5, "mu": 1},
               "derived": {"stokes": 0.01}, "steady": {"window": [1.0, 3.0]}}
    with open(os.path.join(d, "summary.json"), "w") as f:
        json.dump(summary, f)


class PlotTest(unittest.TestCase):
    def test_window_mean_and_viscosity(self):
        with tempfile.TemporaryDirectory() as d:
            write_run(d)
            ts = rheodem_plot.read_timeseries(os.path.join(d, "timeseries.csv"))
            eta = rheodem_plot.shear_viscosity_parts(ts, 0.01, 0.1)["sigma"]
            self.assertAlmostEqual(eta[10], 3.0, places=12)
            ts["eta"] = eta
            # rows at strain 1.0 ... 3.0: mean of 2 + strain = 4
            self.assertAlmostEqual(rheodem_plot.window_mean(ts, "eta", 1.0, 3.0), 4.0, places=12)

    def test_plots_are_written(self):
        with tempfile.TemporaryDirectory() as d:
            write_run(d)
            written = rheodem_plot.plot_run(d)
            self.assertEqual(len(written), 3)
            for p in written:
                self.assertGreater(os.path.getsize(p), 1000)


if __name__ == "__main__":
    unittest.main()


class FlowScalarTest(unittest.TestCase):
    def test_extensional_scalar_stress(self):
        import numpy as np
        ts = {f"{p}_{c}": np.array([float(k)]) for p in ("sigma", "fluid", "drag", "lub", "contact")
              for k, c in enumerate(("xx", "yy", "zz", "xy", "xz", "yz"))}
        parts = rheodem_plot.viscosity_parts(ts, 0.5, 2.0, "uniaxial")  # (zz - xx) / (g eta_f)
        self.assertAlmostEqual(float(parts["sigma"][0]), (2.0 - 0.0) / 1.0)
        parts = rheodem_plot.viscosity_parts(ts, 0.5, 2.0, "planar")  # (yy - xx)
        self.assertAlmostEqual(float(parts["lub"][0]), 1.0)
        parts = rheodem_plot.viscosity_parts(ts, 0.5, 2.0, "biaxial")  # (xx - zz)
        self.assertAlmostEqual(float(parts["contact"][0]), -2.0)
        self.assertNotIn("rep", parts)  # a run without the repulsion has no columns for it

    def test_an_optional_laws_part_is_read_where_the_run_used_it(self):
        import numpy as np
        ts = {f"{p}_{c}": np.array([float(k) + (10.0 if p == "rep" else 0.0)])
              for p in ("sigma", "fluid", "drag", "lub", "contact", "rep")
              for k, c in enumerate(("xx", "yy", "zz", "xy", "xz", "yz"))}
        parts = rheodem_plot.viscosity_parts(ts, 0.5, 2.0, "shear")  # sigma_xy / (g eta_f)
        self.assertAlmostEqual(float(parts["rep"][0]), 13.0)


class ProtocolPlotTest(unittest.TestCase):
    def test_each_segment_uses_its_own_flow_and_rate(self):
        import numpy as np
        with tempfile.TemporaryDirectory() as d:
            write_run(d)
            with open(os.path.join(d, "config.toml"), "w") as f:
                f.write('[[protocol]]\nflow = "uniaxial"\nrate = 0.01\nstrain = 2.0\n'
                        '[[protocol]]\nflow = "biaxial"\namplitude = 0.1\nfrequency = 0.05\ncycles = 1.0\n')
            ts = rheodem_plot.read_timeseries(os.path.join(d, "timeseries.csv"))
            ts["segment"] = (ts["strain"] > 2.0 + 1e-9).astype(float)
            ts["sigma_zz"] = np.full(ts["strain"].size, 0.3)
            protocol = rheodem_plot.protocol_of(d)
            eta = rheodem_plot.protocol_viscosity_parts(ts, protocol, 0.1)["sigma"]
            # uniaxial: (s_zz - s_xx) / (0.01 x 0.1) = 300; biaxial: (s_xx - s_zz) over the
            # peak rate 0.1 x 0.05: -0.3 / (0.005 x 0.1) = -600.
            self.assertAlmostEqual(eta[5], 300.0, places=9)
            self.assertAlmostEqual(eta[30], -600.0, places=9)
            self.assertEqual(len(rheodem_plot.plot_run(d)), 3)


class DamagedSeries(unittest.TestCase):
    """A row torn by a kill is left out; any other damage is named by file and line, and
    `rheodem plot` reports it in one line instead of a traceback."""

    def test_torn_last_row_is_left_out(self):
        with tempfile.TemporaryDirectory() as d:
            write_run(d, n=5)
            path = os.path.join(d, "timeseries.csv")
            with open(path, "a") as f:
                f.write("5,0.5,50")  # no newline: cut mid-row
            ts = rheodem_plot.read_timeseries(path)
            self.assertEqual(len(ts["step"]), 5)

    def test_malformed_row_is_located(self):
        with tempfile.TemporaryDirectory() as d:
            write_run(d, n=5)
            path = os.path.join(d, "timeseries.csv")
            with open(path, "a") as f:
                f.write("5,zz\n6,0.6\n")
            with self.assertRaisesRegex(ValueError, r"timeseries.csv:7: malformed time-series row"):
                rheodem_plot.read_timeseries(path)
            from rheodem import cli
            import contextlib
            import io
            err = io.StringIO()
            with contextlib.redirect_stderr(err):
                code = cli.guarded(["plot", d])
            self.assertEqual(code, 1)
            self.assertIn("rheodem plot:", err.getvalue())
            self.assertIn("timeseries.csv:7", err.getvalue())
