"""Claims of the paper's mechanics sections, checked against cases/stiffness.toml and
cases/folding_paths.toml (see origami_core.claims for the kinds)."""

from __future__ import annotations

from ..claims import Claim

__all__ = ["CLAIMS"]

_S = "Sec. Directional stiffness, Fig. Stiffness(b)"
_F = "Sec. Elastic folding paths, Fig. FoldingPaths"
_OPEN = ("the paper leaves the fold angle, supports, locked creases, lock factor and link "
         "positions open; at our stated defaults (theta = 45 deg, axis supports, a-line "
         "locks, factor 1e6, u = 1/3, 2/3) the run gives this value, and the sensitivity "
         "study (sensitivity.png) spans the choices")
_Q_ETA = (r"The horizontal stiffness is presented for links oriented at different angles, and "
          r"when $\eta=56^{\circ}$, which corresponds to one of the intersections of the $K_x$ "
          r"and $K_y$ curves in the left panel of Fig.~\ref{fig:Stiffness}(b), we get a perfect "
          r"circle meaning a uniform in-plane stiffness or an isotropic stiffness.")
_Q_K = (r"The magnitude of the isotropic stiffness is still reasonably high compared to the "
        r"highest $K_{xy}$ among all polar plots (the uniform stiffness is $6.9\times10^4$ N/m "
        r"while the highest is $1.1\times10^5$ N/m).")
_Q_EXP = (r"We use mechanical simulations to find that the isotropic stiffness $K_{xy}^*$ "
          r"scales roughly with the link length as $d^{-1}$, the link width as "
          r"$w^{\frac{4}{3}}$, and the link thickness as $t^{\frac{4}{3}}$ (see Sec. S3.2 of "
          r"the Supplementary Material for details).")
_EXP_TOL = ("the exponents are printed in thirds (4/3; -1 = -3/3): half a third, +-1/6")
_Q_RIGID = (r"For the flat foldable and self-locking types of kinematic motions, the analytical "
            r"rigid folding motion and the simulated elastic folding exhibit no observable "
            r"differences (see Fig.~\ref{fig:FoldingPaths}(a) and (b)).")
_Q_E = (r"Despite the smooth transition observed here, the elastic folding path approaches the "
        r"rigid folding path as we increase Young's modulus of the materials, and vice versa, "
        r"as Fig.~\ref{fig:FoldingPaths}(c, i) shows")
_RIGID_TOL = ("figure reading: 'no observable difference' taken as max |beta - beta_rigid| <= "
              "2 deg, about a line width on the 0..180 deg beta axis of Fig. FoldingPaths(i)")
_PREFOLD = ("theta0_deg = 2 (folding_paths): the paths start from a 2 deg stress-free pre-fold; "
            "the paper does not state its start state, and the exactly flat start buckles "
            "first into a non-Miura mode")
_EXP_REASON = ("fitted over {name} x 0.5..1.5 we get {{exponent_{name}:.2f}}: the sheets' "
               "bending hinges carry {{sheet_bending_share_at_eta_star:.0%}} of the strain "
               "energy at eta* and do not scale with the link; with nearly rigid sheets "
               "(K_B x {{sheet_bending_factor_of_stiff_panels}}, full runs only) "
               "{{exponents_stiff_sheet_panels/{name}:.2f}}")

_READINGS = (("bar_area = 'merlin' (bars matched to the membrane)", "merlin"),
             ("sheets = 'rigid' (only creases and links deform)", "rigid_sheets"),
             ("bar_area = 'merlin', sheets = 'rigid'", "merlin_rigid_sheets"))


def _others(key: str) -> tuple[tuple[str, str], ...]:
    """The value under the stiffness case's other readings (summary 'readings' table)."""
    return tuple((label, f"readings/{name}/{key}") for label, name in _READINGS)


