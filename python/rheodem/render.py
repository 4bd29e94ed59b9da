"""Pictures of the particles from a run's LAMMPS dump.

  snapshots   one PNG per frame: shaded spheres seen along a tilted direction,
              coloured by contact number or by particle pressure, with the edges of the
              (deforming) cell drawn
  animation   the snapshots joined by ffmpeg into an MP4 (like the paper's video)
  network     the contact-force network of a frame: contacting pairs drawn as segments
              whose width scales with the normal force k_n * overlap

Spheres are rendered by the painter's algorithm (far to near) from pre-shaded sprites
(one per distinct pixel radius), which takes about a second for N = 15,000 at the
default 900 x 900 pixels. Contacts (|r| < a1 + a2 over periodic images) come from a
KD-tree over the wrapped positions plus their images near the faces. The dump holds no
forces: the particle pressure is that of the normal contact springs,
P_i = -(1/3) sum_j r_ij . f_ij / V_i with f = k_n delta n (lubrication and tangential
parts are not in the dump and are left out; the colour bar says so).
"""
import math
import os
import shutil
import subprocess

import numpy as np
from scipy.spatial import cKDTree


def read_dump(path):
    """Frames of a rheodem (LAMMPS-style) dump: dicts with step, lattice H (columns =
    cell vectors), origin, id, type, radius and positions (sorted by id)."""
    frames = []
    with open(path) as f:
        lines = f.read().split("\n")
    k = 0
    while k < len(lines):
        if not lines[k].startswith("ITEM: TIMESTEP"):
            k += 1
            continue
        step = int(lines[k + 1])
        n = int(lines[k + 3])
        b = [list(map(float, lines[k + 5 + m].split())) for m in range(3)]
        if "abc origin" in lines[k + 4]:
            # General triclinic: one lattice vector and one origin coordinate per line.
            H = np.array([row[:3] for row in b]).T
            origin = np.array([row[3] for row in b])
        else:
            (xlo_b, xhi_b, xy), (ylo_b, yhi_b, xz), (zlo, zhi, yz) = b
            xlo = xlo_b - min(0.0, xy, xz, xy + xz)
            xhi = xhi_b - max(0.0, xy, xz, xy + xz)
            ylo = ylo_b - min(0.0, yz)
            yhi = yhi_b - max(0.0, yz)
            H = np.array([[xhi - xlo, xy, xz], [0.0, yhi - ylo, yz], [0.0, 0.0, zhi - zlo]])
            origin = np.array([xlo, ylo, zlo])
        head = lines[k + 8].split()[2:]
        data = np.loadtxt(lines[k + 9:k + 9 + n], ndmin=2)
        col = {name: m for m, name in enumerate(head)}
        order = np.argsort(data[:, col["id"]])
        data = data[order]
        frames.append({"step": step, "H": H, "origin": origin,
                       "id": data[:, col["id"]].astype(int), "type": data[:, col["type"]].astype(int),
                       "radius": data[:, col["radius"]], "x": data[:, [col["x"], col["y"], col["z"]]]})
        k += 9 + n
    if not frames:
        raise ValueError(f"{path}: no frames")
    return frames


def contacts(frame):
    """(i, j, r_ij vector from j to i, overlap) for every touching pair, over images."""
    H, x, r = frame["H"], frame["x"], frame["radius"]
    hinv = np.linalg.inv(H)
    s = (x - frame["origin"]) @ hinv.T
    s -= np.floor(s)
    xw = frame["origin"] + s @ H.T
    reach = 2 * r.max()
    # Images of particles within `reach` of a face (fractional margin per direction).
    widths = 1.0 / np.linalg.norm(hinv, axis=1)
    margin = reach / widths
    pts, idx = [xw], [np.arange(len(r))]
    for a in (-1, 0, 1):
        for b in (-1, 0, 1):
            for c in (-1, 0, 1):
                if a == b == c == 0:
                    continue
                shift = np.array([a, b, c])
                near = np.ones(len(r), bool)
                for d, m in enumerate(shift):
                    if m == 1:
                        near &= s[:, d] < margin[d]
                    elif m == -1:
                        near &= s[:, d] > 1 - margin[d]
                pts.append(xw[near] + H @ shift)
                idx.append(np.nonzero(near)[0])
    allp, alli = np.vstack(pts), np.concatenate(idx)
    tree = cKDTree(allp)
    pairs = tree.query_pairs(reach, output_type="ndarray")
    i, j = alli[pairs[:, 0]], alli[pairs[:, 1]]
    keep = i != j
    pairs, i, j = pairs[keep], i[keep], j[keep]
    rij = allp[pairs[:, 0]] - allp[pairs[:, 1]]
    dist = np.linalg.norm(rij, axis=1)
    delta = r[i] + r[j] - dist
    touch = delta > 0
    i, j, rij, delta, p0 = i[touch], j[touch], rij[touch], delta[touch], pairs[touch]
    # A pair seen through two copies (both in the image shell) is kept once, by index order.
    key = np.minimum(i, j) * len(r) + np.maximum(i, j)
    _, first = np.unique(key, return_index=True)
    return i[first], j[first], rij[first], delta[first], allp[p0[first, 0]], allp[p0[first, 1]], xw


