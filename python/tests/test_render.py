"""Render from a small dump written here: the periodic contact search finds exactly the
contacts put in (one across a face of a tilted cell), and snapshots, network and
animation come out as non-blank files."""
import os
import shutil
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
from rheodem import render  # noqa: E402


def write_dump(path, frames):
    with open(path, "w") as f:
        for step, (L, tilt, x, r) in enumerate(frames):
            lo = -L / 2
            f.write(f"ITEM: TIMESTEP\n{step * 100}\nITEM: NUMBER OF ATOMS\n{len(r)}\n")
            f.write("ITEM: BOX BOUNDS xy xz yz pp pp pp\n")
            f.write(f"{lo + min(0, tilt)} {lo + L + max(0, tilt)} {tilt}\n{lo} {lo + L} 0\n{lo} {lo + L} 0\n")
            f.write("ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz\n")
            for k, (p, a) in enumerate(zip(x, r)):
                f.write(f"{k + 1} {1 if a < 0.6 else 2} {a} {p[0]} {p[1]} {p[2]} 0 0 0 0 0 0\n")


class Render(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()
        L, tilt = 10.0, 2.0
        # 0-1 touch inside the cell; 2 touches the image of 3 shifted by b - a = (tilt - L,
        # L, 0), i.e. through both the x and the tilted y face (overlap 0.01); 4 is alone.
        x = [[0.0, 0.0, 0.0], [0.99, 0.0, 0.0], [-4.0, 4.7, 1.0], [4.0, -4.11, 1.0], [3.0, 3.0, -3.0]]
        r = [0.5, 0.5, 0.5, 0.7, 0.7]
        self.contacts_expected = 2
        frames = [(L, t, np.array(x) + [0.0, 0.0, 0.0], r) for t in (tilt, tilt)]
        write_dump(os.path.join(self.dir, "trajectory.lammpstrj"), frames)

    def tearDown(self):
        shutil.rmtree(self.dir)

    def test_contacts_are_found_across_the_tilted_periodic_faces(self):
        fr = render.read_dump(os.path.join(self.dir, "trajectory.lammpstrj"))[0]
        i, j, rij, delta, *_ = render.contacts(fr)
        self.assertEqual(len(i), self.contacts_expected)
        pairs = sorted(tuple(sorted(p)) for p in zip(i, j))
        self.assertEqual(pairs, [(0, 1), (2, 3)])
        np.testing.assert_allclose(sorted(delta), [0.01, 0.01], atol=1e-9)

    def test_rotated_general_triclinic_cell_gives_the_same_contacts(self):
        # The same configuration rotated (lattice, origin and positions) and written in
        # LAMMPS's general-triclinic "abc origin" form, as for Kraynik-Reinelt cells.
        fr = render.read_dump(os.path.join(self.dir, "trajectory.lammpstrj"))[0]
        c, s = np.cos(0.553), np.sin(0.553)
        R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ np.array(
            [[1.0, 0.0, 0.0], [0.0, np.cos(0.2), -np.sin(0.2)], [0.0, np.sin(0.2), np.cos(0.2)]])
        H, o, x = R @ fr["H"], R @ fr["origin"], fr["x"] @ R.T
        path = os.path.join(self.dir, "general.lammpstrj")
        with open(path, "w") as f:
            f.write(f"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{len(x)}\n")
            f.write("ITEM: BOX BOUNDS abc origin pp pp pp\n")
            for k in range(3):
                f.write(" ".join(repr(v) for v in H[:, k]) + f" {o[k]!r}\n")
            f.write("ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz\n")
            for k, (p, a) in enumerate(zip(x, fr["radius"])):
                f.write(f"{k + 1} {fr['type'][k]} {a} {p[0]!r} {p[1]!r} {p[2]!r} 0 0 0 0 0 0\n")
        g = render.read_dump(path)[0]
        np.testing.assert_allclose(g["H"], H, atol=1e-12)
        np.testing.assert_allclose(g["origin"], o, atol=1e-12)
        i, j, rij, delta, *_ = render.contacts(g)
        self.assertEqual(sorted(tuple(sorted(p)) for p in zip(i, j)), [(0, 1), (2, 3)])
        np.testing.assert_allclose(sorted(delta), [0.01, 0.01], atol=1e-9)

    def test_snapshots_network_and_animation_are_written(self):
        import matplotlib.image as mpimg
        written = render.render_run(self.dir, size=300)
        names = [os.path.basename(w) for w in written]
        self.assertIn("frame_00000.png", names)
        self.assertIn("frame_00001.png", names)
        self.assertIn("contact_network.png", names)
        for w in written:
            if w.endswith(".png"):
                self.assertGreater(mpimg.imread(w)[..., :3].std(), 0.02, w)
        if shutil.which("ffmpeg"):
            self.assertIn("animation.mp4", names)
            self.assertGreater(os.path.getsize(os.path.join(self.dir, "render", "animation.mp4")), 1000)
        pressure = render.render_frame(render.read_dump(os.path.join(self.dir, "trajectory.lammpstrj"))[0],
                                       os.path.join(self.dir, "p.png"), colour_by="pressure", size=200)
        self.assertTrue(os.path.exists(pressure))


if __name__ == "__main__":
    unittest.main()