CLAIMS: list[Claim] = [
    Claim(id="mechanics.eta_star", text="isotropic in-plane stiffness at eta* = 56 deg "
          "(gamma = 60 deg, a = b, d = 0.5a)", where=_S, case="stiffness", key="eta_star_deg",
          paper_value=56.0, printed=r"56^{\circ}", quote=_Q_ETA, abs_tol=0.5,
          tol_basis="printed to the degree: +-0.5 deg", unit="deg",
          reason="{eta_star_deg:.1f} deg at our defaults; the sensitivity run closest to 56 "
                 "deg is {closest_eta_star}; " + _OPEN,
          others=_others("eta_star_deg"), figure="stiffness_vs_eta.png",
          paper_figure="Fig. Stiffness(b)"),
    Claim(id="mechanics.K_star", text="isotropic stiffness K*_xy = 6.9e4 N/m", where=_S,
          case="stiffness", key="K_star_N_per_m", paper_value=6.9e4, printed=r"6.9\times10^4",
          quote=_Q_K, abs_tol=0.05e4, tol_basis="printed to two figures: +-0.05e4 N/m",
          unit="N/m",
          reason="our model gives {K_star_N_per_m:.3g} N/m ({K_star_over_paper:.3f} of the "
                 "paper's); the sensitivity run closest is {closest_K_star}; an independent "
                 "linear model found 2e3..5.5e4 N/m (PAPER_NOTES); " + _OPEN,
          others=_others("K_star_N_per_m"), figure="stiffness_vs_eta.png",
          paper_figure="Fig. Stiffness(b)"),
    Claim(id="mechanics.K_star_rigid_sheets", text="isotropic stiffness K*_xy = 6.9e4 N/m "
          "with rigid sheets (only the creases and the links deform)", where=_S,
          case="stiffness", key="readings/rigid_sheets/K_star_N_per_m", kind="reading",
          paper_value=6.9e4, printed=r"6.9\times10^4", quote=_Q_K, abs_tol=0.05e4,
          tol_basis="printed to two figures: +-0.05e4 N/m", unit="N/m",
          reading="sheets = 'rigid' (stiffness): the sheets' bars and bending hinges x 1e5, "
                  "the paper's Eq. FBStiffness / BarArea for creases and links; the paper "
                  "does not say its sheets deform",
          others=(("default (elastic sheets, Eq. BarArea as printed)", "K_star_N_per_m"),
                  ("bar_area = 'merlin'", "readings/merlin/K_star_N_per_m"),
                  ("bar_area = 'merlin', sheets = 'rigid'",
                   "readings/merlin_rigid_sheets/K_star_N_per_m")),
          reason="{readings/rigid_sheets/K_star_N_per_m:.3g} N/m at eta* = "
                 "{readings/rigid_sheets/eta_star_deg:.1f} deg under this reading (the "
                 "magnitude, not eta* = 56 deg or the exponents: docs/mechanics.md, Readings)",
          figure="stiffness_vs_eta.png", paper_figure="Fig. Stiffness(b)"),
    Claim(id="mechanics.K_max", text="highest K_xy among the polar plots 1.1e5 N/m", where=_S,
          case="stiffness", key="K_xy_max_N_per_m", paper_value=1.1e5, printed=r"1.1\times10^5",
          quote=_Q_K, abs_tol=0.05e5, tol_basis="printed to two figures: +-0.05e5 N/m",
          unit="N/m",
          reason="our sweep over all eta peaks at {K_xy_max_N_per_m:.3g} N/m, inside eta = "
                 "{eta_unreachable_deg/0:.0f}..{eta_unreachable_deg/1:.0f} deg, where theta = 45 "
                 "deg is past the self-locking angle (an interpenetrating state); over "
                 "reachable states {K_xy_max_reachable_N_per_m:.3g} N/m; low for the same "
                 "reasons as K*",
          figure="polar_stiffness.png", paper_figure="Fig. Stiffness(b)"),
    Claim(id="mechanics.K_star_ratio", text="K* / max K_xy = 6.9e4 / 1.1e5 = 0.627, derived "
          "from the two printed numbers ('reasonably high'), compared over all eta",
          where=_S, case="stiffness", key="K_star_over_K_xy_max", kind="derived",
          expected=6.9e4 / 1.1e5, abs_tol=0.035,
          tol_basis="the printed precisions propagated: 6.85e4/1.15e5 .. 6.95e4/1.05e5 = "
                    "0.596..0.662, +-0.035",
          reason="over all eta at theta = 45 deg {K_star_over_K_xy_max:.2f}; over reachable "
                 "states only (theta <= locking angle; not the paper's definition) "
                 "{K_star_over_K_xy_max_reachable:.2f}; at theta = 15 deg "
                 "{K_star_over_K_xy_max_theta15:.2f}, at 30 deg "
                 "{K_star_over_K_xy_max_theta30:.2f}",
          figure="polar_stiffness.png", paper_figure="Fig. Stiffness(b)"),
    Claim(id="mechanics.exponent_d", text="K* scales roughly as d^-1", where=_S,
          case="stiffness", key="exponent_d", paper_value=-1.0, printed="d^{-1}", quote=_Q_EXP,
          abs_tol=1 / 6, tol_basis=_EXP_TOL, reason=_EXP_REASON.format(name="d"),
          others=_others("exponent_d"), figure="sensitivity.png"),
    Claim(id="mechanics.exponent_w", text="K* scales roughly as w^(4/3)", where=_S,
          case="stiffness", key="exponent_w", paper_value=4 / 3,
          printed=r"w^{\frac{4}{3}}", quote=_Q_EXP, abs_tol=1 / 6, tol_basis=_EXP_TOL,
          reason=_EXP_REASON.format(name="w"), others=_others("exponent_w"),
          figure="sensitivity.png"),
    Claim(id="mechanics.exponent_t", text="K* scales roughly as t^(4/3) (link thickness)",
          where=_S, case="stiffness", key="exponent_t", paper_value=4 / 3,
          printed=r"t^{\frac{4}{3}}", quote=_Q_EXP, abs_tol=1 / 6, tol_basis=_EXP_TOL,
          reason=_EXP_REASON.format(name="t"), others=_others("exponent_t"),
          figure="sensitivity.png"),
    Claim(id="mechanics.fold60_rigid", text="flat-foldable eta = 60 deg: the elastic folding "
          "path shows no observable difference from the rigid one", where=_F + "(a)",
          case="folding_paths", key="eta60_max_beta_dev_deg", kind="reading",
          paper_value="no observable differences", printed="no observable differences",
          quote=_Q_RIGID, expected=0.0, abs_tol=2.0, tol_basis=_RIGID_TOL, unit="deg",
          reading=_PREFOLD, others=(("sheets' K_B x 10", "eta60_KB10_max_beta_dev_deg"),),
          reason="max |beta - beta_rigid| = {eta60_max_beta_dev_deg:.1f} deg up to theta = "
                 "{eta60_theta_end_deg:.0f} deg: the sheets bend (Miura misfit "
                 "{eta60_max_miura_misfit:.2f} a); with the sheets' K_B x 10 "
                 "{eta60_KB10_max_beta_dev_deg:.2f} deg",
          figure="folding_paths.png", paper_figure="Fig. FoldingPaths(a, i)"),
    Claim(id="mechanics.fold120_rigid", text="self-locking eta = 120 deg: the elastic path "
          "shows no observable difference from the rigid one before locking", where=_F + "(b)",
          case="folding_paths", key="eta120_max_beta_dev_deg", kind="reading",
          paper_value="no observable differences", printed="no observable differences",
          quote=_Q_RIGID, expected=0.0, abs_tol=2.0, tol_basis=_RIGID_TOL, unit="deg",
          reading=_PREFOLD, others=(("sheets' K_B x 10", "eta120_KB10_max_beta_dev_deg"),),
          reason="{eta120_max_beta_dev_deg:.1f} deg before the locking angle "
                 "{eta120_locking_angle_deg:.1f} deg: links on different panels lean "
                 "differently; with the sheets' K_B x 10 {eta120_KB10_max_beta_dev_deg:.2f} deg",
          figure="folding_paths.png", paper_figure="Fig. FoldingPaths(b, i)"),
    Claim(id="mechanics.fold90_E_trend", text="double-branch eta = 90 deg: the elastic path "
          "approaches the rigid sway/fold corner as the Young's modulus grows (0.5 .. 2 E0): "
          "the sway-to-fold transition angle decreases with E", where=_F + "(c, i)",
          case="folding_paths", key="eta90_transition_trend_with_E", kind="reading",
          paper_value="approaches the rigid folding path",
          printed="approaches the rigid folding path", quote=_Q_E, expected="decreasing",
          tol_basis="a trend: exact", reading='E_scaled = "sheets" (folding_paths): the '
          "sheets' modulus is scaled; scaling both moduli changes nothing (exact similarity, "
          "tested)",
          reason="transition (peak folding force) at {eta90_transition_theta_by_E_deg:.1f} deg "
                 "for E = {eta90_E_factors:g} E0; the corner stays far from rigid (the links' "
                 "own compliance)",
          figure="folding_paths.png", paper_figure="Fig. FoldingPaths(c, i)"),
    Claim(id="mechanics.eta_star_symmetric", text="x-y coupling of the compliance vanishes at "
          "eta* (a circular polar plot) for the mirror-symmetric supports", where="new",
          case="stiffness", key="coupling_at_eta_star", kind="check", expected=0.0,
          abs_tol=1e-8, tol_basis="round-off", reason="mirror symmetry about the s-s plane"),
]