def particle_colours(frame, quantity, k_n, found=None):
    """Per-particle colour values; `found` is contacts(frame) if already computed."""
    i, j, rij, delta, *_ = found if found is not None else contacts(frame)
    n = len(frame["radius"])
    if quantity == "contacts":
        z = np.bincount(i, minlength=n) + np.bincount(j, minlength=n)
        return z.astype(float), "contact number"
    # Normal-spring particle pressure.
    dist = np.linalg.norm(rij, axis=1)
    f = (k_n * delta)[:, None] * rij / dist[:, None]
    w = np.einsum("ij,ij->i", rij, f)  # r . f, positive for repulsion
    vol = 4.0 / 3.0 * math.pi * frame["radius"] ** 3
    p = (np.bincount(i, weights=w, minlength=n) + np.bincount(j, weights=w, minlength=n)) / (3.0 * vol)
    return p, "particle pressure from normal contact springs"


def view_matrix(elevation=20.0, azimuth=-30.0):
    """Rotation taking lab coordinates to (screen x, screen y, towards the viewer)."""
    a, e = math.radians(azimuth), math.radians(elevation)
    rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, math.cos(e), -math.sin(e)], [0, math.sin(e), math.cos(e)]])
    # Look at the xy plane from above-front: z up on screen after tilting.
    base = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]])
    return rx @ base @ rz


def _sprite(rp):
    """Lambert + ambient shading of a sphere of pixel radius rp: (intensity, mask)."""
    m = int(math.ceil(rp))
    yy, xx = np.mgrid[-m:m + 1, -m:m + 1].astype(float)
    d2 = (xx ** 2 + yy ** 2) / (rp * rp)
    mask = d2 <= 1.0
    nz = np.sqrt(np.clip(1 - d2, 0, 1))
    light = np.array([-0.4, 0.5, 0.77])
    light /= np.linalg.norm(light)
    shade = np.clip((-xx / rp) * light[0] + (-yy / rp) * light[1] + nz * light[2], 0, 1)
    return 0.25 + 0.75 * shade, mask, m


