"""Claims of the acoustic-cloak section (and beyond it), for ``spaced-origami reproduce``."""

from __future__ import annotations

from origami_core.claims import Claim

__all__ = ["CLAIMS"]

_SEC = "Sec. 5.1 'Meter-scale acoustic cloak'"

CLAIMS: list[Claim] = [
    Claim(id="acoustics.plate_tilt", text="the nine plates are tilted 23.1 deg to the ground",
          where=_SEC, case="acoustic_cloak", key="plate_tilt_deg", paper_value=23.1,
          abs_tol=0.01, unit="deg", figure="geometry.png", paper_figure="Fig. Application (a)"),
    Claim(id="acoustics.plate_spacing", text="the plates are evenly spaced at d = 5 cm",
          where=_SEC, case="acoustic_cloak", key="plate_spacing_m", paper_value=0.05,
          abs_tol=1e-6, unit="m", figure="geometry.png", paper_figure="Fig. Application (a)"),
    Claim(id="acoustics.n_links", text="the nine perforated plates are joined by 80 links",
          where=_SEC, case="acoustic_cloak", key="n_links", paper_value=80, unit="links"),
    Claim(id="acoustics.packing_ratio", text="the origami cloak has a packing ratio of 35",
          where=_SEC, case="acoustic_cloak", key="packing_ratio", paper_value=35.0,
          rel_tol=0.1, reproducible=False,
          reason="with eta = gamma = 60 deg the links stay vertical, so the stack height "
                 "barely changes; the circumscribed-cuboid ratio (theta 0 vs 85 deg) of the "
                 "derived nine-plate stack is 10.0, bounded by 1/cos(85 deg) = 11.5 for any "
                 "gamma (PAPER_NOTES); the supplement's parameters are not available",
          figure="geometry.png", paper_figure="Fig. Application (a)"),
    Claim(id="acoustics.cloak_near_perfect",
          text="covered by the cloak, the object gives a near perfect ground reflection",
          where=_SEC, case="acoustic_cloak", key="ratio_cloak_object", paper_value=0.0,
          abs_tol=0.3, reproducible=False,
          reason="rigid plates can only raise the bulk modulus (1.06 kappa0) while the map "
                 "asks for 0.39 kappa0: the anisotropy-matched plate medium is 2.9 times too "
                 "heavy and too stiff; the transfer-impedance plate cloak gives s_cloak / "
                 "s_object = 0.48 (homogenised 0.59); the ideal medium gives 2e-4; the best "
                 "design of the cloak_design study gives 0.296 at 300 Hz (0.26..0.61 over "
                 "280..320 Hz x 40..50 deg)",
          figure="fields.png", paper_figure="Fig. Application (b)"),
    Claim(id="acoustics.ideal_medium",
          text="the exact transformation medium of the linear map cancels the object's "
               "scattering (s_ideal ~ 0)", where="new", case="acoustic_cloak",
          key="s_ideal", beyond_paper=True, expected=0.0, abs_tol=0.01,
          figure="fields.png"),
    Claim(id="acoustics.hole_inertance",
          text="unit-cell FEM inertance of the 8 mm holes at 5 cm in 3 mm plates agrees with "
               "Fok's end-correction formula (0.4174 m)", where="new",
          case="acoustic_cloak", key="ell_hole_fem_m", beyond_paper=True, expected=0.41737,
          rel_tol=0.02, unit="m"),
    Claim(id="acoustics.bandwidth",
          text="the cloak works well within a f0/3 = 100 Hz bandwidth around 300 Hz",
          where=_SEC, case="cloak_bandwidth", key="band_width_hz", paper_value=100.0,
          rel_tol=0.25, unit="Hz", reproducible=False,
          reason="the plate cloak never works 'well' (s_cloak / s_object >= 0.41 over 200..400 "
                 "Hz, 30..60 deg); band_width_hz is the contiguous band at 45 deg around "
                 "300 Hz where the ratio stays <= 0.6 (200..313 Hz), a looser criterion",
          figure="bandwidth.png"),
    Claim(id="acoustics.deployed_only",
          text="the cloak only has cloaking effects when fully deployed",
          where=_SEC, case="cloak_deployment", key="theta_works_max_deg", paper_value=0.0,
          abs_tol=2.5, unit="deg", reproducible=False,
          reason="s_cloak / s_object rises smoothly with the fold angle (0.50 deployed, 1.05 "
                 "at 85 deg); it stays <= 0.6 up to theta = 20 deg: partial deployment still "
                 "cloaks partly",
          figure="deployment.png"),
    Claim(id="acoustics.design_target",
          text="some design freedom (Miura panel length, hole size and pitch, triangle member, "
               "plate thickness) brings the realisable (transfer-impedance) cloak to s_cloak <= "
               "0.3 s_object at 300 Hz, 45 deg (issue target)", where="new",
          case="cloak_design", key="best_ratio", beyond_paper=True, expected=0.0, abs_tol=0.3,
          reason="reached at the design point only, by 1.5 %: 0.2956 at ppw 10 (0.2939 at ppw "
                 "18) with 2.5 cm Miura panels, 5 mm end clearance and 2.5 mm plates with the "
                 "paper's 8 mm holes at 5 cm, matched member (object H1 0.728 m vs 0.754 m); "
                 "the combined search (158 designs, cloak_design_search) finds the same "
                 "valley floor 0.2956; over 280..320 Hz x 40..50 deg the design gives "
                 "0.26..0.61",
          figure="candidates.png"),
    Claim(id="acoustics.design_target_band",
          text="a realisable (transfer-impedance) design keeps s_cloak <= 0.3 s_object over "
               "280..320 Hz x 40..50 deg (robust version of the issue target)", where="new",
          case="cloak_design", key="robust_best_worst", beyond_paper=True, expected=0.0,
          abs_tol=0.3, reproducible=False,
          reason="the lowest worst case of the combined search (grid + Nelder-Mead on the worst "
                 "case) is 0.420 (1 mm plates, 6 mm holes at 4 cm, matched member; mean 0.367; "
                 "object H1 0.60 m = 0.79 of the paper's); thinner plates lower the impedance "
                 "mismatch (2.43 vs 2.91) but only by raising c, i.e. shrinking the object; "
                 "rigid plates cannot give the bulk modulus c kappa0 < kappa0 the map asks for",
          figure="candidates.png"),
]
