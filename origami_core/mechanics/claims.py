"""Claims of the paper's mechanics sections, checked against cases/stiffness.toml and
cases/folding_paths.toml (see origami_core.claims.Claim)."""

from __future__ import annotations

from ..claims import Claim

__all__ = ["CLAIMS"]

_OPEN = ("the paper leaves the fold angle, supports, locked creases, lock factor and "
         "link positions open; our stated defaults (theta = 45 deg, axis supports, a-line "
         "locks, factor 1e6, u = 1/3, 2/3) give the value in summary.json, and the "
         "sensitivity study spans the range")

CLAIMS: list[Claim] = [
    Claim(id="mechanics.eta_star", text="isotropic in-plane stiffness at eta* = 56 deg "
          "(gamma = 60 deg, a = b, d = 0.5a)", where="Sec. Directional stiffness, Fig. 5(b)",
          case="stiffness", key="eta_star_deg", paper_value=56.0, abs_tol=8.0, unit="deg",
          reproducible=True,
          reason="within 8 deg at our defaults (63.2 deg); " + _OPEN,
          figure="stiffness_vs_eta.png", paper_figure="Fig. Stiffness(b)"),
    Claim(id="mechanics.K_star", text="isotropic stiffness K*_xy = 6.9e4 N/m",
          where="Sec. Directional stiffness", case="stiffness", key="K_star_N_per_m",
          paper_value=6.9e4, rel_tol=0.3, unit="N/m", reproducible=False,
          reason="our model gives 6.1e3 N/m (11x lower); the sensitivity study spans "
                 "1.5e3-1.8e4 N/m (clamped base highest), close to the independent model's "
                 "2e3-5.5e4 N/m; refining the mesh lowers it further (5.5e3 and 4.3e3 N/m "
                 "at refine 2 and 3, docs/mechanics.md); " + _OPEN,
          figure="stiffness_vs_eta.png", paper_figure="Fig. Stiffness(b)"),
    Claim(id="mechanics.K_max", text="highest K_xy among the polar plots 1.1e5 N/m",
          where="Sec. Directional stiffness", case="stiffness", key="K_xy_max_N_per_m",
          paper_value=1.1e5, rel_tol=0.3, unit="N/m", reproducible=False,
          reason="our sweep peaks at 2.3e4 N/m, but inside eta = 91-149 deg, where theta = 45 "
                 "deg is past the self-locking angle (an interpenetrating, unreachable "
                 "state); over reachable states the highest is 1.06e4 N/m, 10x lower, for "
                 "the same reasons as K*",
          figure="polar_stiffness.png", paper_figure="Fig. Stiffness(b)"),
    Claim(id="mechanics.K_star_ratio", text="the isotropic stiffness is reasonably high "
          "against the highest K_xy: 6.9e4 / 1.1e5 = 0.63",
          where="Sec. Directional stiffness", case="stiffness",
          key="K_star_over_K_xy_max_reachable", paper_value=6.9e4 / 1.1e5, rel_tol=0.2,
          reproducible=True,
          reason="the scale-free part of the K* claim: 6.06e3 / 1.06e4 = 0.57 over reachable "
                 "states (theta no larger than the locking angle), 9 % below the paper's "
                 "ratio, while both magnitudes are about 10x below the paper's",
          figure="polar_stiffness.png", paper_figure="Fig. Stiffness(b)"),
    Claim(id="mechanics.exponent_d", text="K* scales as d^-1", where="Sec. Directional stiffness",
          case="stiffness", key="exponent_d", paper_value=-1.0, abs_tol=0.2,
          reproducible=False, reason="fitted over d = 1..3 cm we get -0.51: two thirds of "
          "the strain energy is in the sheets' bending hinges, which do not scale with d; "
          "with the sheets' K_B x 1000 (nearly rigid panels, a sensitivity run) -1.05",
          figure="sensitivity.png"),
    Claim(id="mechanics.exponent_w", text="K* scales as w^(4/3)",
          where="Sec. Directional stiffness",
          case="stiffness", key="exponent_w", paper_value=4 / 3, abs_tol=0.2,
          reproducible=False, reason="fitted over w = 5..15 mm we get 0.68 (the sheets' "
          "bending carries most of the compliance); with the sheets' K_B x 1000 (nearly "
          "rigid panels) 1.36",
          figure="sensitivity.png"),
    Claim(id="mechanics.exponent_t", text="K* scales as t^(4/3) (link thickness)",
          where="Sec. Directional stiffness", case="stiffness", key="exponent_t",
          paper_value=4 / 3, abs_tol=0.2, reproducible=False,
          reason="varying the link thickness t2 alone we get 0.20: in our model the "
                 "paperboard sheets, not the links, carry most of the compliance (energy "
                 "shares); with nearly rigid panels 0.42, since the sheets' bars then hold "
                 "37 % of the energy",
          figure="sensitivity.png"),
    Claim(id="mechanics.fold60_rigid", text="flat-foldable eta = 60 deg: the elastic folding "
          "path shows no observable difference from the rigid one",
          where="Sec. Elastic folding paths, Fig. FoldingPaths(a)", case="folding_paths",
          key="eta60_max_beta_dev_deg", paper_value=0.0, abs_tol=2.0, unit="deg",
          reproducible=False,
          reason="from a 2 deg pre-fold (the exactly flat start buckles first into a non-Miura "
                 "mode at 0.37 N against 1.86 N for the Miura field) we get max |beta - "
                 "beta_rigid| = 8.0 deg up to theta = 70 deg, independent of the step size "
                 "(8.04/8.03/8.03 deg for lam0 = 0.4/0.2/0.07); the sheets bend (Miura "
                 "misfit 0.13 a); with the sheets' K_B x 10 (sensitivity) 0.53 deg",
          figure="folding_paths.png", paper_figure="Fig. FoldingPaths(a, i)"),
    Claim(id="mechanics.fold120_rigid", text="self-locking eta = 120 deg: the elastic path "
          "shows no observable difference from the rigid one before locking",
          where="Sec. Elastic folding paths, Fig. FoldingPaths(b)", case="folding_paths",
          key="eta120_max_beta_dev_deg", paper_value=0.0, abs_tol=2.0, unit="deg",
          reproducible=False,
          reason="from a 2 deg pre-fold we get 12.3 deg before the locking angle 35.3 deg; "
                 "links on different panels lean differently (spread up to ~20 deg); with "
                 "the sheets' K_B x 10 (sensitivity) 0.57 deg",
          figure="folding_paths.png", paper_figure="Fig. FoldingPaths(b, i)"),
    Claim(id="mechanics.fold90_E_trend", text="double-branch eta = 90 deg: the elastic path "
          "cuts the rigid sway/fold corner and approaches it as the Young's modulus grows "
          "(0.5 .. 2 E0)", where="Sec. Elastic folding paths, Fig. FoldingPaths(c, i)",
          case="folding_paths", key="eta90_transition_trend_with_E", paper_value="decreasing",
          reproducible=True,
          reason="from the flat sway state (beta0 = 88 deg) the sway-to-fold limit point (peak "
                 "folding force) falls 43.2, 39.9, 38.3, 35.5, 33.6 deg for 0.5..2 E0 (sheets' "
                 "E); the trend is the paper's but the corner is far from rigid (it saturates "
                 "near 18 deg as E1 -> 100 E0: the links' own compliance), the sheets fold "
                 "20 % off the Miura shape, and scaling both moduli changes nothing (exact "
                 "similarity, tested)",
          figure="folding_paths.png", paper_figure="Fig. FoldingPaths(c, i)"),
    Claim(id="mechanics.eta_star_symmetric", text="x-y coupling of the compliance vanishes at "
          "eta* (a circular polar plot) for the mirror-symmetric supports",
          where="new", case="stiffness", key="coupling_at_eta_star", beyond_paper=True,
          expected=0.0, abs_tol=1e-8, reason="mirror symmetry about the s-s plane"),
]
