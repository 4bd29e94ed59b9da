"""Command line of the analysis: `rheodem plot DIR` and `rheodem fit DIR` call this.

  plot DIR   a sweep directory (with results.csv): the paper's figures and report.md
             in DIR/figures; a run directory (with timeseries.csv): its own plots
  fit DIR    the fits of a sweep's results table, printed as the Markdown report
  render DIR snapshots of a run's dump (shaded spheres coloured by contact number or
             particle pressure, the cell drawn), an MP4 (ffmpeg) and the contact network
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from rheodem import figures  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(prog="rheodem", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("plot", help="figures of a sweep or of one run")
    p.add_argument("dir")
    p.add_argument("-o", "--output", help="figure directory (default DIR/figures or DIR/plots)")
    p.add_argument("--window", type=float, nargs=2, metavar=("START", "END"),
                   help="recompute steady averages over this strain window (default: each run's)")
    f = sub.add_parser("fit", help="fit a sweep's results table and print the report")
    f.add_argument("dir")
    f.add_argument("--window", type=float, nargs=2, metavar=("START", "END"),
                   help="recompute steady averages over this strain window (default: each run's)")
    r = sub.add_parser("render", help="pictures and animation of a run's particles")
    r.add_argument("dir")
    r.add_argument("-o", "--output", help="directory (default DIR/render)")
    r.add_argument("--colour", choices=("contacts", "pressure"), default="contacts")
    r.add_argument("--every", type=int, default=1, help="render every K-th frame")
    r.add_argument("--size", type=int, default=900, help="picture size in pixels")
    r.add_argument("--no-movie", action="store_true")
    a = ap.parse_args(argv)
    if a.command == "render":
        from rheodem import render
        written = render.render_run(a.dir, out=a.output, colour_by=a.colour, every=a.every,
                                    movie=not a.no_movie, size=a.size)
        print(f"{len(written)} files in {os.path.dirname(written[0])}"
              + (" (animation.mp4)" if written[-1].endswith(".mp4") else " (no ffmpeg: no animation)"))
        return 0
    results = os.path.join(a.dir, "results.csv")
    if a.command == "plot":
        if os.path.exists(results):
            out = a.output or os.path.join(a.dir, "figures")
            written = figures.make_all(results, out, window=a.window)
            print(f"{len(written)} files in {out} (report: {os.path.join(out, 'report.md')})")
            return 0
        if os.path.exists(os.path.join(a.dir, "timeseries.csv")):
            import rheodem_plot
            for path in rheodem_plot.plot_run(a.dir):
                print(path)
            return 0
        sys.exit(f"rheodem plot: {a.dir} holds neither results.csv (a sweep) nor timeseries.csv (a run)")
    if not os.path.exists(results):
        sys.exit(f"rheodem fit: {results} not found (run `rheodem sweep` first)")
    out = a.dir
    rows = figures.read_table(results)
    if a.window:
        rows = figures.rewindow(rows, *a.window)
    points = figures.ensemble_points(rows)
    fitted = figures.fit_all(points)
    fitted_iv = {mu: figures.fit_viscous_number(points, mu) for mu in sorted({k[1] for k in points})}
    path = figures.report(fitted, fitted_iv, os.path.join(out, "fits.md"), figures.fabric_at_jamming(points),
                          figures.trouton_table(points), figures.contact_takeover(points))
    with open(path) as fh:
        print(fh.read(), end="")
    return 0


def guarded(argv=None):
    """main(), with damaged or missing inputs reported in one line instead of a traceback."""
    try:
        return main(argv)
    except (OSError, ValueError, KeyError, IndexError) as e:  # json.JSONDecodeError is a ValueError
        command = (argv or sys.argv[1:] or ["rheodem"])[0]
        detail = f"missing field {e}" if isinstance(e, KeyError) else str(e)
        print(f"rheodem {command}: {detail}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(guarded())
