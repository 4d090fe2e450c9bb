"""Coupled per-layer energy balance of a multilayer shield, solved by a batched Newton method.

Model
-----
Layers 0 .. N-1 are thin isothermal plates; layer 0 is held at T_hot and
layer N-1 at T_cold (``cold_boundary="fixed"``) or rejects its heat to space
from its outer face (``"radiating"``: eps_out sigma (T^4 - T_env^4)).  Gap g
lies between layers g and g+1 and carries, per unit plate area,

* radiation between the facing grey surfaces (:func:`thermal.radiation.grey_gap`),
  with view factor F_g (1 for infinite plates; < 1 lets part of each plate's
  emission escape through the rim to space at T_env);
* conduction through its n_g links of length d, width w, thickness t:
  (n_g w t / (d A)) (K(T_g) - K(T_g+1)) with K(T) = int_0^T k dT', the
  conductivity integral (exact Fourier conduction along a link with k(T));
* for a gap collapsed by the sway mode: contact conductance h_c (T_g - T_g+1)
  plus radiation across the touching faces (F = 1); its links lie folded in
  the contact and are counted in h_c.  ``h_contact = inf`` merges the two
  layers into one (the limit h_c -> infinity, checked in the tests).

Every inner layer balances heat in from below against heat out above (and,
for F < 1, the rim losses hidden in the radiosity fluxes).  Emissivity and
conductivity may depend on temperature (:mod:`thermal.materials`) or be
constants per gap.  With constant eps and k, F = 1 and no contact the gap
fluxes are all equal and sum (telescope) to the paper's Eq. Thermal_R exactly.

Solver
------
All configurations of a batch are padded to the largest layer count; the
Jacobian of each configuration is tridiagonal (a layer couples only to its
neighbours) and is solved by a vectorised Thomas sweep over the layer index.
Newton steps are projected onto the physical box
[min(T_cold, T_env), max(T_hot, T_env)] (a maximum principle: fluxes carry
heat from hot to cold) and damped by backtracking on the max-norm of the
residual.  The initial guess comes from three fixed-point sweeps of a series
network of secant conductances.  A configuration converges when its largest
layer residual is below ``rtol`` times its largest gap flux or below the
round-off floor 64 eps_mach |J_ii| T_max; otherwise :class:`ConvergenceError`
says which configuration failed and why.  Nothing returns NaN: R is +inf only
where no heat reaches the cold side (e.g. eps(0 K) = 0 and no links).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from origami_core.cases import CaseError
from origami_core.validation import ConvergenceError, check_range

from .checks import check_count, check_emissivity, check_positive, check_temperatures
from .constants import PAPER_SHIELD, SIGMA, T_SPACE
from .materials import ConstantConductivity, ConstantEmissivity
from .radiation import grey_gap

__all__ = ["LayerSolution", "ConvergenceError", "solve_layers"]

Array = NDArray[np.float64]
_EPS = np.finfo(float).eps


@dataclass(frozen=True)
class LayerSolution:
    """Steady state of a batch of shields; batch shape ``S``, ``L`` layers, ``G = L - 1`` gaps.

    Attributes
    ----------
    T : (S + (L,)) layer temperatures [K] (layers past a configuration's N
        repeat its cold-side temperature; merged layers share one value).
    n_layers : (S) layers per configuration as given.
    n_effective : (S) layers left after merging gaps with infinite contact conductance.
    q_gap : (S + (G,)) heat per unit area leaving the lower layer of each gap [W/m^2]
        (0 past the last gap); the sum of ``q_rad``, ``q_link`` and ``q_contact``.
    q_hot, q_cold : (S) heat leaving the hot layer / reaching the cold layer [W/m^2].
    R : (S) thermal resistance (T_hot - T_cold) / q_cold [m^2 K/W].
    link_share : (S) share of the heat carried by links, summed over the gaps.
    T_cold : (S) the cold-side temperature (solved for ``cold_boundary="radiating"``).
    iterations, residual : (S) Newton iterations and final residual relative to the
        largest gap flux.
    rescue_steps : (S) iterations where the Newton direction did not descend and a
        fixed-point step was taken instead.
    wall_time_s : solve time of the whole batch [s].
    """

    T: Array
    n_layers: NDArray[np.int64]
    n_effective: NDArray[np.int64]
    q_gap: Array
    q_rad: Array
    q_link: Array
    q_contact: Array
    q_hot: Array
    q_cold: Array
    R: Array
    link_share: Array
    T_cold: Array
    iterations: NDArray[np.int64]
    residual: Array
    wall_time_s: float
    rescue_steps: NDArray[np.int64] | None = None

    def stats(self) -> dict[str, Any]:
        """Solver statistics for Dataset attrs."""
        return dict(solver="batched Newton, tridiagonal Thomas sweep",
                    n_configurations=int(self.R.size),
                    newton_iterations_max=int(np.max(self.iterations, initial=0)),
                    newton_iterations_mean=float(np.mean(self.iterations)) if self.R.size else 0.0,
                    residual_max=float(np.max(self.residual, initial=0.0)),
                    rescue_steps_total=int(np.sum(self.rescue_steps))
                    if self.rescue_steps is not None else 0,
                    solve_wall_time_s=float(self.wall_time_s))


# ------------------------------------------------------------------ input handling

def _per_gap(name: str, value: ArrayLike, G: int) -> Array:
    """A per-gap argument as an array whose last axis is G or 1 (scalars become (1,))."""
    arr = np.asarray(value)
    if arr.ndim == 0:
        arr = arr[None]
    if arr.shape[-1] not in (1, G):
        raise CaseError(f"{name} has {arr.shape[-1]} values along its last (gap) axis; "
                        f"allowed: 1 or {G} (= max(n_layers) - 1)")
    return arr


def _is_model(x: Any, attr: str) -> bool:
    return hasattr(x, attr) and callable(x)


def _check_conductivity(value: ArrayLike) -> Array:
    """Per-gap conductivities [W/m/K] as a float array, each in [0, inf)."""
    k = np.asarray(value, dtype=float)
    check_range("conductivity", k, 0.0, np.inf, hi_open=True, unit="W/m/K")
    return k


def _model_or_values(name: str, value: Any, attr: str, constant: type, G: int,
                     check: Any) -> tuple[Any, Array]:
    """A material property given as a model of :mod:`thermal.materials` (one with ``attr``)
    or as per-gap values: ``(model, values)`` with ``model`` None for constants (a
    constant model becomes its value) and ``values`` the per-gap array (ones for a model)."""
    if _is_model(value, attr):
        if isinstance(value, constant):
            return None, np.full(1, value.value)
        return value, np.ones(1)
    return None, check(_per_gap(name, value, G))


class _Gaps:
    """Arrays of one batch: (B,) per configuration, (B, L) per layer, (B, L - 1) per gap."""

    def __init__(self, **arrays: Array):
        self.__dict__.update(arrays)

    def take(self, idx: NDArray) -> _Gaps:
        return _Gaps(**{k: v[idx] for k, v in self.__dict__.items()})

    def crop(self, L: int, L_full: int) -> _Gaps:
        """Keep the first L layers (and L - 1 gaps) of arrays padded to L_full layers."""
        out = {}
        for k, v in self.__dict__.items():
            if v.ndim == 2 and v.shape[1] == L_full:
                v = v[:, :L]
            elif v.ndim == 2 and v.shape[1] == L_full - 1:
                v = v[:, :L - 1]
            out[k] = v
        return _Gaps(**out)


# ------------------------------------------------------------------------ physics

def _props(T: Array, g: _Gaps, eps_model, k_model):
    """Emissivity of each gap's two faces, conductivity integral at each layer, and slopes."""
    if eps_model is None:
        ea = eb = g.eps
        dea = deb = 0.0
    else:
        e, de = eps_model(T), eps_model.slope(T)
        ea, eb, dea, deb = e[:, :-1], e[:, 1:], de[:, :-1], de[:, 1:]
    if k_model is None:
        K = None
        Ka, Kb, ka, kb = g.k * T[:, :-1], g.k * T[:, 1:], g.k, g.k
    else:
        K, k = k_model.integral(T)
        Ka, Kb, ka, kb = K[:, :-1], K[:, 1:], k[:, :-1], k[:, 1:]
    return ea, eb, dea, deb, Ka, Kb, ka, kb


