"""Claims of the heat-shield section (Sec. "Adjustable heat shield", Eq. Thermal_R).

Checked by ``spaced-origami reproduce`` against the summaries of
``cases/heat_shield.toml`` and ``cases/heat_shield_trade.toml``.  The link
shares are not printed in the paper (it calls the links "negligible"); their
references are the hand evaluation of Eq. Thermal_R's two terms,
q_links / (q_sheets + q_links) with q_sheets = sigma (T1^4 - T2^4) / (2/eps - 1)
= 31.446 W/m^2 and q_links = n w t k (T1 - T2) / (d A) = 0.41161 n W/m^2
(sigma = 5.7e-8, T1 = 383 K, T2 = 36 K, eps = 0.05, w = 0.5 m, t = 1 mm,
k = 237 W/m/K, d = 0.4 m, A = 249.75 m^2; both per gap).
"""

from __future__ import annotations

from origami_core.claims import Claim

__all__ = ["CLAIMS"]

_S = 'Sec. "Adjustable heat shield", Eq. Thermal_R'
_FIG_L = "Fig. Application(e) left"
_FIG_R = "Fig. Application(e) right"

CLAIMS: list[Claim] = [
    Claim("thermal.R_N7_n3", "R of the deployed 7-layer shield with 3 links per gap is "
          "63.71 m^2 K/W (sigma = 5.7e-8)", _S, "heat_shield", "R_deployed_m2K_per_W", 63.71,
          abs_tol=0.005, unit="m^2 K/W", figure="layer_temperatures.png", paper_figure=_FIG_L),
    Claim("thermal.R_N5_n3", "R of the swayed shield (top two gaps collapsed: 5 layers) is "
          "42.47 m^2 K/W", _S, "heat_shield", "R_swayed_m2K_per_W", 42.47, abs_tol=0.005,
          unit="m^2 K/W", figure="layer_temperatures.png", paper_figure=_FIG_L),
    Claim("thermal.N_swayed", "a 90 deg sway of the top two gaps leaves a 5-layer shield "
          "(read from the Stack state's collapsed gaps)", _S, "heat_shield", "N_swayed", 5,
          figure="states.png", paper_figure="Fig. Application(c)"),
    Claim("thermal.trade_R_N7_n3", "the trade grid gives R(N = 7, n = 3) = 63.71 m^2 K/W",
          _S, "heat_shield_trade", "R_paper_N7_n3", 63.71, abs_tol=0.005, unit="m^2 K/W",
          figure="R_vs_N.png", paper_figure=_FIG_L),
    Claim("thermal.R_linear_N", "R is linear in N - 1 (R / (N - 1) the same for N = 2..20)",
          _S, "heat_shield_trade", "R_paper_max_linear_deviation", beyond_paper=True,
          expected=0.0, abs_tol=1e-12, figure="R_vs_N.png", paper_figure=_FIG_L),
    Claim("thermal.link_share_n3", "the links carry 3.78 % of the heat at n = 3 per gap "
          "(the paper: 'negligible')", _S, "heat_shield_trade", "link_share_n3", beyond_paper=True,
          expected=0.03778, abs_tol=5e-5, figure="R_vs_n.png", paper_figure=_FIG_R),
    Claim("thermal.link_share_n12", "the links carry 13.57 % of the heat at n = 12", _S,
          "heat_shield_trade", "link_share_n12", beyond_paper=True, expected=0.13575, abs_tol=5e-5,
          figure="R_vs_n.png", paper_figure=_FIG_R),
    Claim("thermal.link_share_n48", "the links carry 38.59 % of the heat at n = 48: not "
          "negligible", _S, "heat_shield_trade", "link_share_n48", beyond_paper=True,
          expected=0.38585, abs_tol=5e-5, figure="R_vs_n.png", paper_figure=_FIG_R),
    Claim("thermal.solver_equals_formula", "the coupled per-layer Newton solve with constant "
          "eps and k equals Eq. Thermal_R", "new", "heat_shield",
          "R_solver_vs_paper_max_rel_diff", beyond_paper=True, expected=0.0, abs_tol=1e-10),
    Claim("thermal.cold_side_36K", "a 36 K cold side behind the 383 K sun side", _S,
          "heat_shield", "T_cold_passive_infinite_K", 36.0, abs_tol=2.0, unit="K",
          reproducible=False,
          reason="with infinite plates the cold layer must reject q = 5.4 W/m^2, while a black "
          "surface at 36 K radiates 0.096 W/m^2; radiating to space it settles near 98 K. Only "
          "rim radiation of the finite layers (summary T_cold_passive_finite_K, ~35 K) makes "
          "a cold side near 36 K passively possible",
          figure="layer_temperatures.png"),
]
