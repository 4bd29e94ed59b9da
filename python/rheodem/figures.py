"""The paper's sweep-level figures and a fit report, from a sweep's results table.

  figure2_viscosity  eta/eta_f vs phi per flow (Fig. 2a mu = 0, 2b mu = 1) with the
                     hydrodynamic and contact parts of the shear viscosity and the
                     fitted and the paper's divergence curves
  figure2_trouton    Tr = eta_ext / eta_shear vs phi (Fig. 2c, 2d), Newtonian values
  figure3_fabric     scalar fabric A vs phi per flow (Fig. 3a, 3b)
  figure4            phi(I_v), tau(I_v) (Fig. 4a-d) with the collapsed I_v', tau' insets
                     and the fits of the paper's forms
  figure1_strain     eta and Tr against strain at one phi (Fig. 1h, 1i), from the runs'
                     time series
  figure3_directions contact directions projected on xy (Fig. 3e, 3f), from the dumps

Every panel is written as PNG and PDF; error bars are the ensemble's standard error
over seeds (or the block-averaged error of a single run), and the grey band the
seed-to-seed min-max spread where there are several seeds. report() writes a Markdown
table of the fitted parameters next to the paper's.
"""
import csv
import math
import os

import numpy as np

from . import fits

FLOWS = ("shear", "planar", "uniaxial", "biaxial")
COLOURS = {"shear": "k", "planar": "tab:blue", "uniaxial": "tab:orange", "biaxial": "tab:green"}
NEWTONIAN_TR = {"planar": 4.0, "uniaxial": 3.0, "biaxial": 6.0}


