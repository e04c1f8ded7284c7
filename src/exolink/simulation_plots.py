"""Figures of a simulated motion: coordinates, energies and the energy balance."""

from __future__ import annotations

from matplotlib.figure import Figure

from .names import is_length, tex_label

__all__ = ["plot_energy", "plot_simulation"]


def _energy_axes(sim, ax_e, ax_r) -> None:
    ax_e.plot(sim.t, sim.T, label="kinetic T", lw=1.2)
    ax_e.plot(sim.t, sim.Pi, label="potential Π", lw=1.2)
    ax_e.plot(sim.t, sim.E, label="E = T + Π", lw=1.8, color="k")
    ax_e.plot(sim.t, sim.E[0] + sim.W, label="E(0) + W (drives' work)", lw=1.2, ls="--")
    ax_e.set_ylabel("energy [J]")
    ax_e.legend(loc="best", fontsize=8)
    ax_r.plot(sim.t, sim.residual, color="C3", lw=1.2)
    ax_r.set_ylabel("E − E(0) − W [J]")
    ax_r.set_xlabel("time t [s]")
    ax_r.set_title("energy balance residual", fontsize=10)
    for ax in (ax_e, ax_r):
        ax.grid(alpha=0.3)
        ax.set_xlim(sim.t[0], sim.t[-1])


def plot_energy(sim, *, title: str = ""):
    """E, T, Π and E(0) + W over time above the balance residual E − E(0) − W [J].

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(7.5, 6), layout="constrained")
    ax_e, ax_r = fig.subplots(2, 1, sharex=True)
    _energy_axes(sim, ax_e, ax_r)
    fig.suptitle(title or f"Energy ({sim.status}: {sim.message[:80]})", fontsize=10)
    return fig


def plot_simulation(sim, *, title: str = ""):
    """Angles [rad] and lengths [m] over time, then energies and the balance residual.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(9, 9), layout="constrained")
    ax_a, ax_l, ax_e, ax_r = fig.subplots(4, 1, sharex=True)
    for k, name in enumerate(sim.coordinates):
        ax = ax_l if is_length(name) else ax_a
        ax.plot(sim.t, sim.q[:, k], label=tex_label(name), lw=1.4)
    ax_a.set_ylabel("angle [rad]")
    ax_l.set_ylabel("length ξ [m]")
    for ax in (ax_a, ax_l):
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(loc="best", fontsize=8, ncols=2)
    _energy_axes(sim, ax_e, ax_r)
    fig.suptitle(title or f"Simulation ({sim.status}): {sim.message[:90]}", fontsize=10)
    return fig
