"""Claims of the acoustic-cloak section (and beyond it), for ``spaced-origami reproduce``.

The plate tilt (23.1 deg), spacing (5 cm), hole size and the 80 links are inputs
of the case files, not claims.  The design study's tuned point is
:class:`Reported`, never claimed: it is scored out of sample instead.
"""

from __future__ import annotations

from origami_core.claims import Claim, Reported

__all__ = ["CLAIMS"]

_SEC = "Sec. Meter-scale acoustic cloak"
_Q_PACK = (r"The folded and deployed states of the origami cloak are shown in "
           r"Fig.~\ref{fig:Application}(a), and the packing ratio is 35.")
_Q_PERFECT = (r"After we cover the object with the cloak, a near perfect reflection appears "
              r"again with reflected waves appearing near identical to the pure ground case.")
_Q_BAND = (r"We set the frequency to $f_0=$ 300 Hz in this example, but the cloak works well "
           r"within a $f_0/3=$ 100 Hz bandwidth.")
_Q_DEPLOY = (r"The acoustic cloak only has cloaking effects when the origami structure is fully "
             r"deployed.")
_SLITS = ('opening = "slit", arrangement = "chevron" (acoustics.cloak.READING_2D, the 2-D '
          "reading acoustic_cloak derives): the paper's 2-D COMSOL cut read literally, its "
          "8 mm holes at d = 5 cm as 8 mm slits at 5 cm in 3 mm plates, the triangle matched "
          "to the slits' anisotropy, nine chevron plates on 80 links, the slits resolved in "
          "the mesh (docs/acoustics_readings.md)")
_NEAR_PERFECT = ("'near perfect' / 'near identical' read as a residual scattering at most a "
                 "tenth of the bare object's (s_cloak / s_object <= 0.1) everywhere over "
                 "250..350 Hz x 35..55 deg (f0 +- 50 Hz, the paper's bandwidth statement): the "
                 "worst case, since the paper's cloak 'works well' over that band; a reading of "
                 "words, not a printed precision")
_WORKS = "works_ratio = 0.6 ({case}): the cloak 'works' where s_cloak / s_object <= 0.6"
_OOS = ("scored out of sample: over 250..350 Hz x 35..55 deg (f0 +- 50 Hz, the optimiser saw "
        "280..320 x 40..50 and 300 Hz / 45 deg) and against the fixed paper-geometry object")

