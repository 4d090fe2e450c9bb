"""Claims of the heat-shield section (Sec. "Adjustable heat shield", Eq. Thermal_R).

Checked by ``spaced-origami reproduce`` against the summaries of
``cases/heat_shield.toml`` and ``cases/heat_shield_trade.toml``.  The paper prints
no value of R: it prints the inputs (T1 = 383 K, T2 = 36 K, A = 249.75 m^2,
d = 0.4 m, w = 0.5 m, t = 1 mm, sigma = 5.7e-8, eps = 0.05, k = 237) and the
shield's packing ratio 9.6.  The R and link-share references below are evaluated
here by hand from Eq. Thermal_R's first line with those printed inputs (the
second line writes ``a`` where the first has sigma; we read it as sigma), not
taken from the suite's output.
"""

from __future__ import annotations

from origami_core.claims import Claim

__all__ = ["CLAIMS", "eq_thermal_r"]

_S = 'Sec. "Adjustable heat shield", Eq. Thermal_R'
_FIG_L = "Fig. Application(e) left"
_FIG_R = "Fig. Application(e) right"
_PRINTED = dict(T1=383.0, T2=36.0, A=249.75, d=0.4, w=0.5, t=1e-3, sigma=5.7e-8, eps=0.05,
                k=237.0)


def eq_thermal_r(N: int, n: int) -> tuple[float, float]:
    """R [m^2 K/W] and the links' share of the flux, Eq. Thermal_R with the printed inputs."""
    P = _PRINTED
    q_sheets = P["sigma"] * (P["T1"] ** 4 - P["T2"] ** 4) / (2 / P["eps"] - 1) / (N - 1)
    q_links = n * P["w"] * P["t"] * P["k"] * (P["T1"] - P["T2"]) / ((N - 1) * P["d"] * P["A"])
    return (P["T1"] - P["T2"]) / (q_sheets + q_links), q_links / (q_sheets + q_links)


_DERIVED = ("the suite's value equals Eq. Thermal_R's first line evaluated by hand with the "
            "printed inputs (sigma = 5.7e-8 as printed; the second line's 'a' read as sigma): "
            "R({N}, 3) = {R:.4f} m^2 K/W; the paper prints no R, so this is a check, not a "
            "paper number")
_EXACT = "arithmetic of the printed inputs: only round-off, rel 1e-9"
_Q_PACK = (r"The folded, unfolded, and swayed states of the heat shield are shown in "
           r"Fig.~\ref{fig:Application}(c), and the packing ratio is 9.6 (see Sec. S4.2 of the "
           r"Supplementary Material for the entire deployment process of the shielding "
           r"structure).")


def _share(n: int) -> float:
    return eq_thermal_r(7, n)[1]


CLAIMS: list[Claim] = [
    Claim("thermal.R_N7_n3", "R of the deployed 7-layer shield, 3 links per gap: "
          + _DERIVED.format(N=7, R=eq_thermal_r(7, 3)[0]), _S, "heat_shield",
          "R_deployed_m2K_per_W", kind="check", expected=eq_thermal_r(7, 3)[0],
          rel_tol=1e-9, tol_basis=_EXACT, unit="m^2 K/W", figure="layer_temperatures.png",
          paper_figure=_FIG_L),
    Claim("thermal.R_N5_n3", "R of the swayed shield (the Stack's two collapsed gaps leave 5 "
          "layers): " + _DERIVED.format(N=5, R=eq_thermal_r(5, 3)[0]), _S, "heat_shield",
          "R_swayed_m2K_per_W", kind="check", expected=eq_thermal_r(5, 3)[0], rel_tol=1e-9,
          tol_basis=_EXACT, unit="m^2 K/W", figure="layer_temperatures.png",
          paper_figure=_FIG_L),
    Claim("thermal.trade_R_N7_n3", "the trade grid's R(N = 7, n = 3) equals the hand "
          "evaluation of Eq. Thermal_R", "new", "heat_shield_trade", "R_paper_N7_n3",
          kind="check", expected=eq_thermal_r(7, 3)[0], rel_tol=1e-9, tol_basis=_EXACT,
          unit="m^2 K/W", figure="R_vs_N.png", paper_figure=_FIG_L),
    Claim("thermal.packing_ratio", "the heat shield's packing ratio is 9.6", _S, "heat_shield",
          "packing_ratio", paper_value=9.6, printed="9.6", quote=_Q_PACK, abs_tol=0.05,
          tol_basis="printed to one decimal: +-0.05",
          reason="not computed: the shield's cell, link and folded-stack parameters are in "
                 "the Supplementary Material (Sec. S4.2), which is not available; the suite "
                 "derives only the layer area and the links",
          paper_figure="Fig. Application(c)"),
    Claim("thermal.link_share_n3", f"the links carry {_share(3):.2%} of the heat at n = 3 "
          "per gap (the paper: 'negligible'); reference: the hand evaluation of the two terms "
          "of Eq. Thermal_R", _S, "heat_shield_trade", "link_share_n3",
          kind="beyond", expected=_share(3), rel_tol=1e-9, tol_basis=_EXACT,
          figure="R_vs_n.png", paper_figure=_FIG_R),
    Claim("thermal.link_share_n12", f"the links carry {_share(12):.2%} of the heat at n = 12",
          _S, "heat_shield_trade", "link_share_n12", kind="beyond",
          expected=_share(12), rel_tol=1e-9, tol_basis=_EXACT, figure="R_vs_n.png",
          paper_figure=_FIG_R),
    Claim("thermal.link_share_n48", f"the links carry {_share(48):.2%} of the heat at n = 48: "
          "not negligible", _S, "heat_shield_trade", "link_share_n48",
          kind="beyond", expected=_share(48), rel_tol=1e-9, tol_basis=_EXACT,
          figure="R_vs_n.png", paper_figure=_FIG_R),
    Claim("thermal.solver_equals_formula", "the coupled per-layer Newton solve with constant "
          "eps and k equals Eq. Thermal_R", "new", "heat_shield",
          "R_solver_vs_paper_max_rel_diff", kind="check", expected=0.0, abs_tol=1e-10,
          tol_basis="round-off"),
    Claim("thermal.cold_side_36K", "the scenario's 36 K cold side behind the 383 K sun side is "
          "passively consistent (infinite plates, the cold layer radiating to space)", _S,
          "heat_shield", "T_cold_passive_infinite_K", kind="check", expected=36.0,
          abs_tol=0.5, tol_basis="T2 printed to the kelvin: +-0.5 K", unit="K",
          reason="the cold layer must reject q = {q_deployed_W_per_m2:.2f} W/m^2, while a black "
                 "surface at 36 K radiates 0.096 W/m^2: with infinite plates it settles near "
                 "{T_cold_passive_infinite_K:.0f} K; only rim radiation of the finite layers "
                 "(T_cold_passive_finite_K = {T_cold_passive_finite_K:.1f} K) makes a cold "
                 "side near 36 K passively possible",
          figure="layer_temperatures.png"),
]