def _evaluate(T: Array, g: _Gaps, eps_model, k_model, sigma: float, want_jac: bool = True):
    """Residual (B, L), tridiagonal Jacobian (sub, diag, sup) and the gap fluxes at T."""
    ea, eb, dea, deb, Ka, Kb, ka, kb = _props(T, g, eps_model, k_model)
    T3 = T**3
    x = sigma * (T3 * T - g.T_env4[:, None])
    # Eq. Thermal_R per gap: grey-body radiation sigma (Ta^4 - Tb^4) / (1/ea + 1/eb - 1)
    # (with view factor F and eps(T)) plus link conduction n k w t / d (Ka - Kb: the
    # conductivity integral for k(T)); collapsed gaps add contact conductance h
    ex = grey_gap(x[:, :-1], x[:, 1:], ea, eb, g.F)
    act = g.active
    qa, qb = ex.qa * act, ex.qb * act
    qlink = g.C * (Ka - Kb)
    qcon = g.h * (T[:, :-1] - T[:, 1:])
    c = qlink + qcon
    out_a = qa + c  # heat leaving the lower layer of each gap
    in_b = c - qb  # heat arriving at the upper layer
    B, L = T.shape
    F = np.zeros((B, L))
    F[:, 1:] = in_b
    F[:, :-1] -= out_a
    F -= g.eps_out[:, None] * x * g.radiating
    F *= g.free
    flux = dict(q_rad=qa, q_link=qlink, q_contact=qcon, out_a=out_a, in_b=in_b)
    if not want_jac:
        return F, None, flux
    dx = 4.0 * sigma * T3
    dxa, dxb = dx[:, :-1], dx[:, 1:]
    dqa_a = (ex.qa_xa * dxa + ex.qa_ea * dea) * act
    dqa_b = (ex.qa_xb * dxb + ex.qa_eb * deb) * act
    dqb_a = (ex.qb_xa * dxa + ex.qb_ea * dea) * act
    dqb_b = (ex.qb_xb * dxb + ex.qb_eb * deb) * act
    dc_a = g.C * ka + g.h
    dc_b = -g.C * kb - g.h
    sub = np.zeros((B, L))
    diag = np.zeros((B, L))
    sup = np.zeros((B, L))
    sub[:, 1:] = dc_a - dqb_a  # d F_i / d T_{i-1} = d in_b[i-1] / d Ta
    diag[:, 1:] = dc_b - dqb_b
    diag[:, :-1] -= dqa_a + dc_a
    sup[:, :-1] = -(dqa_b + dc_b)  # d F_i / d T_{i+1} = -d out_a[i] / d Tb
    diag -= g.eps_out[:, None] * dx * g.radiating
    sub *= g.free
    sup *= g.free
    diag = np.where(g.free_b, diag, 1.0)
    return F, (sub, diag, sup), flux


