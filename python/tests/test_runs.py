import json
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
from rheodem import runs  # noqa: E402


def write_run(d, strains, etas, stop="completed"):
    os.makedirs(d)
    with open(os.path.join(d, "summary.json"), "w") as f:
        json.dump({"run": {"stop": stop, "final_strain": strains[-1]}}, f)
    with open(os.path.join(d, "timeseries.csv"), "w") as f:
        f.write("step,strain,eta_rel\n")
        for k, (s, e) in enumerate(zip(strains, etas)):
            f.write(f"{k},{s},{e}\n")


class Runs(unittest.TestCase):
    def test_blocks_compare_where_both_runs_reached_and_no_further(self):
        with tempfile.TemporaryDirectory() as tmp:
            strains = [0.0, 0.05, 0.1, 0.15, 0.2, 0.25]
            write_run(os.path.join(tmp, "ref"), strains, [1.0, 10.0, 10.0, 20.0, 20.0, 20.0])
            # 1 % below the reference in the first block, 2 % above in the second; stops at 0.15.
            write_run(os.path.join(tmp, "run"), strains[:4], [1.0, 9.9, 9.9, 20.4], stop="in progress")
            ref_rows, _ = runs.read_eta_rows(os.path.join(tmp, "ref"))
            rows, s = runs.read_eta_rows(os.path.join(tmp, "run"))
            self.assertEqual(s["run"]["stop"], "in progress")
            # The row at strain 0 is outside every block (lo < strain <= hi).
            self.assertAlmostEqual(runs.block_mean(ref_rows, 0.0, 0.1), 10.0)
            self.assertIsNone(runs.block_mean(rows, 0.1, 0.25))  # stops short of 0.25
            blocks = [(0.0, 0.1), (0.1, 0.15), (0.1, 0.25)]
            cells, diffs = runs.block_cells(rows, ref_rows, blocks, False)
            self.assertEqual(cells, ["9.90 (-1.00 %)", "20.40 (+2.00 %)", ""])
            self.assertEqual(len(diffs), 2)
            self.assertAlmostEqual(diffs[0], -0.01)
            self.assertAlmostEqual(diffs[1], 0.02)
            ref_cells, ref_diffs = runs.block_cells(ref_rows, ref_rows, blocks, True)
            self.assertEqual(ref_cells, ["10.00", "20.00", "20.00"])
            self.assertEqual(ref_diffs, [])

    def test_a_directory_without_a_run_reads_as_none(self):
        with tempfile.TemporaryDirectory() as tmp:
            self.assertIsNone(runs.read_eta_rows(tmp))


if __name__ == "__main__":
    unittest.main()
