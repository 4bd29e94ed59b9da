"""Trouton's ratio from a shear and an extensional run: interpolation and steady average."""
import json
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.dirname(__file__))
import trouton  # noqa: E402
from test_plot import write_run  # noqa: E402


def read_text(path):
    with open(path) as f:
        return f.read()


def write_text(path, text):
    with open(path, "w") as f:
        f.write(text)


def read_json(path):
    with open(path) as f:
        return json.load(f)


def write_json(path, value):
    with open(path, "w") as f:
        json.dump(value, f)


class TroutonTest(unittest.TestCase):
    def test_ratio_of_viscosities_and_metadata_checks(self):
        with tempfile.TemporaryDirectory() as d:
            shear, ext = os.path.join(d, "shear"), os.path.join(d, "ext")
            os.makedirs(shear)
            os.makedirs(ext)
            write_run(shear)  # eta/eta_f = 2 + strain
            write_run(ext)
            # Make the extensional viscosity exactly 3 times the shear one.
            path = os.path.join(ext, "timeseries.csv")
            lines = read_text(path).splitlines()
            header = lines[0].split(",")
            k = header.index("eta_rel")
            out = [lines[0]]
            for line in lines[1:]:
                v = line.split(",")
                v[k] = str(3.0 * (2.0 + float(v[1])))
                out.append(",".join(v))
            write_text(path, "\n".join(out) + "\n")
            for run, flow in ((shear, "shear"), (ext, "uniaxial")):
                s = read_json(os.path.join(run, "summary.json"))
                s["parameters"].update(flow=flow, seed=1)
                s["steady"]["window"] = [1.0, 3.0]
                write_json(os.path.join(run, "summary.json"), s)
            # The shear series' eta_rel column is 0 in write_run: give it 2 + strain too.
            path = os.path.join(shear, "timeseries.csv")
            lines = read_text(path).splitlines()
            out = [lines[0]]
            for line in lines[1:]:
                v = line.split(",")
                v[k] = str(2.0 + float(v[1]))
                out.append(",".join(v))
            write_text(path, "\n".join(out) + "\n")
            self.assertAlmostEqual(trouton.main(shear, ext), 3.0, places=12)
            s = read_json(os.path.join(ext, "summary.json"))
            s["parameters"]["phi"] = 0.4
            write_json(os.path.join(ext, "summary.json"), s)
            with self.assertRaises(SystemExit):
                trouton.trouton(shear, ext)


if __name__ == "__main__":
    unittest.main()
