"""Plots and animation of a simulation result (matplotlib object API, no backend switch).

``plot_histories`` draws the time histories (twist, hinge angles, tip
deflections, lift, root bending moment) into one PNG. ``write_animation``
draws the wing surfaces (panel corners) and the shed wake (ring vertex rows)
of every snapshot in 3-D and writes a GIF with ``PillowWriter``; frames are
subsampled to at most ``max_frames``. Both write atomically: the figure via
``zfold_mbs.io.save_figure``, the GIF to a temporary name in the target folder
and then ``os.replace``.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from zfold_mbs.io import save_figure
from zfold_mbs.figures import new_figure, subplots

__all__ = ["plot_histories", "write_animation"]


def plot_histories(histories: dict, path: str | os.PathLike, title: str = "") -> Path:
    """Four-panel PNG of the time histories of :class:`zfold_mbs.simulation.run.SimulationResult`."""
    t = histories["t"]
    fig, ax = subplots(4, 1, figsize=(7.5, 9.0), sharex=True)
    for k in sorted(c for c in histories if c.endswith("_twist_deg")):
        ax[0].plot(t, histories[k], label=k.split("_")[0])
    ax[0].set_ylabel("tip twist [deg]")
    for k in sorted(c for c in histories if c.startswith("theta")):
        ax[1].plot(t, histories[k], label=k.replace("_deg", ""))
    ax[1].set_ylabel("hinge angle [deg]")
    for k in sorted(c for c in histories if c.endswith("_dz_m")):
        ax[2].plot(t, histories[k], label=k.split("_")[0])
    ax[2].set_ylabel("tip dz [m]")
    ax[3].plot(t, histories["lift_N"], label="lift [N]")
    ax[3].plot(t, histories["root_bending_moment_Nm"], label="root bending [N m]")
    ax[3].set_ylabel("load")
    ax[3].set_xlabel("t [s]")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="upper right")
    if title:
        ax[0].set_title(title)
    fig.tight_layout()
    out = save_figure(fig, path, dpi=110)
    return out


def write_animation(snapshots: list, path: str | os.PathLike, max_frames: int = 60, fps: int = 10,
                    title: str = "") -> Path:
    """GIF of wing and wake (snapshots of ``SimulationResult.snapshots``)."""
    from matplotlib.animation import PillowWriter

    path = Path(path)
    if not snapshots:
        raise ValueError("no snapshots to animate")
    step = max(1, len(snapshots) // max_frames)
    frames = snapshots[::step]
    pts = [np.concatenate([s.reshape(-1, 3) for s in f["surfaces"] + f["wake"]]) for f in frames]
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    fig = new_figure(figsize=(6.0, 4.5))
    ax = fig.add_subplot(projection="3d")
    writer = PillowWriter(fps=fps)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".gif", dir=path.parent)
    os.close(fd)
    # one set of axes for all frames (limits, labels and ticks are the same): each frame only
    # replaces the wireframes and the title (clearing the axes rebuilt every tick, 2/3 of the cost)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    drawn: list = []
    try:
        with writer.saving(fig, tmp, dpi=60):
            for f in frames:
                for artist in drawn:
                    artist.remove()
                drawn = [ax.plot_wireframe(c[..., 0], c[..., 1], c[..., 2], color="tab:blue", linewidth=0.6)
                         for c in f["surfaces"]]
                drawn += [ax.plot_wireframe(g[..., 0], g[..., 1], g[..., 2], color="tab:gray", linewidth=0.3)
                          for g in f["wake"] if len(g) > 1]
                ax.set_xlim(lo[0], hi[0])
                ax.set_ylim(lo[1], hi[1])
                ax.set_zlim(min(lo[2], -0.1), max(hi[2], 0.1))
                ax.set_title(f"{title} t = {f['t']:.2f} s".strip(), fontsize=9)
                writer.grab_frame()
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path
