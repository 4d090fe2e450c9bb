"""Figures of the heat-shield pipelines (matplotlib, Agg): one function per figure."""

from __future__ import annotations

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

__all__ = [
    "layer_temperatures_figure",
    "contact_conductance_figure",
    "states_figure",
    "R_vs_N_figure",
    "R_vs_n_figure",
    "pareto_figure",
    "sway_states_figure",
    "pareto_front",
]

_STYLE = {"paper": ("k", "-", "o"), "coupled": ("tab:red", "--", "s"),
          "finite": ("tab:blue", ":", "^")}


def layer_temperatures_figure(ds: xr.Dataset):
    """Layer temperatures of the deployed and swayed states for each model."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8), sharey=True)
    for ax, state in zip(axes, ds.state.values, strict=True):
        for model in ds.model.values:
            c, ls, mk = _STYLE.get(str(model), ("gray", "-", "."))
            T = ds.T.sel(model=model, state=state)
            R = float(ds.R.sel(model=model, state=state))
            ax.plot(ds.layer, T, color=c, ls=ls, marker=mk, ms=4,
                    label=f"{model} (R = {R:.4g} m$^2$ K W$^{{-1}}$)")
        ax.set_title(f"{state} (N = {int(ds.N_open.sel(state=state))} open layers)")
        ax.set_xlabel("layer (0: hot side)")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("temperature [K]")
    fig.suptitle("Layer temperatures of the heat shield")
    fig.tight_layout()
    return fig


def contact_conductance_figure(ds: xr.Dataset, R_paper, R_merged: float):
    """R of the swayed state vs the contact conductance of its collapsed gaps."""
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.semilogx(ds.h_contact, ds.R_swayed_vs_h, "tab:red", marker="s", ms=3,
                label="swayed, coupled eps(T), k(T)")
    ax.axhline(R_merged, color="tab:red", ls=":", label="h_c -> inf (layers merged), coupled")
    ax.axhline(float(R_paper[1]), color="k", ls="-", lw=1, label="Eq. Thermal_R, N = N_open")
    ax.axhline(float(ds.R.sel(model="coupled", state="deployed")), color="tab:gray", ls="--",
               label="deployed, coupled")
    ax.set_xlabel("contact conductance h_c [W m$^{-2}$ K$^{-1}$]")
    ax.set_ylabel("R [m$^2$ K W$^{-1}$]")
    ax.set_title("Collapsed gaps: from insulating to merged layers")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def states_figure(stack, states, names):
    """Cross-sections (plane x = middle) of the shield states from origami_core."""
    fig, axes = plt.subplots(1, len(states), figsize=(4.5 * len(states), 3.2), sharey=True)
    axes = np.atleast_1d(axes)
    cmap = plt.get_cmap("viridis")
    for ax, st, name in zip(axes, states, names, strict=True):
        cs = st.cross_section()
        for pts, layer in zip(cs.polylines, cs.layer, strict=True):
            ax.plot(pts[:, 0], pts[:, 1], color=cmap(layer / max(stack.n_layers - 1, 1)), lw=1.5)
        ax.set_title(f"{name}: {st.n_open_layers} open layers")
        ax.set_xlabel("y [m]")
    axes[0].set_ylabel("z [m]")
    fig.suptitle("Heat-shield states (origami_core Stack, eta = 90 deg)")
    fig.tight_layout()
    return fig


def R_vs_N_figure(ds: xr.Dataset, n: int = 3):
    """Paper Fig. Application(e) left: R vs N at n links per gap, with the sway states."""
    n = int(ds.n.values[np.argmin(np.abs(ds.n.values - n))])
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(ds.N, ds.R_paper_deployed.sel(n=n), "k-o", ms=4, label="Eq. Thermal_R")
    ax.plot(ds.N, ds.R_coupled_deployed.sel(n=n), color="tab:red", ls="--", marker="s", ms=4,
            label="coupled eps(T), k(T)")
    sw = int(ds.attrs.get("sway_design", 7))
    ax.plot(ds.N_open_sway, ds.R_coupled_sway.sel(n=n), "x", color="tab:blue", ms=5,
            label=f"sway states of the {sw}-layer design (coupled, h_c = "
                  f"{ds.attrs.get('h_contact_W_per_m2K', float('nan')):g})")
    ax.set_xlabel("number of layers N (open layers for sway states)")
    ax.set_ylabel("R [m$^2$ K W$^{-1}$]")
    ax.set_title(f"Thermal resistance vs layers, n = {n} links per gap")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def R_vs_n_figure(ds: xr.Dataset, N_values=(5, 7)):
    """Paper Fig. Application(e) right: R vs n, with the links' share of the heat."""
    fig, ax = plt.subplots(figsize=(8.0, 4.2), layout="constrained")
    colors = ("tab:blue", "tab:orange", "tab:purple", "tab:brown")
    for k, N in enumerate(N_values):
        if N not in ds.N.values:
            continue
        c = colors[k % len(colors)]  # one colour per N; line style: the model
        ax.plot(ds.n, ds.R_paper_deployed.sel(N=N), "-", color=c, lw=1.8,
                label=f"N = {N}, Eq. Thermal_R")
        ax.plot(ds.n, ds.R_coupled_deployed.sel(N=N), "--", color=c, lw=1.4,
                label=f"N = {N}, coupled solve")
    ax.set_xlabel("links per gap n")
    ax.set_ylabel("R [m$^2$ K W$^{-1}$]")
    ax2 = ax.twinx()
    ax2.plot(ds.n, 100 * ds.link_share_paper, color="tab:green", lw=1,
             label="share of heat through links (right axis)")
    ax2.set_ylabel("share of heat through links [%]", color="tab:green")
    ax2.set_ylim(0, 100)
    ax.set_title("Thermal resistance vs links per gap (cf. paper Fig. Application(e), right)",
                 fontsize=10)
    handles = ax.get_legend_handles_labels()
    extra = ax2.get_legend_handles_labels()
    ax.legend(handles[0] + extra[0], handles[1] + extra[1], fontsize=8, loc="upper left",
              bbox_to_anchor=(1.16, 1.0))
    return fig