def _thomas(sub: Array, diag: Array, sup: Array, rhs: Array) -> Array:
    """Solve a batch of tridiagonal systems (B, L) by the Thomas algorithm (loop over L)."""
    B, L = diag.shape
    cp = np.empty((B, L))
    dp = np.empty((B, L))
    den = diag[:, 0]
    for i in range(L):
        if i:
            den = diag[:, i] - sub[:, i] * cp[:, i - 1]
        bad = ~(np.abs(den) > 0.0)
        if np.any(bad):
            raise ConvergenceError(
                f"singular Jacobian at layer {i} of configuration {int(np.argmax(bad))} "
                "(a layer with no thermal connection to its neighbours)")
        cp[:, i] = sup[:, i] / den
        dp[:, i] = (rhs[:, i] - (sub[:, i] * dp[:, i - 1] if i else 0.0)) / den
    x = np.empty((B, L))
    x[:, -1] = dp[:, -1]
    for i in range(L - 2, -1, -1):
        x[:, i] = dp[:, i] - cp[:, i] * x[:, i + 1]
    return x


def _secant_step(T: Array, g: _Gaps, eps_model, k_model, sigma: float) -> Array:
    """One fixed-point (Picard) update: the series network of secant conductances at T.

    Per gap, radiation sigma phi (T_a^2 + T_b^2)(T_a + T_b) with phi = e_a e_b /
    (e_a + e_b - e_a e_b), links C (K(T_a) - K(T_b)) / (T_a - T_b), contact h;
    for a radiating cold face one more conductance eps_out sigma (T^2 + T_env^2)
    (T + T_env) to T_env.  Rim losses (F < 1) are left out: this is a start and
    a rescue step, not the solution.  Every conductance is positive, so the
    update is defined for any T in the physical box (no spurious root at T -> 0
    where eps(0) = 0).
    """
    B, L = T.shape
    ea, eb, _, _, Ka, Kb, ka, kb = _props(T, g, eps_model, k_model)
    Ta, Tb = T[:, :-1], T[:, 1:]
    den = ea + eb - ea * eb
    phi = np.where(den > 0, ea * eb / np.where(den > 0, den, 1.0), 0.0)
    dT = Ta - Tb
    close = np.abs(dT) <= 1e-9 * g.hi
    ksec = np.where(close, 0.5 * (ka + kb), (Ka - Kb) / np.where(close, 1.0, dT))
    Gs = (sigma * phi * (Ta * Ta + Tb * Tb) * (Ta + Tb) + g.C * ksec + g.h) * g.active
    Gmax = np.max(Gs, axis=1, keepdims=True)
    Gs = np.maximum(Gs, 1e-30 * np.maximum(Gmax, 1e-300))
    r = np.where(g.active > 0, 1.0 / Gs, 0.0)
    Tc = np.sum(T * g.radiating, axis=1)
    Tenv = g.T_env4 ** 0.25
    Gout = g.eps_out * sigma * (Tc * Tc + Tenv * Tenv) * (Tc + Tenv)
    r_out = np.where(np.any(g.radiating > 0, axis=1),
                     1.0 / np.maximum(Gout, 1e-30 * np.maximum(Gmax[:, 0], 1e-300)), 0.0)
    cum = np.concatenate([np.zeros((B, 1)), np.cumsum(r, axis=1)], axis=1)
    total = cum[:, -1] + r_out
    prof = g.T_hot[:, None] - (g.T_hot - g.T_sink)[:, None] * (cum / total[:, None])
    return np.where(g.free_b, np.clip(prof, g.lo, g.hi), T)


