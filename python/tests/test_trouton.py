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
            lines = open(path).read().splitlines()
            header = lines[0].split(",")
            k = header.index("eta_rel")
            out = [lines[0]]
            for line in lines[1:]:
                v = line.split(",")
                v[k] = str(3.0 * (2.0 + float(v[1])))
                out.append(",".join(v))
            open(path, "w").write("\n".join(out) + "\n")
            for run, flow in ((shear, "shear"), (ext, "uniaxial")):
                s = json.load(open(os.path.join(run, "summary.json")))
                s["parameters"].update(flow=flow, seed=1)
                s["steady"]["window"] = [1.0, 3.0]
                json.dump(s, open(os.path.join(run, "summary.json"), "w"))
            # The shear series' eta_rel column is 0 in write_run: give it 2 + strain too.
            path = os.path.join(shear, "timeseries.csv")
            lines = open(path).read().splitlines()
            out = [lines[0]]
            for line in lines[1:]:
                v = line.split(",")
                v[k] = str(2.0 + float(v[1]))
                out.append(",".join(v))
            open(path, "w").write("\n".join(out) + "\n")
            self.assertAlmostEqual(trouton.main(shear, ext), 3.0, places=12)
            s = json.load(open(os.path.join(ext, "summary.json")))
            s["parameters"]["phi"] = 0.4
            json.dump(s, open(os.path.join(ext, "summary.json"), "w"))
            with self.assertRaises(SystemExit):
                trouton.trouton(shear, ext)


if __name__ == "__main__":
    unittest.main()