def pareto_front(benefit: np.ndarray, links: np.ndarray) -> np.ndarray:
    """Mask of designs not dominated in (maximise R, maximise link count)."""
    b = np.asarray(benefit).ravel()
    c = np.asarray(links).ravel()
    dominated = ((b[None, :] >= b[:, None]) & (c[None, :] >= c[:, None])
                 & ((b[None, :] > b[:, None]) | (c[None, :] > c[:, None]))).any(axis=1)
    return ~dominated.reshape(np.shape(benefit))


def pareto_figure(ds: xr.Dataset):
    """R against link count (stiffness) and link mass of every deployed design."""
    dep = ds.n_collapsed.values == 0
    R = ds.R_coupled.values[dep]
    N = ds.N_design.values[dep]
    n = ds.n.values
    links = n[None, :] * (N[:, None] - 1)
    mass = ds.link_mass.values[dep]
    front = pareto_front(R, links)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    sc = ax.scatter(links.ravel(), R.ravel(), c=np.repeat(N, len(n)), s=4, cmap="viridis")
    order = np.argsort(links[front])
    ax.plot(links[front][order], R[front][order], "r-", lw=1.2,
            label="Pareto front: no design has more links and a higher R")
    fig.colorbar(sc, ax=ax, label="layers N")
    ax.set_xlabel("links in the shield n (N - 1)")
    ax.set_ylabel("R [m$^2$ K W$^{-1}$] (coupled eps(T), k(T))")
    ax.set_yscale("log")
    kg_per_link = float(mass.ravel()[np.argmax(links.ravel())] / max(links.max(), 1))
    sec = ax.secondary_xaxis("top", functions=(lambda x: x * kg_per_link,
                                               lambda m: m / max(kg_per_link, 1e-300)))
    sec.set_xlabel("link mass [kg]")
    ax.set_title("Trade: thermal resistance vs links (stiffness) and their mass", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def sway_states_figure(ds: xr.Dataset, n: int = 3):
    """R of every sway state of the design (coupled, finite h_c) vs its open-layer count."""
    n = int(ds.n.values[np.argmin(np.abs(ds.n.values - n))])
    fig, ax = plt.subplots(figsize=(5.5, 4))
    No = ds.N_open_sway.values
    ax.plot(No, ds.R_paper_sway.sel(n=n), "ko", mfc="none", label="Eq. Thermal_R (merged)")
    jitter = (np.arange(len(No)) % 7 - 3) * 0.03
    ax.plot(No + jitter, ds.R_coupled_sway.sel(n=n), "x", color="tab:red",
            label="coupled, every subset of collapsed gaps")
    ax.set_xlabel("open layers N_open")
    ax.set_ylabel("R [m$^2$ K W$^{-1}$]")
    ax.set_title(f"Sway states of the {int(ds.attrs.get('sway_design', 7))}-layer design, "
                 f"n = {n}")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
