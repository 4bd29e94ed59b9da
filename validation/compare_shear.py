#!/usr/bin/python3
"""Steady shear viscosities of validation/shear_viscosity.sh against the paper's fits
eta/eta_f = alpha (1 - phi/phi_c)^-beta (MODEL.md: mu = 0: 1.25, 1.6, 0.644;
mu = 1: 1.1, 2, 0.575). Writes OUT_DIR/comparison.md and prints it."""
import glob
import json
import os
import sys

FITS = {0.0: (1.25, 1.6, 0.644), 1.0: (1.1, 2.0, 0.575)}


def paper_fit(phi, mu):
    alpha, beta, phic = FITS[mu]
    return alpha * (1.0 - phi / phic) ** (-beta) if phi < phic else float("inf")


def main(out):
    rows = []
    for path in sorted(glob.glob(os.path.join(out, "*", "summary.json"))):
        with open(path) as f:
            s = json.load(f)
        p, avg = s["parameters"], s["steady"]["averages"]
        eta = avg["eta_rel"]["mean"]
        g_eta = p["rate"] * p["eta_f"]
        rows.append((p["phi"], p["mu"], eta, avg["eta_rel"]["stddev"],
                     avg["lub_xy"]["mean"] / g_eta, avg["contact_xy"]["mean"] / g_eta,
                     avg["Z"]["mean"], avg["N1"]["mean"] / g_eta, avg["N2"]["mean"] / g_eta,
                     avg["P"]["mean"] / g_eta, paper_fit(p["phi"], p["mu"]),
                     s["run"]["particle_steps_per_second"], s["run"]["threads"],
                     s["steady"]["window"], s["derived"]["stokes"], s["derived"]["rate_hat"], p["N"]))
    lines = ["| phi | mu | eta/eta_f | row std | lub part | contact part | Z | N1/(eta_f g) | N2/(eta_f g) | P/(eta_f g) | paper fit | ratio |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| %.2f | %g | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f | %.2f |"
                     % (r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9], r[10], r[2] / r[10]))
    if rows:
        r = rows[0]
        lines.append("")
        lines.append("N = %d, window %s, St = %.3g, stiffness-scaled rate %.3g" % (r[16], r[13], r[14], r[15]))
    text = "\n".join(lines)
    with open(os.path.join(out, "comparison.md"), "w") as f:
        f.write(text + "\n")
    print(text)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/validation/shear_viscosity")
