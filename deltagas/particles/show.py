"""``deltagas show FILE``: pictures of particle states and of hydrodynamic fields.

What is drawn, by the kind of FILE
----------------------------------
* a GSD trajectory (``.gsd``, any frame), an MD checkpoint (``md.steady``, ``md.viscosity``) or an MD
  configuration (``deltagas md init``): the configuration to scale in the periodic box -- disks as circles of
  diameter sigma, coloured by the reduced kinetic energy m V^2 / (2T) = c^2 or by the reduced speed
  |V| / v0; spheres either as a slice (every sphere cut by the plane z = z0 drawn as the circle of its
  cross-section, radius (sigma^2/4 - (z - z0)^2)^(1/2)) or as a projection along z (all spheres, the nearer
  drawn over the farther);
* a GSD frame of a run resolved along x only (``TrajectoryWriter.write_resolved``: the inhomogeneous DSMC):
  v_x and v_y against x, and the slab profiles of n, u_y and T;
* a homogeneous DSMC checkpoint (velocities only, no positions): the velocity cloud (v_x, v_y) of the first
  replica and the reduced-speed histogram beside f_M;
* a hydro fields file (``fields_NNNNN.npz`` of ``deltagas hydro run``) or its output folder (``--frame``
  picks the file, default the last): n, u_x, u_y, T against x (1-d grids) or as maps (2-d grids).

Figures are written like the package's other figures (:func:`deltagas.io.save_figure`, atomic): ``--out
X.png`` or ``X.pdf``; without a suffix both.  Large configurations are rasterised inside vector formats.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

#: beyond this many particles the circles are rasterised in PDF/SVG output (the axes stay vector)
RASTER_ABOVE = 5000


def _figure_targets(out, default_stem):
    p = Path(out) if out is not None else Path(default_stem)
    if p.suffix.lower() in (".png", ".pdf", ".svg"):
        return p, None
    return p, ("png", "pdf")


# ------------------------------------------------------------------------------------ loading
def load(path, frame=-1):
    """What ``path`` holds: ("particles", ParticleFrame), ("velocities", dict) or ("fields", dict)."""
    path = Path(path)
    if not path.exists():
        raise ValueError(f"file {path} does not exist")
    if path.is_dir():
        files = sorted(path.glob("fields_*.npz"))
        if not files:
            raise ValueError(f"folder {path} holds no hydro fields_*.npz")
        n = len(files)
        if not -n <= frame < n:
            raise ValueError(f"frame must lie in [{-n}, {n - 1}] for {path} ({n} fields files), got {frame}")
        return "fields", _load_fields(files[frame])
    if path.suffix == ".gsd":
        from .trajectory import read_frame

        return "particles", read_frame(path, frame)
    if path.suffix != ".npz":
        raise ValueError(f"file must be .gsd, .npz or a hydro output folder, got {path.name}")
    with np.load(path, allow_pickle=False) as data:
        names = set(data.files)
    if "__checkpoint__" in names:
        return _load_state(path)
    if {"n", "T", "meta"} <= names:
        return "fields", _load_fields(path)
    raise ValueError(f"{path} is neither a deltagas state (checkpoint or configuration) nor a hydro fields file")


def _load_fields(path):
    with np.load(path, allow_pickle=False) as data:
        out = {k: np.asarray(data[k]) for k in data.files}
    out["meta"] = json.loads(str(out["meta"]))
    out["source"] = str(path)
    return out


def _load_state(path):
    from ..checkpoint import load_checkpoint
    from .trajectory import ParticleFrame

    state, header = load_checkpoint(path)
    kind = header.get("kind", "")
    params = header.get("parameters", {})
    if kind == "md.configuration":
        from ..md.initial import load_configuration

        c = load_configuration(path)
        return "particles", ParticleFrame(c.positions, c.velocities, np.asarray(c.box, float), c.sigma, c.mass,
                                          c.time, c.images, run={"kind": kind, "parameters": params}, source=str(path))
    if kind.startswith("md."):
        from ..md.engine import EventDrivenMD

        eng = EventDrivenMD.from_state({k[len("engine_"):]: v for k, v in state.items() if k.startswith("engine_")})
        return "particles", ParticleFrame(eng.positions, eng.velocities, eng.box.copy(), eng.sigma, eng.mass,
                                          eng.time, eng.images, step=int(header.get("extra", {}).get("step", 0)),
                                          run={"kind": kind, "parameters": params}, source=str(path))
    if kind.startswith("dsmc.") and "v" in state and np.asarray(state["v"]).ndim == 3:
        return "velocities", {"v": np.asarray(state["v"]), "kind": kind, "parameters": params, "source": str(path),
                              "step": int(header.get("extra", {}).get("step", 0))}
    raise ValueError(f"{path}: a {kind!r} checkpoint holds no particle state that can be drawn")


# ------------------------------------------------------------------------------------ drawing
def _colour_values(frame, color):
    V = frame.velocities - frame.velocities.mean(axis=0)
    c2 = np.sum(V * V, axis=1) / (2.0 * np.sum(V * V) / (frame.dim * frame.n))  # c^2 = V^2 / v0^2 (ap1.8)
    if color == "energy":
        return c2, "m V^2 / (2 T) = c^2"
    return np.sqrt(c2), "|V| / v0"


def draw_configuration(frame, out=None, color="energy", view="slice", z=None, dpi=150):
    """Draw a :class:`~deltagas.particles.trajectory.ParticleFrame` to scale; returns (files, description)."""
    from matplotlib.collections import EllipseCollection

    from ..io import pyplot, save_figure

    if color not in ("energy", "speed"):
        raise ValueError(f"color must be energy or speed, got {color!r}")
    if view not in ("slice", "projection"):
        raise ValueError(f"view must be slice or projection, got {view!r}")
    plt = pyplot()
    vals, label = _colour_values(frame, color)
    L = frame.box
    pos = np.mod(frame.positions, L)
    sig = frame.sigma
    diam = np.full(frame.n, sig)
    what = f"{frame.n} {'disks' if frame.dim == 2 else 'spheres'}"
    if frame.dim == 3:
        if view == "slice":
            z0 = 0.5 * L[2] if z is None else float(z)
            dz = (pos[:, 2] - z0 + 0.5 * L[2]) % L[2] - 0.5 * L[2]  # nearest image in z
            cut = np.abs(dz) < 0.5 * sig
            diam = 2.0 * np.sqrt(np.maximum(0.25 * sig**2 - dz[cut] ** 2, 0.0))
            pos, vals = pos[cut], vals[cut]
            what += f", slice z = {z0:.4g} ({cut.sum()} cut)"
        else:
            order = np.argsort(pos[:, 2])  # far (small z) first, near drawn over it
            pos, vals, diam = pos[order], vals[order], diam[order]
            what += ", projection along z"
    w = 7.0
    fig, ax = plt.subplots(figsize=(w + 1.2, w * L[1] / L[0]))
    ec = EllipseCollection(diam, diam, np.zeros(diam.size), units="xy", offsets=pos[:, :2],
                           offset_transform=ax.transData, cmap="viridis", linewidths=0)
    ec.set_array(vals)
    if vals.size:
        ec.set_clim(0.0, float(np.quantile(vals, 0.995)) or 1.0)
    if diam.size > RASTER_ABOVE:
        ec.set_rasterized(True)
    ax.add_collection(ec)
    ax.plot([0, L[0], L[0], 0, 0], [0, 0, L[1], L[1], 0], color="0.3", lw=0.6)
    ax.set_xlim(0, L[0])
    ax.set_ylim(0, L[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x / sigma" if sig == 1.0 else "x")
    ax.set_ylabel("y / sigma" if sig == 1.0 else "y")
    fig.colorbar(ec, ax=ax, label=label, fraction=0.046, pad=0.02)
    run = frame.run or {}
    par = run.get("parameters", {})
    desc = ", ".join(f"{k} = {par[k]:g}" for k in ("alpha", "phi") if isinstance(par.get(k), (int, float)))
    t = f", t = {frame.time:.6g}" if frame.time is not None else ""
    ax.set_title(f"{Path(frame.source).name} frame {frame.frame} (step {frame.step}{t}): {what}"
                 + (f"\n{desc}" if desc else ""), fontsize=9)
    fig.tight_layout()
    target, formats = _figure_targets(out, Path(frame.source).with_name(f"{Path(frame.source).stem}_frame{frame.frame}"))
    return save_figure(fig, target, formats, dpi=dpi), what


def draw_phase_space(frame, out=None, color="energy", dpi=150):
    """A frame resolved along x only (the inhomogeneous DSMC): v_x and v_y against x, and the local density,
    mean v_y and temperature in 32 slabs."""
    from ..io import pyplot, save_figure

    plt = pyplot()
    vals, label = _colour_values(frame, color)
    x = np.mod(frame.positions[:, 0], frame.box[0])
    v = frame.velocities
    fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    m = min(frame.n, 40000)
    for a, comp in zip(ax[0], (0, 1)):
        sc = a.scatter(x[:m], v[:m, comp], s=1, c=vals[:m], cmap="viridis", rasterized=True)
        a.set_ylabel(f"v_{'xy'[comp]}")
    fig.colorbar(sc, ax=ax[0].tolist(), label=label)
    nb = 32
    b = np.minimum((x / frame.box[0] * nb).astype(int), nb - 1)
    cnt = np.bincount(b, minlength=nb)
    uy = np.bincount(b, v[:, 1], nb) / np.maximum(cnt, 1)
    vv = np.sum((v - v.mean(axis=0)) ** 2, axis=1)
    temp = frame.mass * (np.bincount(b, vv, nb) / np.maximum(cnt, 1)) / frame.dim
    mid = (np.arange(nb) + 0.5) * frame.box[0] / nb
    ax[1, 0].plot(mid, cnt / cnt.mean(), "k.-", label="n / <n>")
    ax[1, 0].plot(mid, temp / temp.mean(), "C3.-", label="T / <T>")
    ax[1, 0].legend(fontsize=8)
    ax[1, 1].plot(mid, uy, "C0.-")
    ax[1, 1].set_ylabel("u_y")
    for a in ax[1]:
        a.set_xlabel("x")
    fig.suptitle(f"{Path(frame.source).name} frame {frame.frame} (step {frame.step}): {frame.n} particles resolved "
                 f"along x", fontsize=9)
    target, formats = _figure_targets(out, Path(frame.source).with_name(f"{Path(frame.source).stem}_frame{frame.frame}"))
    return save_figure(fig, target, formats, dpi=dpi), f"{frame.n} particles resolved along x (phase space)"


def draw_velocities(state, out=None, dpi=150):
    """The velocity cloud of the first replica and the reduced-speed histogram of all, beside f_M."""
    from ..io import pyplot, save_figure
    from .distribution import VelocityHistogram, speed_density

    plt = pyplot()
    v = state["v"]
    R, N, d = v.shape
    h = VelocityHistogram()
    rows = h.rows(v)
    speed = rows[:, :h.n_speed].sum(axis=0) / (rows[:, 3 * h.n_speed].sum() * h.dc)
    V = v[0] - v[0].mean(axis=0)
    v0 = math.sqrt(2.0 * np.sum(V * V) / (d * N))
    c = V / v0
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.8))
    m = min(N, 20000)
    ax[0].scatter(c[:m, 0], c[:m, 1], s=1, c=np.sum(c[:m] ** 2, axis=1), cmap="viridis", rasterized=True)
    ax[0].set_aspect("equal")
    ax[0].set_xlabel("c_x = V_x / v0")
    ax[0].set_ylabel("c_y")
    e = h.speed_edges
    mid = 0.5 * (e[1:] + e[:-1])
    ax[1].semilogy(mid, speed, "ko", ms=2.5, label=f"{R} x {N} velocities")
    ax[1].semilogy(mid, speed_density(mid, d), "C0-", label="f_M")
    ax[1].set_xlabel("|c|")
    ax[1].set_ylabel("P(|c|)")
    ax[1].legend(fontsize=8)
    fig.suptitle(f"{Path(state['source']).name}: {state['kind']} at step {state['step']} (d = {d}, no positions: "
                 f"a homogeneous DSMC)", fontsize=9)
    fig.tight_layout()
    target, formats = _figure_targets(out, Path(state["source"]).with_name(Path(state["source"]).stem + "_velocities"))
    return save_figure(fig, target, formats, dpi=dpi), f"{R} x {N} DSMC velocities (d = {d})"


def draw_fields(fields, out=None, dpi=150):
    """n, u_x, u_y, T of a hydro fields file: curves against x (1-d) or maps (2-d)."""
    from ..io import pyplot, save_figure

    plt = pyplot()
    names = [k for k in ("n", "ux", "uy", "T") if k in fields]
    shape = np.asarray(fields["n"]).shape
    x = np.asarray(fields["x"])
    meta = fields.get("meta", {})
    if len(shape) == 1:
        fig, ax = plt.subplots(len(names), 1, figsize=(7, 1.9 * len(names)), sharex=True)
        for a, k in zip(np.atleast_1d(ax), names):
            a.plot(x, fields[k], "k-", lw=1)
            a.set_ylabel(k)
        np.atleast_1d(ax)[-1].set_xlabel("x")
    else:
        y = np.asarray(fields["y"])
        fig, ax = plt.subplots(2, 2, figsize=(10, 8))
        for a, k in zip(ax.ravel(), names):
            im = a.pcolormesh(x, y, np.asarray(fields[k]), shading="auto", cmap="viridis")  # meshgrid coordinates
            a.set_aspect("equal")
            a.set_title(k)
            fig.colorbar(im, ax=a)
    t = float(np.asarray(fields.get("t", meta.get("t", 0.0))))
    fig.suptitle(f"{Path(fields['source']).name}: hydrodynamic fields at t = {t:.6g}", fontsize=9)
    fig.tight_layout()
    src = Path(fields["source"])
    target, formats = _figure_targets(out, src.with_name(src.stem))
    return save_figure(fig, target, formats, dpi=dpi), f"hydro fields {shape} at t = {t:.6g}"


def show(path, frame=-1, out=None, color="energy", view="slice", z=None, dpi=150) -> dict:
    """Draw ``path`` (see the module docstring); returns {"files": [...], "what": ...}."""
    kind, obj = load(path, frame)
    if kind == "particles" and obj.resolved_axes == 1:
        files, what = draw_phase_space(obj, out, color, dpi)
    elif kind == "particles":
        files, what = draw_configuration(obj, out, color, view, z, dpi)
    elif kind == "velocities":
        files, what = draw_velocities(obj, out, dpi)
    else:
        files, what = draw_fields(obj, out, dpi)
    return {"files": [str(f) for f in files], "what": what, "kind": kind}