def _floor(J: tuple[Array, Array, Array], g: _Gaps) -> Array:
    """Round-off floor of each configuration's residual: 64 eps_mach max_i |J_ii| T_max."""
    return 64.0 * _EPS * np.max(np.abs(J[1]) * g.free * g.hi, axis=1, initial=0.0)


def _newton(T: Array, g: _Gaps, eps_model, k_model, sigma: float, rtol: float, max_iter: int,
            offset: int, n_total: int):
    """Damped Newton on one group of configurations; returns (T, iterations, residual, rescues).

    Converged configurations leave the active set; the rest continue.  A
    configuration whose Newton direction does not reduce the residual within
    30 halvings takes a fixed-point step instead (counted as a rescue).
    """
    B = T.shape[0]
    iters = np.zeros(B, dtype=np.int64)
    rescues = np.zeros(B, dtype=np.int64)
    resid = np.zeros(B)
    T = T.copy()
    idx = np.arange(B)
    Tk = T
    Fk, Jk, fk = _evaluate(Tk, g, eps_model, k_model, sigma)
    for it in range(max_iter + 1):
        qref = np.max(np.abs(fk["out_a"]), axis=1, initial=0.0)
        rmax = np.max(np.abs(Fk), axis=1, initial=0.0)
        ok = rmax <= rtol * qref + _floor(Jk, g)
        resid[idx] = rmax / np.maximum(qref, 1e-300)
        iters[idx] = it
        T[idx] = Tk
        if ok.all():
            return T, iters, resid, rescues
        if it == max_iter:
            break
        if ok.any():
            keep = ~ok
            idx, g, Tk, Fk = idx[keep], g.take(keep), Tk[keep], Fk[keep]
            Jk = tuple(x[keep] for x in Jk)
        step = _thomas(*Jk, -Fk)
        base = np.max(np.abs(Fk), axis=1)
        alpha = np.ones(len(idx))
        for _ in range(30):
            Ttry = np.where(g.free_b, np.clip(Tk + alpha[:, None] * step, g.lo, g.hi), Tk)
            Ft, Jt, ft = _evaluate(Ttry, g, eps_model, k_model, sigma)
            rt = np.max(np.abs(Ft), axis=1)
            accept = (rt <= (1.0 - 1e-4 * alpha) * base) | (rt <= _floor(Jt, g))
            if accept.all():
                break
            alpha = np.where(accept, alpha, 0.5 * alpha)
        if not accept.all():
            # the Newton direction does not descend (eps(T) -> 0 makes a spurious root at
            # T = 0 attract it): take a fixed-point step for those configurations instead
            bad = ~accept
            Ttry[bad] = _secant_step(Tk[bad], g.take(bad), eps_model, k_model, sigma)
            Ft, Jt, ft = _evaluate(Ttry, g, eps_model, k_model, sigma)
            rescues[idx[bad]] += 1
        Tk, Fk, Jk, fk = Ttry, Ft, Jt, ft
    k = int(idx[np.argmax(resid[idx])])
    raise ConvergenceError(
        f"Newton did not converge in max_iter = {max_iter} iterations for {len(idx)} of "
        f"{n_total} configurations (worst: index {offset + k}, relative residual "
        f"{resid[k]:.3g} > rtol = {rtol:g}; {int(rescues[k])} fixed-point rescue steps: the "
        "Newton direction kept failing to descend)")