def render_frame(frame, path, colour_by="contacts", k_n=50000.0, size=900, vmax=None, title=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    found = contacts(frame)
    values, label = particle_colours(frame, colour_by, k_n, found)
    H, o = frame["H"], frame["origin"]
    xw = found[-1]
    R = view_matrix()
    corners = np.array([o + H @ np.array(c) for c in np.ndindex(2, 2, 2)])
    pc = corners @ R.T
    lo, hi = pc[:, :2].min(axis=0), pc[:, :2].max(axis=0)
    pad = 0.03 * (hi - lo).max()
    lo, hi = lo - pad, hi + pad
    scale = (size - 1) / (hi - lo).max()
    p = xw @ R.T
    px = (p[:, 0] - lo[0]) * scale
    py = (hi[1] - p[:, 1]) * scale
    w = int((hi[0] - lo[0]) * scale) + 1
    h = int((hi[1] - lo[1]) * scale) + 1
    img = np.ones((h, w, 3))
    vmax = vmax if vmax is not None else (max(6.0, values.max()) if colour_by == "contacts" else
                                          np.percentile(values[values > 0], 98) if np.any(values > 0) else 1.0)
    cmap = matplotlib.colormaps["viridis"]
    colours = cmap(np.clip(values / vmax, 0, 1))[:, :3]
    sprites = {}
    for k in np.argsort(p[:, 2]):  # far to near
        rp = frame["radius"][k] * scale
        key = round(rp, 2)
        if key not in sprites:
            sprites[key] = _sprite(rp)
        shade, mask, m = sprites[key]
        cx, cy = int(round(px[k])), int(round(py[k]))
        x0, x1, y0, y1 = cx - m, cx + m + 1, cy - m, cy + m + 1
        sx0, sy0 = max(0, -x0), max(0, -y0)
        sx1, sy1 = (2 * m + 1) - max(0, x1 - w), (2 * m + 1) - max(0, y1 - h)
        if sx1 <= sx0 or sy1 <= sy0:
            continue
        region = img[y0 + sy0:y0 + sy1, x0 + sx0:x0 + sx1]
        mk = mask[sy0:sy1, sx0:sx1]
        region[mk] = shade[sy0:sy1, sx0:sx1][mk][:, None] * colours[k]
    fig, ax = plt.subplots(figsize=(w / 150 + 1.4, h / 150 + 0.4), dpi=150)
    ax.imshow(img, extent=(lo[0], hi[0], lo[1], hi[1]), interpolation="nearest")
    for a_, b_ in [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]:
        ax.plot(pc[[a_, b_], 0], pc[[a_, b_], 1], "-", color="0.2", lw=0.8)
    ax.set_axis_off()
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, vmax))
    fig.colorbar(sm, ax=ax, fraction=0.04, pad=0.02).set_label(label, fontsize=7)
    if title:
        ax.set_title(title, fontsize=8)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    return path


def render_network(frame, path, k_n=50000.0):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    i, j, rij, delta, xa, xb, _ = contacts(frame)
    force = k_n * delta
    a, b = xa, xb  # projected on the xy plane
    fig, ax = plt.subplots(figsize=(6, 6), dpi=150)
    if len(force):
        width = 3.0 * force / force.max()
        ax.add_collection(LineCollection(np.stack([a[:, :2], b[:, :2]], axis=1), linewidths=width,
                                         colors="k", capstyle="round"))
    H, o = frame["H"], frame["origin"]
    cell = np.array([o, o + H[:, 0], o + H[:, 0] + H[:, 1], o + H[:, 1], o])
    ax.plot(cell[:, 0], cell[:, 1], "-", color="tab:red", lw=0.8)
    ax.set_aspect("equal")
    ax.autoscale()
    ax.set_xlabel("x (length units of the run)")
    ax.set_ylabel("y")
    ax.set_title(f"contact-force network, step {frame['step']}: {len(force)} contacts, "
                 f"width ~ normal force (max {force.max() if len(force) else 0:.3g})", fontsize=7)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    return path


def render_run(run_dir, out=None, colour_by="contacts", every=1, movie=True, k_n=None, size=900):
    """Snapshots of every `every`-th frame, the contact network of the last one, and an
    MP4 when ffmpeg is installed. Returns the files written."""
    import json
    dump = os.path.join(run_dir, "trajectory.lammpstrj")
    if not os.path.exists(dump):
        raise SystemExit(f"rheodem render: {dump} not found (set output.dump_interval > 0)")
    if k_n is None:
        try:
            with open(os.path.join(run_dir, "summary.json")) as f:
                k_n = json.load(f)["parameters"]["k_n"]
        except (OSError, KeyError, ValueError):
            k_n = 50000.0
    out = out or os.path.join(run_dir, "render")
    os.makedirs(out, exist_ok=True)
    frames = read_dump(dump)[::every]
    written = []
    vmax = 8.0 if colour_by == "contacts" else None
    for n, fr in enumerate(frames):
        written.append(render_frame(fr, os.path.join(out, f"frame_{n:05d}.png"), colour_by, k_n, size, vmax,
                                    title=f"step {fr['step']}"))
    written.append(render_network(frames[-1], os.path.join(out, "contact_network.png"), k_n))
    if movie and len(frames) > 1 and shutil.which("ffmpeg"):
        mp4 = os.path.join(out, "animation.mp4")
        subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-framerate", "8", "-i",
                        os.path.join(out, "frame_%05d.png"), "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                        "-pix_fmt", "yuv420p", mp4], check=True)
        written.append(mp4)
    return written