CLAIMS: list[Claim | Reported] = [
    Claim(id="acoustics.packing_ratio", text="the origami cloak has a packing ratio of 35",
          where=_SEC + ", Fig. Application(a)", case="acoustic_cloak", key="packing_ratio",
          paper_value=35.0, printed="35", quote=_Q_PACK, abs_tol=0.5,
          tol_basis="printed as an integer: +-0.5",
          reason="with eta = gamma = 60 deg the links stay vertical, so the stack height "
                 "barely changes: the circumscribed-cuboid ratio (theta 0 vs 85 deg) of the "
                 "derived nine-plate stack is {packing_ratio:.1f}, bounded by 1/cos(85 deg) = "
                 "11.5 for any gamma; the supplement's parameters are not available",
          figure="geometry.png", paper_figure="Fig. Application(a)"),
    Claim(id="acoustics.cloak_near_perfect_reading2d",
          text="covered by the cloak, the object gives a near perfect ground reflection: the "
               "paper's 2-D model read literally (8 mm slits, the slit-matched triangle), "
               "scored over the band",
          where=_SEC + ", Fig. Application(b)", case="acoustic_cloak",
          key="band_worst_ratio_reading2d", kind="reading",
          paper_value="near perfect reflection",
          printed="a near perfect reflection appears again", quote=_Q_PERFECT, expected=0.0,
          abs_tol=0.1, tol_basis=_NEAR_PERFECT, reading=_SLITS,
          others=(("band mean", "band_mean_ratio_reading2d"),
                  ("300 Hz / 45 deg (one point)", "ratio_reading2d"),
                  ("zero-thickness impedance twin of the slits, 300 Hz",
                   "ratio_reading2d_twin"),
                  ("3 mm plates with the slits as a transfer impedance: band worst",
                   "band_worst_ratio_reading2d_impedance"),
                  ("specular sector, 300 Hz", "specular_ratio_reading2d"),
                  ("back-scatter sector, 300 Hz", "backscatter_ratio_reading2d")),
          reason="the slits' lower anisotropy (A = {reading2d_design/plate_anisotropy:.2f}) "
                 "lowers the rigid-plate floor but the slit-matched triangle (c = "
                 "{reading2d_design/c:.3f}, object H1 = {reading2d_design/H1:.3f} m) is still "
                 "{reading2d_design/rho_ratio:.2f} times too dense and "
                 "{reading2d_design/impedance_ratio:.2f} times mismatched in impedance "
                 "(docs/acoustics_readings.md); over {band_frequencies_hz/0:.0f}.."
                 "{band_frequencies_hz/-1:.0f} Hz x {band_incidences_deg/0:.0f}.."
                 "{band_incidences_deg/-1:.0f} deg s_cloak / s_object is "
                 "{band_mean_ratio_reading2d:.2f} on average, {band_worst_ratio_reading2d:.2f} "
                 "at worst ({band_model_reading2d} model); at 300 Hz / 45 deg "
                 "{ratio_reading2d:.2f}, the echo towards the source changes by "
                 "{echo_reduction_dB_reading2d:+.1f} dB",
          figure="sectors.png", paper_figure="Fig. Application(b)"),
    Claim(id="acoustics.cloak_near_perfect_physical",
          text="the same for the physical cloak the paper describes: 8 mm circular holes at 5 "
               "cm in rigid plates (as a transfer impedance), scored over the band",
          where=_SEC + ", Fig. Application(b)", case="acoustic_cloak",
          key="band_worst_ratio", kind="paper", paper_value="near perfect reflection",
          printed="a near perfect reflection appears again", quote=_Q_PERFECT, expected=0.0,
          abs_tol=0.1, tol_basis=_NEAR_PERFECT,
          others=(("band mean", "band_mean_ratio"),
                  ("300 Hz / 45 deg (one point)", "ratio_cloak_object"),
                  ("specular sector, 300 Hz", "specular_ratio"),
                  ("back-scatter sector, 300 Hz", "backscatter_ratio"),
                  ("homogenised plates, 300 Hz", "ratio_homogenised"),
                  ("rigid plates, 300 Hz", "ratio_rigid"),
                  ("ideal transformation medium, 300 Hz", "ratio_ideal")),
          reason="cause: the impedance mismatch. Matched to the holes' anisotropy A = "
                 "{plate_anisotropy:.2f}, the rigid-plate medium is sqrt(A) rho_par / rho0 = "
                 "{rho_ratio:.2f} times too dense on both axes (det rho' = rho0^2 for every "
                 "transformation medium) and its bulk modulus {kappa_plates:.2f} kappa0 faces "
                 "the {required_kappa_ratio:.2f} kappa0 the map asks for: "
                 "{impedance_ratio:.2f} times the map's impedance "
                 "(docs/acoustics_readings.md). Over the band s_cloak / s_object is "
                 "{band_mean_ratio:.2f} on average, {band_worst_ratio:.2f} at worst "
                 "({ratio_cloak_object:.2f} at 300 Hz / 45 deg); a detector sees the specular "
                 "lobe cut to {specular_ratio:.2f} but {backscatter_ratio:.2f} of the "
                 "back-scatter, and the echo towards the source changes by "
                 "{echo_reduction_dB:+.1f} dB; the ideal medium gives {ratio_ideal:.1e}",
          figure="pattern.png", paper_figure="Fig. Application(b)"),
    Claim(id="acoustics.ideal_medium",
          text="the exact transformation medium of the linear map cancels the object's "
               "scattering (s_ideal ~ 0)", where="new", case="acoustic_cloak",
          key="s_ideal", kind="check", expected=0.0, abs_tol=0.01,
          tol_basis="1 % of the bare object's s (about 1.3), the mesh's discretisation level",
          figure="fields.png"),
    Claim(id="acoustics.hole_inertance",
          text="unit-cell FEM inertance of the 8 mm holes at 5 cm in 3 mm plates agrees with "
               "Fok's end-correction formula (0.4174 m)", where="new",
          case="acoustic_cloak", key="ell_hole_fem_m", kind="check", expected=0.41737,
          rel_tol=0.02, unit="m", tol_basis="2 %: the formula's stated accuracy"),
    Claim(id="acoustics.bandwidth",
          text="the cloak works well within a f0/3 = 100 Hz bandwidth around 300 Hz",
          where=_SEC, case="cloak_bandwidth", key="band_width_hz", kind="reading",
          paper_value=100.0, printed="100 Hz", quote=_Q_BAND, abs_tol=0.5, unit="Hz",
          tol_basis="printed to the hertz: +-0.5 Hz", reading=_WORKS.format(case="cloak_bandwidth"),
          others=(("works_ratio 0.3", "band_width_hz_by_ratio/0.3"),
                  ("works_ratio 0.5", "band_width_hz_by_ratio/0.5"),
                  ("works_ratio 0.8", "band_width_hz_by_ratio/0.8")),
          reason="the plate cloak never works 'well' (s_cloak / s_object >= {ratio_min:.2f} over "
                 "{frequencies_hz/0:.0f}..{frequencies_hz/-1:.0f} Hz, 30..60 deg); the "
                 "contiguous band at 45 deg around 300 Hz with ratio <= {works_ratio} is "
                 "{band_low_hz:.0f}..{band_high_hz:.0f} Hz",
          figure="bandwidth.png", paper_figure="Fig. Application(b)"),
    Claim(id="acoustics.deployed_only",
          text="the cloak only has cloaking effects when fully deployed",
          where=_SEC, case="cloak_deployment", key="theta_works_max_deg", kind="reading",
          paper_value="only has cloaking effects when the origami structure is fully deployed",
          printed="only has cloaking effects when the origami structure is fully deployed",
          quote=_Q_DEPLOY, expected=0.0, abs_tol=2.5, unit="deg",
          tol_basis="half the case's smallest fold-angle step (5 deg)",
          reading=_WORKS.format(case="cloak_deployment"),
          others=(("any benefit (ratio < 1)", "theta_helps_max_deg"),),
          reason="s_cloak / s_object rises smoothly with the fold angle ({ratio/0:.2f} deployed, "
                 "{ratio/-1:.2f} at {theta_deg/-1:.0f} deg); it stays <= {works_ratio} up to "
                 "theta = {theta_works_max_deg:.0f} deg: partial deployment still cloaks partly",
          figure="deployment.png", paper_figure="Fig. Application(b)"),
    Claim(id="acoustics.design_oos_worst",
          text="a realisable (transfer-impedance) design keeps s_cloak <= 0.3 s_object of the "
               "paper-geometry object over the whole band (worst case; the issue's target), "
               "for the design tuned at 300 Hz / 45 deg; " + _OOS, where="new",
          case="cloak_design", key="best_oos_worst_vs_paper_object", kind="beyond",
          expected=0.0, abs_tol=0.3, tol_basis="the target 0.3 itself",
          reason="worst {best_oos_worst_vs_paper_object:.2f}, mean "
                 "{best_oos_mean_vs_paper_object:.2f} against the paper-geometry object "
                 "(against its own object worst {best_oos_worst:.2f}, mean {best_oos_mean:.2f}) "
                 "over {oos_frequencies_hz} Hz x {oos_incidences_deg} deg: tuned to one point, "
                 "the inertance valley is narrow",
          figure="candidates.png"),
    Claim(id="acoustics.design_robust_oos_worst",
          text="the same for the most robust design (lowest worst case over 280..320 Hz x "
               "40..50 deg); " + _OOS, where="new", case="cloak_design",
          key="robust_best_oos_worst_vs_paper_object", kind="beyond", expected=0.0,
          abs_tol=0.3, tol_basis="the target 0.3 itself",
          reason="worst {robust_best_oos_worst_vs_paper_object:.2f}, mean "
                 "{robust_best_oos_mean_vs_paper_object:.2f} against the paper-geometry object; "
                 "rigid plates cannot give the bulk modulus c kappa0 < kappa0 the map asks for",
          figure="candidates.png"),
    Reported(id="acoustics.design_tuned_point",
             text="the design study's best design at the point it was optimised for (300 Hz, "
                  "45 deg), against its own (smaller) object: an optimiser output",
             case="cloak_design", key="best_ratio", figure="candidates.png"),
    Reported(id="acoustics.design_tuned_point_paper_object",
             text="the same design at 300 Hz / 45 deg against the paper-geometry object",
             case="cloak_design", key="best_ratio_vs_paper_object", figure="candidates.png"),
    Reported(id="acoustics.design_tuned_object_height",
             text="object height H1 of that design", case="cloak_design",
             key="best_object_height_m", unit="m"),
    Reported(id="acoustics.paper_object_height", text="object height H1 of the paper geometry",
             case="cloak_design", key="reference_object_height_m", unit="m"),
]