# ------------------------------------------------------------------------- solver

def solve_layers(
    n_layers: ArrayLike,
    *,
    T_hot: ArrayLike,
    T_cold: ArrayLike,
    area: ArrayLike,
    link_length: ArrayLike,
    link_width: ArrayLike,
    link_thickness: ArrayLike,
    links: ArrayLike = 0,
    emissivity: Any = PAPER_SHIELD["emissivity"],
    conductivity: Any = PAPER_SHIELD["conductivity"],
    contact: ArrayLike = False,
    h_contact: ArrayLike = np.inf,
    view_factor: ArrayLike = 1.0,
    T_env: ArrayLike = T_SPACE,
    sigma: float = SIGMA,
    cold_boundary: str = "fixed",
    emissivity_outer: ArrayLike = 1.0,
    rtol: float = 1e-13,
    max_iter: int = 60,
) -> LayerSolution:
    """Steady layer temperatures and heat fluxes of a batch of multilayer shields.

    Batch arguments (broadcast to the batch shape ``S``): ``n_layers`` (integers
    >= 2), ``T_hot``, ``T_cold`` [K] (0 <= T_cold < T_hot), ``area`` [m^2],
    ``link_width``, ``link_thickness`` [m], ``T_env`` [K], ``emissivity_outer``.

    Per-gap arguments have a trailing gap axis of length G = max(n_layers) - 1
    or 1 (scalars apply to every gap); the leading axes broadcast with ``S``.
    Pass a per-configuration value ``v`` of shape ``S`` as ``v[..., None]``.

    Parameters
    ----------
    links : number of links in each gap (integers >= 0).
    link_length : link length d [m] (> 0), per gap allowed.
    emissivity : constant emissivity in (0, 1] (per gap: both facing surfaces),
        or a model with ``__call__(T)`` and ``slope(T)`` (all surfaces).
    conductivity : constant link conductivity [W/m/K] (per gap), or a model
        with ``__call__(T)`` and ``integral(T) -> (K, dK/dT)``.
    contact : True where a gap is collapsed (sway state): contact conductance
        ``h_contact`` [W/m^2/K] (> 0; ``inf`` merges the two layers) plus radiation.
    view_factor : F between the two plates of each open gap, in (0, 1].
    T_env : temperature of the environment seen through the rims [K] (>= 0).
    sigma : Stefan-Boltzmann constant [W/m^2/K^4].
    cold_boundary : ``"fixed"`` (layer N-1 at T_cold) or ``"radiating"`` (layer
        N-1 free, radiating to T_env from its outer face with ``emissivity_outer``).
    rtol : convergence tolerance on the layer residuals relative to the largest gap flux.
    max_iter : maximum Newton iterations.

    Returns
    -------
    LayerSolution

    Examples
    --------
    Constant properties reproduce Eq. Thermal_R (the paper's shield, N = 7, n = 3):

    >>> from thermal.constants import PAPER_SHIELD as P
    >>> sol = solve_layers(7, links=3, T_hot=P["T_hot"], T_cold=P["T_cold"], area=P["area"],
    ...                    link_length=P["link_length"], link_width=P["link_width"],
    ...                    link_thickness=P["link_thickness"], emissivity=P["emissivity"],
    ...                    conductivity=P["conductivity"], sigma=P["sigma"])
    >>> round(float(sol.R), 2), sol.T.shape
    (63.71, (7,))
    """
    t0 = time.perf_counter()
    if cold_boundary not in ("fixed", "radiating"):
        raise CaseError(f"cold_boundary = {cold_boundary!r} is not one of 'fixed', 'radiating'")
    check_range("rtol", rtol, 0.0, 1e-2, lo_open=True)
    check_count("max_iter", max_iter, 1)
    N = check_count("n_layers", n_layers, 2)
    th, tc = check_temperatures(T_hot, T_cold)
    area = check_positive("area", area, "m^2")
    w = check_positive("link_width", link_width, "m")
    t = check_positive("link_thickness", link_thickness, "m")
    T_env = np.asarray(T_env, dtype=float)
    check_range("T_env", T_env, 0.0, np.inf, hi_open=True, unit="K")
    eps_out = check_emissivity("emissivity_outer", emissivity_outer)
    check_positive("sigma", sigma, "W/m^2/K^4")
    G = int(np.max(N)) - 1

    d = _per_gap("link_length", link_length, G)
    check_positive("link_length", d, "m")
    nl = _per_gap("links", links, G)
    nl = check_count("links", nl, 0).astype(float)
    con = _per_gap("contact", contact, G).astype(bool)
    hc = _per_gap("h_contact", np.asarray(h_contact, dtype=float), G)
    check_range("h_contact", hc, 0.0, lo_open=True, unit="W/m^2/K")
    Fv = _per_gap("view_factor", np.asarray(view_factor, dtype=float), G)
    check_range("view_factor", Fv, 0.0, 1.0, lo_open=True)

    eps_model, eps_arr = _model_or_values("emissivity", emissivity, "slope", ConstantEmissivity,
                                          G, lambda v: check_emissivity("emissivity", v))
    k_model, k_arr = _model_or_values("conductivity", conductivity, "integral",
                                      ConstantConductivity, G, _check_conductivity)

    gap_arrays = [d, nl, con, hc, Fv, eps_arr, k_arr]
    S = np.broadcast_shapes(N.shape, th.shape, tc.shape, area.shape, w.shape, t.shape,
                            T_env.shape, eps_out.shape, *(a.shape[:-1] for a in gap_arrays))
    B = int(np.prod(S))

    def flat(x):  # batch argument -> (B,)
        return np.broadcast_to(x, S).reshape(B).astype(float)

    def flat_gap(x):  # per-gap argument -> (B, G)
        return np.broadcast_to(x, S + (G,)).reshape(B, G)

    Nf = np.broadcast_to(N, S).reshape(B)
    Th, Tc, A, W, Tt = flat(th), flat(tc), flat(area), flat(w), flat(t)
    Te, Eo = flat(T_env), flat(eps_out)
    d, nl, con, hc, Fv = (flat_gap(x) for x in (d, nl, con, hc, Fv))
    eps_g, k_g = flat_gap(eps_arr).astype(float), flat_gap(k_arr).astype(float)

    # ---- merge gaps with infinite contact conductance: drop them, renumber the layers
    active0 = np.arange(G)[None, :] < (Nf[:, None] - 1)
    con = con & active0
    merged = con & np.isinf(hc)
    n_eff = Nf - merged.sum(axis=1)
    if np.any(n_eff < 2):
        k = int(np.argmax(n_eff < 2))
        raise CaseError(
            f"contact with h_contact = inf in every gap of configuration {k} joins the hot and "
            "cold layers (infinite heat flux); allowed: at least one open gap or a finite "
            "h_contact")
    if np.any(merged):
        order = np.argsort(merged | ~active0, axis=1, kind="stable")
        d, nl, con, hc, Fv, eps_g, k_g = (np.take_along_axis(x, order, axis=1)
                                          for x in (d, nl, con, hc, Fv, eps_g, k_g))
    L = int(np.max(n_eff))
    Ge = L - 1
    d, nl, con, hc, Fv, eps_g, k_g = (x[:, :Ge] for x in (d, nl, con, hc, Fv, eps_g, k_g))
    active = np.arange(Ge)[None, :] < (n_eff[:, None] - 1)
    con = con & active
    rows = np.arange(L)[None, :]
    cold_row = rows == (n_eff[:, None] - 1)
    free = (rows > 0) & (rows < n_eff[:, None] - 1)
    if cold_boundary == "radiating":
        free = free | cold_row
    T_sink = Te if cold_boundary == "radiating" else Tc
    gaps = _Gaps(
        eps=eps_g,
        k=k_g,
        C=np.where(active & ~con, nl * W[:, None] * Tt[:, None] / (d * A[:, None]), 0.0),
        h=np.where(con, hc, 0.0),
        F=np.where(con, 1.0, Fv),
        active=active.astype(float),
        free=free.astype(float),
        free_b=free,
        radiating=(cold_row & free).astype(float),
        eps_out=Eo,
        T_env4=Te**4,
        T_hot=Th,
        T_sink=T_sink,
        lo=np.maximum(np.minimum(Tc, Te), 1e-9 * Th)[:, None],
        hi=np.maximum(Th, Te)[:, None],
    )
    # start: linear profile (refined per group below by fixed-point sweeps)
    T = np.where(rows == 0, Th[:, None], Tc[:, None]) * np.ones((1, L))
    T = np.where(free, Th[:, None] - (Th - T_sink)[:, None] * rows / (n_eff[:, None] - 1), T)

    # Newton on groups of similar layer count, so that padding costs little
    iters = np.zeros(B, dtype=np.int64)
    rescues = np.zeros(B, dtype=np.int64)
    resid = np.zeros(B)
    edges = np.unique(np.concatenate([np.arange(2, L, 4), [L]]))
    group = np.searchsorted(edges, n_eff)
    for gi in np.unique(group):
        rows_g = np.flatnonzero(group == gi)
        Lg = int(edges[gi])
        sub = gaps.take(rows_g).crop(Lg, L)
        Tg = T[rows_g, :Lg]
        for _ in range(3):
            Tg = _secant_step(Tg, sub, eps_model, k_model, sigma)
        Tg, it_g, res_g, resc_g = _newton(Tg, sub, eps_model, k_model, sigma,
                                           rtol, max_iter, int(rows_g[0]), B)
        T[rows_g, :Lg] = Tg
        iters[rows_g], resid[rows_g], rescues[rows_g] = it_g, res_g, resc_g

    # ---- outputs, mapped back to the original layers and gaps
    _, _, flux = _evaluate(T, gaps, eps_model, k_model, sigma, want_jac=False)
    Lo = G + 1
    n_before = np.concatenate([np.zeros((B, 1), dtype=np.int64),
                               np.cumsum(merged, axis=1)], axis=1)  # merged gaps below layer i
    node = np.minimum(np.arange(Lo)[None, :] - n_before, n_eff[:, None] - 1)
    T_out = np.take_along_axis(T, node, axis=1)
    gnode = node[:, :-1]  # effective node of the lower layer of each original gap
    gpos = np.minimum(gnode, Ge - 1)
    act_o = active0 & ~merged

    def back(x):
        return np.where(act_o, np.take_along_axis(x, gpos, axis=1), 0.0)

    q_rad, q_link, q_con = back(flux["q_rad"]), back(flux["q_link"]), back(flux["q_contact"])
    # heat through a merged contact: what passes through the merged node
    through = np.where(gnode < n_eff[:, None] - 1,
                       np.take_along_axis(flux["out_a"], gpos, axis=1),
                       np.take_along_axis(flux["in_b"], np.maximum(gnode - 1, 0), axis=1))
    q_con = np.where(merged, through, q_con)
    q_gap = q_rad + q_link + q_con
    q_hot = flux["out_a"][:, 0]
    last = (n_eff - 2)[:, None]
    q_cold = np.take_along_axis(flux["in_b"], last, axis=1)[:, 0]
    T_cold_out = np.take_along_axis(T, (n_eff - 1)[:, None], axis=1)[:, 0]
    dT = Th - T_cold_out
    R = np.where(q_cold > 0.0, dT / np.where(q_cold > 0.0, q_cold, 1.0), np.inf)
    tot = np.sum(flux["out_a"] * gaps.active, axis=1)
    share = np.where(tot > 0.0, np.sum(flux["q_link"], axis=1) / np.where(tot > 0, tot, 1.0),
                     0.0)
    for name, arr in (("T", T_out), ("q", q_gap), ("R", R)):
        if np.isnan(arr).any():  # pragma: no cover - guarded by the checks above
            raise ConvergenceError(f"NaN in the solution ({name}); please report this input")

    def shape(x, extra=()):
        return x.reshape(S + extra)

    return LayerSolution(
        T=shape(T_out, (Lo,)), n_layers=shape(Nf), n_effective=shape(n_eff),
        q_gap=shape(q_gap, (G,)), q_rad=shape(q_rad, (G,)), q_link=shape(q_link, (G,)),
        q_contact=shape(q_con, (G,)), q_hot=shape(q_hot), q_cold=shape(q_cold), R=shape(R),
        link_share=shape(share), T_cold=shape(T_cold_out), iterations=shape(iters),
        residual=shape(resid), wall_time_s=time.perf_counter() - t0,
        rescue_steps=shape(rescues))