def read_table(path):
    """Rows of a results.csv / ensemble.csv as dicts of floats (strings where not numeric).
    A relative run `directory` (as the sweep writes it) is resolved against the table's own."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    out = []
    for r in rows:
        d = {}
        for k, v in r.items():
            if v == "":
                d[k] = math.nan
                continue
            try:
                d[k] = float(v)
            except ValueError:
                d[k] = v
        if isinstance(d.get("directory"), str) and not os.path.isabs(d["directory"]):
            d["directory"] = os.path.join(os.path.dirname(os.path.abspath(path)), d["directory"])
        out.append(d)
    return out


def ensemble_points(results):
    """Groups results rows by (flow, mu, phi): mean, sem, min, max of each quantity."""
    groups = {}
    for r in results:
        flow = r.get("param.flow", r.get("flow.type", "shear"))
        key = (flow, float(r.get("param.mu", math.nan)), float(r.get("param.phi", math.nan)))
        groups.setdefault(key, []).append(r)
    points = {}
    for key, rows in groups.items():
        p = {"n": len(rows)}
        for q in rows[0]:
            vals = [x[q] for x in rows if isinstance(x.get(q), float) and math.isfinite(x[q])]
            if not vals:
                continue
            v = np.array(vals)
            p[q] = float(v.mean())
            p[q + "_min"], p[q + "_max"] = float(v.min()), float(v.max())
            if len(vals) > 1:
                p[q + "_err"] = float(v.std(ddof=1) / math.sqrt(len(vals)))
            else:  # one seed: the run's own block-averaged error
                p[q + "_err"] = float(rows[0].get(q + "_sem", math.nan))
        points[key] = p
    return points


def _series(points, flow, mu, q):
    keys = sorted(k for k in points if k[0] == flow and k[1] == mu and q in points[k])
    phi = np.array([k[2] for k in keys])
    val = np.array([points[k][q] for k in keys])
    err = np.array([points[k].get(q + "_err", math.nan) for k in keys])
    lo = np.array([points[k].get(q + "_min", math.nan) for k in keys])
    hi = np.array([points[k].get(q + "_max", math.nan) for k in keys])
    n = np.array([points[k]["n"] for k in keys])
    return phi, val, err, lo, hi, n


def _eta_series(points, flow, mu):
    """eta/eta_f divided by the flow's Newtonian Trouton ratio (1, 4, 3, 6): the
    shear-equivalent viscosity the paper fits and compares across flows."""
    phi, eta, err, lo, hi, n = _series(points, flow, mu, "eta_rel")
    tr = NEWTONIAN_TR.get(flow, 1.0)
    return phi, eta / tr, err / tr, lo / tr, hi / tr, n


def _save(fig, out_dir, name):
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for ext in ("png", "pdf"):
        p = os.path.join(out_dir, f"{name}.{ext}")
        fig.savefig(p, dpi=150, bbox_inches="tight")
        paths.append(p)
    return paths


def _finish(fig, ax, out_dir, name, xlabel, ylabel, title, legend=True):
    """Labels, title and legend of a panel, then PNG + PDF; returns the paths."""
    plt = _plt()
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    if legend:
        ax.legend(fontsize=7)
    paths = _save(fig, out_dir, name)
    plt.close(fig)
    return paths


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _band(ax, phi, lo, hi, n, colour):
    if np.any(n > 1):
        ax.fill_between(phi, lo, hi, color="0.8", alpha=0.6, lw=0, zorder=0)


def fit_all(points):
    """Viscosity divergence fits per (flow, mu) with at least 4 volume fractions."""
    out = {}
    for flow in FLOWS:
        for mu in sorted({k[1] for k in points}):
            phi, eta, err, *_ = _eta_series(points, flow, mu)
            ok = np.isfinite(eta) & (eta > 0)
            if ok.sum() < 4:
                continue
            e = err[ok] if np.all(np.isfinite(err[ok])) and np.all(err[ok] > 0) else None
            try:
                out[(flow, mu)] = fits.fit_viscosity(phi[ok], eta[ok], eta_err=e)
            except (ValueError, RuntimeError) as exc:
                out[(flow, mu)] = {"error": str(exc)}
            # With few points the exponent is poorly fixed: phi_c with the paper's beta too.
            beta = fits.PAPER["viscosity"].get(mu, {}).get("beta")
            if beta is not None and "error" not in out[(flow, mu)]:
                try:
                    out[(flow, mu)]["fixed_beta"] = fits.fit_viscosity(phi[ok], eta[ok], eta_err=e, fix_beta=beta)
                except (ValueError, RuntimeError):
                    pass
    return out


def figure2_viscosity(points, fitted, out_dir):
    plt = _plt()
    written = []
    for mu, panel in ((0.0, "a"), (1.0, "b")):
        if not any(k[1] == mu for k in points):
            continue
        fig, ax = plt.subplots(figsize=(4.5, 3.6))
        for flow in FLOWS:
            phi, eta, err, lo, hi, n = _eta_series(points, flow, mu)
            if not phi.size:
                continue
            _band(ax, phi, lo, hi, n, COLOURS[flow])
            ax.errorbar(phi, eta, yerr=err, fmt="o", ms=4, color=COLOURS[flow], label=flow, capsize=2)
            f = fitted.get((flow, mu))
            if f and "phi_c" in f:
                x = np.linspace(phi.min(), min(f["phi_c"] - 1e-3, phi.max() + 0.01), 200)
                ax.plot(x, fits.viscosity_model(x, f["alpha"], f["beta"], f["phi_c"]), "-", color=COLOURS[flow], lw=1)
        # Hydrodynamic and contact parts of the shear viscosity.
        phi, lub, *_ = _series(points, "shear", mu, "lub_xy")
        _, con, *_ = _series(points, "shear", mu, "contact_xy")
        rate = [points[k].get("param.rate") for k in points if k[0] == "shear" and k[1] == mu]
        eta_f = [points[k].get("param.eta_f") for k in points if k[0] == "shear" and k[1] == mu]
        if phi.size and rate and eta_f:
            scale = 1.0 / (rate[0] * eta_f[0])
            ax.plot(phi, lub * scale, "s", mfc="none", color="0.4", ms=4, label="shear: lubrication")
            ax.plot(phi, con * scale, "^", mfc="none", color="0.4", ms=4, label="shear: contact")
        paper = fits.PAPER["viscosity"][mu]
        x = np.linspace(0.3, paper["phi_c"] - 2e-3, 300)
        ax.plot(x, fits.viscosity_model(x, paper["alpha"], paper["beta"], paper["phi_c"]), "--", color="0.5",
                lw=1, label="paper fit")
        ax.set_yscale("log")
        written += _finish(fig, ax, out_dir, f"fig2{panel}_viscosity_mu{mu:g}", r"volume fraction $\phi$",
                           r"$\eta/(\mathrm{Tr}_N\,\eta_f)$ (extension / Newtonian Tr 4, 3, 6)",
                           f"({panel}) mu = {mu:g}")
    return written


def figure2_trouton(points, out_dir):
    plt = _plt()
    written = []
    for mu, panel in ((0.0, "c"), (1.0, "d")):
        fig, ax = plt.subplots(figsize=(4.5, 3.6))
        drew = False
        table = [row for row in trouton_table(points) if row[0] == mu]
        for flow in ("planar", "uniaxial", "biaxial"):
            rows = [row for row in table if row[2] == flow]
            if not rows:
                continue
            phi, tr, tr_err = (np.array([row[k] for row in rows]) for k in (1, 3, 4))
            ax.errorbar(phi, tr, yerr=tr_err, fmt="o", ms=4, color=COLOURS[flow], label=flow, capsize=2)
            ax.axhline(NEWTONIAN_TR[flow], color=COLOURS[flow], ls=":", lw=1)
            drew = True
        if not drew:
            plt.close(fig)
            continue
        written += _finish(fig, ax, out_dir, f"fig2{panel}_trouton_mu{mu:g}", r"volume fraction $\phi$",
                           "Trouton's ratio Tr (dotted: Newtonian 4, 3, 6)", f"({panel}) mu = {mu:g}")
    return written


def figure3_fabric(points, out_dir):
    plt = _plt()
    written = []
    for mu, panel in ((0.0, "a"), (1.0, "b")):
        fig, ax = plt.subplots(figsize=(4.5, 3.6))
        drew = False
        for flow in FLOWS:
            phi, a, err, lo, hi, n = _series(points, flow, mu, "A_scalar")
            if not phi.size:
                continue
            _band(ax, phi, lo, hi, n, COLOURS[flow])
            ax.errorbar(phi, a, yerr=err, fmt="o-", ms=4, color=COLOURS[flow], label=flow, capsize=2)
            drew = True
        if not drew:
            plt.close(fig)
            continue
        written += _finish(fig, ax, out_dir, f"fig3{panel}_fabric_mu{mu:g}", r"volume fraction $\phi$",
                           r"scalar fabric $A$ (dimensionless)", f"({panel}) mu = {mu:g}")
    return written


def fit_viscous_number(points, mu):
    """phi(I') and tau'(I') fits over every flow at this friction (the collapsed data)."""
    rows = [p for k, p in points.items() if k[1] == mu and "I_v_prime" in p and math.isfinite(p["I_v_prime"])]
    rows = [p for p in rows if p["I_v_prime"] > 0]
    if len(rows) < 4:
        return None
    i = np.array([p["I_v_prime"] for p in rows])
    phi = np.array([p["param.phi"] for p in rows])
    tau = np.array([p["tau_prime"] for p in rows])
    out = {"phi": fits.fit_phi(i, phi)}
    try:
        fix = {"I0": fits.PAPER["stress_ratio"][mu]["I0"]} if len(rows) < 6 else None
        out["tau"] = fits.fit_stress_ratio(i, tau, out["phi"]["phi_c"], fix=fix)
    except (RuntimeError, ValueError) as exc:
        out["tau"] = {"error": str(exc)}
    return out


def figure4(points, out_dir):
    plt = _plt()
    written = []
    fitted = {}
    for mu, (pa, pc) in ((0.0, ("a", "c")), (1.0, ("b", "d"))):
        if not any(k[1] == mu for k in points):
            continue
        f = fit_viscous_number(points, mu)
        fitted[mu] = f
        for panel, y, yp, label in ((pa, "param.phi", "param.phi", r"volume fraction $\phi$"),
                                    (pc, "tau", "tau_prime", r"stress ratio $\tau = \sigma/P$")):
            fig, ax = plt.subplots(figsize=(4.5, 3.6))
            inset = ax.inset_axes([0.55, 0.22, 0.4, 0.36] if panel in "ab" else [0.12, 0.55, 0.4, 0.36])
            for flow in FLOWS:
                keys = sorted(k for k in points if k[0] == flow and k[1] == mu)
                if not keys:
                    continue
                iv = np.array([points[k].get("I_v", math.nan) for k in keys])
                ivp = np.array([points[k].get("I_v_prime", math.nan) for k in keys])
                yv = np.array([points[k].get(y, math.nan) for k in keys])
                ypv = np.array([points[k].get(yp, math.nan) for k in keys])
                ax.plot(iv, yv, "o", ms=4, color=COLOURS[flow], label=flow)
                inset.plot(ivp, ypv, "o", ms=3, color=COLOURS[flow])
            x = np.logspace(-5, 0, 200)
            pv, ps = fits.PAPER["viscosity"][mu], fits.PAPER["stress_ratio"][mu]
            if panel in "ab":
                inset.plot(x, fits.phi_model(x, pv["phi_c"]), "--", color="0.6", lw=1)
            else:
                inset.plot(x, fits.stress_ratio_model(x, ps["mu1"], ps["mu2"], ps["I0"], pv["phi_c"]), "--",
                           color="0.6", lw=1)
            if f:
                if panel in "ab":
                    inset.plot(x, fits.phi_model(x, f["phi"]["phi_c"]), "-", color="0.3", lw=1)
                elif "mu1" in f["tau"]:
                    inset.plot(x, fits.stress_ratio_model(x, f["tau"]["mu1"], f["tau"]["mu2"], f["tau"]["I0"],
                                                          f["phi"]["phi_c"]), "-", color="0.3", lw=1)
            for a in (ax, inset):
                a.set_xscale("log")
            if panel in "cd":
                ax.set_yscale("log")
                inset.set_yscale("log")
            ax.set_xlabel(r"viscous number $I_v = \eta_f\dot\gamma/P$")
            ax.set_ylabel(label)
            inset.set_xlabel(r"$I_v' = \eta_f|E|/P$", fontsize=7)
            inset.set_ylabel(r"$\phi$" if panel in "ab" else r"$\tau'$", fontsize=7)
            inset.tick_params(labelsize=6)
            inset.set_title("collapsed; solid: fit, dashed: paper", fontsize=6)
            ax.set_title(f"({panel}) mu = {mu:g}")
            ax.legend(fontsize=7, loc="lower left" if panel in "ab" else "lower right")
            written += _save(fig, out_dir, f"fig4{panel}_{'phi' if panel in 'ab' else 'tau'}_mu{mu:g}")
            plt.close(fig)
    return written, fitted


def _read_timeseries(run_dir):
    path = os.path.join(run_dir, "timeseries.csv")
    with open(path, newline="") as f:
        rd = csv.reader(f)
        head = next(rd)
        data = np.array([[float(v) for v in r] for r in rd if r])
    return {h: data[:, k] for k, h in enumerate(head)}


def figure1_strain(results, out_dir, phi=None, mu=1.0, seed=None):
    """Fig. 1(h): eta/(Tr_N eta_f) against strain for each flow, and 1(i): Tr(strain) =
    eta_ext/eta_shear, at one phi and mu (default: the median phi of the sweep)."""
    plt = _plt()
    rows = [r for r in results if float(r.get("param.mu", math.nan)) == mu]
    if not rows:
        return []
    phis = sorted({r["param.phi"] for r in rows})
    phi = phi if phi is not None else phis[len(phis) // 2]
    seed = seed if seed is not None else min(r.get("param.seed", 1) for r in rows)
    runs = {r["param.flow"]: r["directory"] for r in rows
            if r["param.phi"] == phi and r.get("param.seed", 1) == seed and isinstance(r.get("directory"), str)}
    if "shear" not in runs:
        return []
    series = {f: _read_timeseries(d) for f, d in runs.items() if os.path.exists(os.path.join(d, "timeseries.csv"))}
    written = []
    fig, ax = plt.subplots(figsize=(4.5, 3.6))
    for flow in FLOWS:
        if flow in series:
            ts = series[flow]
            ax.plot(ts["strain"], ts["eta_rel"] / NEWTONIAN_TR.get(flow, 1.0), "-", color=COLOURS[flow], lw=1,
                    label=flow)
    ax.set_yscale("log")
    ax.set_xlabel("strain")
    ax.set_ylabel(r"$\eta/(\mathrm{Tr}_N\,\eta_f)$")
    ax.set_title(f"(h) phi = {phi:g}, mu = {mu:g}, seed {seed:g}")
    ax.legend(fontsize=7)
    written += _save(fig, out_dir, f"fig1h_viscosity_strain_phi{phi:g}_mu{mu:g}")
    plt.close(fig)
    # Trouton's ratio needs an extensional run beside the shear run: none, no panel (i).
    if not any(f in series for f in ("planar", "uniaxial", "biaxial")):
        return written
    fig, ax = plt.subplots(figsize=(4.5, 3.6))
    sh = series["shear"]
    for flow in ("planar", "uniaxial", "biaxial"):
        if flow not in series:
            continue
        ts = series[flow]
        keep = (ts["strain"] > 0) & (ts["strain"] <= sh["strain"][-1])
        tr = ts["eta_rel"][keep] / np.interp(ts["strain"][keep], sh["strain"], sh["eta_rel"])
        ax.plot(ts["strain"][keep], tr, "-", color=COLOURS[flow], lw=1, label=flow)
        ax.axhline(NEWTONIAN_TR[flow], color=COLOURS[flow], ls=":", lw=1)
    ax.set_xlabel("strain")
    ax.set_ylabel("Trouton's ratio Tr (dotted: Newtonian)")
    ax.set_title(f"(i) phi = {phi:g}, mu = {mu:g}")
    ax.legend(fontsize=7)
    written += _save(fig, out_dir, f"fig1i_trouton_strain_phi{phi:g}_mu{mu:g}")
    plt.close(fig)
    return written


def contact_angles(run_dir):
    """Azimuths (in the xy plane) of the contact vectors of a run's last dump frame."""
    from . import render
    frame = render.read_dump(os.path.join(run_dir, "trajectory.lammpstrj"))[-1]
    _, _, rij, *_ = render.contacts(frame)
    return np.arctan2(rij[:, 1], rij[:, 0])


def figure3_directions(results, out_dir, bins=36):
    """Fig. 3(e, f): contact directions projected on xy for shear and planar flow, at the
    largest volume fraction of each friction (the sweep's closest to jamming), as a
    polar histogram of the projected vectors' angles. A uniform distribution on the
    sphere projects to a uniform angle distribution (dashed circle)."""
    plt = _plt()
    written = []
    for flow, panel in (("shear", "e"), ("planar", "f")):
        for mu in sorted({r["param.mu"] for r in results}):
            rows = [r for r in results if r.get("param.flow") == flow and r["param.mu"] == mu
                    and isinstance(r.get("directory"), str)
                    and os.path.exists(os.path.join(r["directory"], "trajectory.lammpstrj"))]
            if not rows:
                continue
            top = max(r["param.phi"] for r in rows)
            angles = np.concatenate([contact_angles(r["directory"]) for r in rows if r["param.phi"] == top])
            if angles.size == 0:
                continue
            angles = np.concatenate([angles, angles + np.pi])  # each contact seen from both sides
            hist, edges = np.histogram(np.mod(angles, 2 * np.pi), bins=bins, range=(0, 2 * np.pi), density=True)
            fig = plt.figure(figsize=(3.6, 3.6))
            ax = fig.add_subplot(projection="polar")
            centres = 0.5 * (edges[1:] + edges[:-1])
            ax.plot(np.append(centres, centres[0]), np.append(hist, hist[0]), "-", color=COLOURS[flow])
            ax.plot(np.linspace(0, 2 * np.pi, 200), np.full(200, 1 / (2 * np.pi)), "k--", lw=0.8)
            ax.set_title(f"({panel}) {flow}, mu = {mu:g}, phi = {top:g}: {angles.size // 2} contacts", fontsize=8)
            ax.set_yticklabels([])
            written += _save(fig, out_dir, f"fig3{panel}_contact_directions_{flow}_mu{mu:g}")
            plt.close(fig)
    return written


def fabric_at_jamming(points):
    """The scalar fabric A at each flow and friction's largest volume fraction."""
    out = {}
    for (flow, mu, phi), p in points.items():
        if "A_scalar" not in p:
            continue
        if (flow, mu) not in out or phi > out[(flow, mu)][0]:
            out[(flow, mu)] = (phi, p["A_scalar"], p.get("A_scalar_err", math.nan))
    return out


PAPER_FABRIC = {("shear", 0.0): -0.028, ("planar", 0.0): -0.029, ("shear", 1.0): -0.063, ("planar", 1.0): -0.113}


def report(fitted_eta, fitted_iv, path, fabric=None, trouton=None, takeover=None):
    lines = ["# Fitted parameters next to the paper's", "",
             "eta/eta_f = alpha (1 - phi/phi_c)^(-beta) per flow (one-sigma errors from the fit):", "",
             "| flow | mu | alpha | beta | phi_c | chi2/dof | points | phi_c at the paper's beta | paper alpha | paper beta | paper phi_c |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for (flow, mu), f in sorted(fitted_eta.items()):
        p = fits.PAPER["viscosity"].get(mu, {})
        if "error" in f:
            lines.append(f"| {flow} | {mu:g} | fit failed: {f['error']} | | | | | | | | |")
            continue
        fb = f.get("fixed_beta")
        fixed = f"{fb['phi_c']:.4f} +- {fb['phi_c_err']:.4f}" if fb else ""
        lines.append(f"| {flow} | {mu:g} | {f['alpha']:.3g} +- {f['alpha_err']:.2g} | {f['beta']:.3g} +- "
                     f"{f['beta_err']:.2g} | {f['phi_c']:.4f} +- {f['phi_c_err']:.4f} | {f['chi2_reduced']:.2g} | "
                     f"{f['points']} | {fixed} | {p.get('alpha', '')} | {p.get('beta', '')} | {p.get('phi_c', '')} |")
    if not fitted_eta:
        lines.append("| (fewer than 4 volume fractions per flow: no fit) | | | | | | | | | | |")
    lines += ["", "Extensional viscosities are divided by the Newtonian Trouton ratio (4, 3, 6) before "
              "fitting, as in the paper, so alpha is comparable across flows."]
    lines += ["", "phi(I') = phi_c/(1 + I'^(1/2)) and tau'(I') = mu1 + (mu2 - mu1)/(1 + I0/I') + I' + "
              "2.5 phi_c I'^(1/2), all flows together:", "",
              "| mu | phi_c | mu1 | mu2 | I0 | paper mu1 | paper mu2 | paper I0 |", "|---|---|---|---|---|---|---|---|"]
    for mu, f in sorted(fitted_iv.items()):
        if not f:
            lines.append(f"| {mu:g} | too few points | | | | | | |")
            continue
        t = f["tau"]
        p = fits.PAPER["stress_ratio"].get(mu, {})
        tau_txt = (" | ".join(f"{t[n]:.3g} +- {t[n + '_err']:.2g}" for n in ("mu1", "mu2", "I0"))
                   if "mu1" in t else f"fit failed: {t.get('error')} | |")
        lines.append(f"| {mu:g} | {f['phi']['phi_c']:.4f} +- {f['phi']['phi_c_err']:.4f} | {tau_txt} | "
                     f"{p.get('mu1', '')} | {p.get('mu2', '')} | {p.get('I0', '')} |")
    if trouton:
        lines += ["", "Trouton's ratio eta_ext / eta_shear (Newtonian: planar 4, uniaxial 3, biaxial 6; paper, "
                  "Figures 2c-d: approximately Newtonian up to phi ~0.62 at mu = 0 and ~0.54 at mu = 1, "
                  "biaxial reaching 7-8 there):", "",
                  "| mu | phi | flow | Tr | error |", "|---|---|---|---|---|"]
        for mu, phi, flow, tr, err in trouton:
            lines.append(f"| {mu:g} | {phi:g} | {flow} | {tr:.3g} | {err:.2g} |")
    if fabric:
        lines += ["", "Scalar fabric A at the largest volume fraction of each flow (paper: at jamming):", "",
                  "| flow | mu | phi | A | paper A at jamming |", "|---|---|---|---|---|"]
        for (flow, mu), (phi, a, err) in sorted(fabric.items()):
            lines.append(f"| {flow} | {mu:g} | {phi:g} | {a:.4f} +- {err:.4f} | {PAPER_FABRIC.get((flow, mu), '')} |")
    if takeover:
        lines += ["", "The contacts' share of each flow's stress (its scalar: shear xy, extension the normal stress "
                  "difference), and the volume fraction where it first reaches one half (paper, shear: "
                  "mu = 0 above 0.54, mu = 1 from ~0.4):", "",
                  "| flow | mu | share at each phi | phi where contacts take over | paper (shear) |",
                  "|---|---|---|---|---|"]
        for (flow, mu), (rows, crossing) in sorted(takeover.items()):
            shares = ", ".join(f"{c:.2f} ({phi:g})" for phi, c in rows)
            if crossing is not None:
                where = f"{crossing:.3f}"
            elif rows[0][1] >= 0.5:
                where = f"below {rows[0][0]:g}"
            else:
                where = f"above {rows[-1][0]:g}"
            paper = PAPER_CONTACT_TAKEOVER.get(mu, "") if flow == "shear" else ""
            lines.append(f"| {flow} | {mu:g} | {shares} | {where} | {paper} |")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return path


def make_all(results_csv, out_dir, window=None):
    """Every sweep-level figure and the report; returns the files written. `window`
    (start, end) recomputes the steady averages over another strain window."""
    results = read_table(results_csv)
    if window:
        results = rewindow(results, *window)
    points = ensemble_points(results)
    fitted = fit_all(points)
    written = figure1_strain(results, out_dir)
    written += figure2_viscosity(points, fitted, out_dir)
    written += figure2_trouton(points, out_dir)
    written += figure3_fabric(points, out_dir)
    written += figure3_directions(results, out_dir)
    w4, fitted_iv = figure4(points, out_dir)
    written += w4
    written.append(report(fitted, fitted_iv, os.path.join(out_dir, "report.md"), fabric_at_jamming(points),
                          trouton_table(points), contact_takeover(points)))
    return written


def rewindow(results, start, end):
    """The results rows with every steady mean and its block-averaged standard error
    recomputed from each run's time series over the strain window [start, end], and
    the viscous-number quantities rederived (for choosing the steady window after the
    runs). Rows whose run reached less than `end` are dropped, with a warning."""
    from .stats import block_average
    out = []
    for r in results:
        d = r.get("directory")
        if not isinstance(d, str) or not os.path.exists(os.path.join(d, "timeseries.csv")):
            continue
        ts = _read_timeseries(d)
        s = ts["strain"]
        if s[-1] < end - 1e-9:
            print(f"rewindow: {r.get('run', d)} reached strain {s[-1]:g} < {end:g}; left out")
            continue
        inside = (s >= start - 1e-9) & (s <= end + 1e-9)
        row = dict(r)
        for col, values in ts.items():
            if col in ("step", "time", "strain"):
                continue
            x = values[inside]
            try:
                mean, sem, _ = block_average(x, min_blocks=8)
            except ValueError:
                mean, sem = float(x.mean()) if x.size else math.nan, math.nan
            row[col], row[col + "_sem"] = mean, sem
        rate, eta_f = row.get("param.rate", math.nan), row.get("param.eta_f", math.nan)
        e_mag = row.get("param.strain_rate_magnitude", rate)
        tr = {"shear": 1.0, **NEWTONIAN_TR}.get(row.get("param.flow", "shear"), 1.0)
        P, eta = row.get("P", math.nan), row.get("eta_rel", math.nan)
        sigma = eta * eta_f * rate
        row["I_v"], row["tau"] = eta_f * rate / P, sigma / P
        row["I_v_prime"], row["tau_prime"] = eta_f * e_mag / P, (sigma / tr) / (P / (e_mag / rate))
        row["window_start"], row["window_end"] = start, end
        out.append(row)
    return out


# The stress parts of the time series (each law's own, observables/stress.hpp) and the
# volume fraction above which contacts carry most of the shear stress in the paper (MODEL.md:
# mu = 1 from phi ~ 0.4, mu = 0 only above 0.54).
STRESS_PARTS = ("fluid", "drag", "lub", "contact", "rep")
PAPER_CONTACT_TAKEOVER = {0.0: 0.54, 1.0: 0.40}


def flow_component(point, part, flow):
    """The flow's scalar of a stress part's mean (as observables/flow_observables.cpp's
    scalar_component: shear xy, planar yy - xx, uniaxial zz - xx, biaxial xx - zz); NaN
    where the table lacks it."""
    g = lambda c: point.get(f"{part}_{c}", math.nan)  # noqa: E731
    return {"shear": lambda: g("xy"), "planar": lambda: g("yy") - g("xx"),
            "uniaxial": lambda: g("zz") - g("xx"), "biaxial": lambda: g("xx") - g("zz")}.get(flow, lambda: math.nan)()


def contact_share(point, flow):
    """The contacts' share of the flow's stress: their scalar over the sum of every part's."""
    parts = [flow_component(point, q, flow) for q in STRESS_PARTS]
    parts = [x for x in parts if math.isfinite(x)]
    contact = flow_component(point, "contact", flow)
    total = sum(parts)
    return contact / total if parts and math.isfinite(contact) and total != 0.0 else math.nan


def contact_takeover(points):
    """Per (flow, mu): the volume fractions with the contacts' share of the flow's stress,
    and the phi where it first reaches one half, interpolated linearly between the two
    volume fractions around it (None where it is above one half at the smallest phi or
    below it at the largest: the crossing lies outside the points)."""
    out = {}
    for flow, mu in sorted({(k[0], k[1]) for k in points}):
        rows = sorted((k[2], contact_share(points[k], flow)) for k in points if k[0] == flow and k[1] == mu)
        rows = [(phi, c) for phi, c in rows if math.isfinite(c)]
        if not rows:
            continue
        crossing = None
        for (p0, c0), (p1, c1) in zip(rows, rows[1:]):
            if c0 < 0.5 <= c1:
                crossing = p0 + (0.5 - c0) * (p1 - p0) / (c1 - c0)
                break
        out[(flow, mu)] = (rows, crossing)
    return out


def trouton_table(points):
    """Tr = eta_ext / eta_shear per (mu, phi, flow) with its propagated standard error."""
    rows = []
    for (flow, mu, phi), p in sorted(points.items()):
        if flow == "shear" or ("shear", mu, phi) not in points:
            continue
        s = points[("shear", mu, phi)]
        tr = p["eta_rel"] / s["eta_rel"]
        err = tr * math.sqrt((p.get("eta_rel_err", math.nan) / p["eta_rel"]) ** 2 +
                             (s.get("eta_rel_err", math.nan) / s["eta_rel"]) ** 2)
        rows.append((mu, phi, flow, tr, err))
    return rows
