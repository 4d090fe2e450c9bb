"""The origami ground cloak: design, the core's Stack, and its placement in the scenes.

Stage one of the chain (geometry / design).  :func:`derive_design` turns the
physical choices (:class:`CloakSpec`: plate tilt, number, spacing, thickness,
holes, Miura cell, links) into a :class:`CloakDesign`:

1. the perforated plates' effective medium, from the unit-cell FEM
   (:func:`acoustics.unitcell.plate_cell`) or the end-correction formulas, of
   the plate openings ``opening`` (:data:`OPENINGS`: circular holes, or the
   2-D reading's slits);
2. the member of the 23.1-deg family of linear ground-cloak maps whose
   anisotropy equals the plates' (:func:`acoustics.design.design_triangle`);
3. the scale: the right-half cloak triangle ``(0, H1), (w, 0), (0, H2)`` is
   exactly ``n_plates`` spacings thick across the plates, one plate in the
   middle of each layer;
4. the origami ``Stack`` (:func:`cloak_stack`): one Miura sheet per plate,
   ``Sheet.rect(nx, ny_k, j0=j0_k, hole_pitch, hole_diameter, thickness)`` whose
   panels (length ``a`` along the cut at theta = 0) are the largest whole
   number that fits the chord of its layer with ``clearance`` at both ends, and
   ``n_links`` links spread over the gaps.

The acoustics never re-types the plate geometry: :func:`plate_polylines` cuts
``stack.state(theta)`` with :meth:`StackState.cross_section` and maps the cut's
``(y, z)`` frame into the scene (``y`` along the plate direction, tilted
``tilt`` below the ground towards +x; ``z`` along its normal), anchored at the
bottom layer's lattice origin.  ``arrangement`` (:data:`ARRANGEMENTS`) says
how the left half is made: ``"mirrored"``, the mirror image of the right
half's Stack (one Stack per half, both identical); ``"chevron"``, one Stack
whose sheets span both halves as chevrons folded at x = 0 (step 4 then fits
each sheet into its layer's chord unfolded about the axis; while folding, each
layer slides along its plate line so that its apex stays on the axis).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import partial

import numpy as np
from numpy.typing import NDArray

from origami_core import Link, LinkSite, MiuraCell, Sheet, Stack
from origami_core.cases import param
from origami_core.validation import check_range

from .design import (
    GroundCloakMap,
    PlateMedium,
    design_triangle,
    family_member,
    hole_inertance,
    impedance_mismatch,
    slit_inertance,
)
from .fields import GaussianBeam, WithImage
from .plates import PLATE_MATERIALS, PLATE_MOTIONS, PlateDynamics, plate_dynamics, plate_material
from .scenes import Medium, Plate, Polygon, Scene
from .unitcell import plate_cell

__all__ = ["CloakSpec", "CloakDesign", "derive_design", "cloak_stack", "plate_polylines",
           "ground_scene", "object_scene", "cloak_scene", "PLATE_MODELS", "OPENINGS",
           "ARRANGEMENTS", "READING_2D", "ACRYLIC_THICKNESSES", "SceneLayout"]

Array = NDArray[np.float64]
_D = np.deg2rad
PLATE_MODELS = ("impedance", "homogenised", "ideal", "impedance_slit", "literal_slit", "rigid")
"""Cloak models: transfer-impedance plates (the design's openings as inertance,
default), homogenised plate medium, ideal transformation medium, impedance plates
with the inertance of a 2-D slit of the hole's diameter (hole designs only),
plates with literal slit openings (zero thickness; for a slit design these are
its own openings resolved, for a hole design the naive 2-D reading of a hole),
plates without holes."""


OPENINGS = ("hole", "slit")
"""Readings of the paper's "circular holes of diameter s = 8 mm at an interval d":
``"hole"``, circular holes on a square lattice (the physical 3-D cloak, its 2-D
model carries them as a transfer impedance); ``"slit"``, the paper's 2-D COMSOL
model read literally, where an opening of a 2-D cut is a slit of width s at
pitch d (docs/acoustics_readings.md)."""

ARRANGEMENTS = ("mirrored", "chevron")
"""How the plates of the two halves come from the Stack: ``"mirrored"``, one Stack
placed in the right half and its mirror image in the left (18 plates and 160
links for the paper's 9 and 80; plates stop ``clearance`` short of the axis);
``"chevron"``, one Stack whose every sheet is one chevron plate, its right part
tilted down towards +x, the rest mirrored, joined at x = 0 (the paper's nine
plates and 80 links)."""

READING_2D: dict[str, str] = {"opening": "slit", "arrangement": "chevron"}
"""CloakSpec overrides of the paper-2D reading (docs/acoustics_readings.md): 8 mm
slits at 5 cm and the paper's count, nine chevron plates on 80 links.  The
slit-matched triangle is small (w = 0.79 m for t = 3 mm): with the 5 cm Miura
panels only the chevron sheets fit every layer ("mirrored" needs a <= 2 cm)."""

ACRYLIC_THICKNESSES: tuple[float, ...] = (1.5e-3, 2e-3, 3e-3, 4.5e-3, 6e-3)
"""Plate thicknesses [m] to report the cloak against: the paper names acrylic
plates but prints no thickness; 1.5 mm is the one acrylic thickness it prints
(the rigid prototype, Sec. "Elastic folding paths"), 6 mm a stated upper end of the
range; 3 mm is the assumed default ``t``.  Never chosen by the 300 Hz ratio."""


@dataclass(frozen=True)
class CloakSpec:
    """Physical choices of the cloak (SI units, radians); the one declaration of these fields.

    Case files set them through :class:`acoustics.params.CloakParams`, which adds
    the scene and solver settings.
    """

    tilt: float = param(_D(23.1), "plate tilt to the ground (light axis of the map)", angle=True,
                        lo=0, hi=45, lo_open=True, hi_open=True)
    n_plates: int = param(9, "number of plates (Miura sheets) per half", lo=2, hi=100)
    d: float = param(0.05, "plate spacing = link length", unit="m", lo=0, hi=100.0, lo_open=True)
    t: float = param(3e-3, "plate thickness (acrylic, assumed)", unit="m", lo=0, hi=1.0)
    hole_diameter: float = param(8e-3, "opening size s: hole diameter (slit width with "
                                 "opening = 'slit')", unit="m", lo=0, hi=100.0, lo_open=True)
    hole_pitch: float = param(0.05, "opening interval (square hole lattice, or slit pitch)",
                              unit="m", lo=0, hi=100.0, lo_open=True)
    a: float = param(0.05, "Miura panel side a (along the cut)", unit="m", lo=0, hi=100.0,
                     lo_open=True)
    b: float = param(0.05, "Miura panel side b", unit="m", lo=0, hi=100.0, lo_open=True)
    gamma: float = param(_D(60.0), "Miura sector angle", angle=True, lo=0, hi=90, lo_open=True,
                         hi_open=True)
    eta: float = param(_D(60.0), "link orientation angle", angle=True, lo=0, hi=180)
    link_w: float = param(0.01, "link width", unit="m", lo=0, hi=100.0, lo_open=True)
    link_t: float = param(0.6e-3, "link thickness", unit="m", lo=0, hi=1.0, lo_open=True)
    nx: int = param(20, "Miura panels across the 2-D cut (out of plane)", lo=1, hi=200)
    n_links: int = param(80, "links of the stack", lo=1, hi=100_000)
    clearance: float = param(0.01, "minimum gap between a plate end and the triangle sides",
                             unit="m", lo=0, hi=100.0)
    cell_model: str = param("fem", "plate inertance from the unit-cell FEM or the formula",
                            choices=("fem", "formula"))
    member_c: float = param(0.0, "triangle member det A (0: match the plates' anisotropy)",
                            lo=0, hi=1, hi_open=True)
    opening: str = param("hole", "plate openings: circular holes on a square lattice (the "
                         "physical cloak) or 2-D slits of width hole_diameter at hole_pitch "
                         "(the paper's 2-D COMSOL reading)", choices=OPENINGS)
    arrangement: str = param("mirrored", "plates of the two halves: one Stack placed in the "
                             "right half and mirrored (2 n_plates plates, 2 n_links links), or "
                             "one Stack of n_plates chevron plates continuous across x = 0 "
                             "(the paper's count)", choices=ARRANGEMENTS)
    plate_material: str = param("acrylic", "plate material: panel mass rho_s t and bending "
                                "stiffness (acoustics.plates.PLATE_MATERIALS)",
                                choices=tuple(PLATE_MATERIALS))
    plate_motion: str = param("rigid", "plate motion beside the holes: rigid (the paper), limp "
                              "(free mass m_s) or flexural (m_s on the bending stiffness of a "
                              "simply supported a x b panel)", choices=PLATE_MOTIONS)

    def __post_init__(self) -> None:
        check_range("tilt", np.rad2deg(self.tilt), 0.0, 45.0, lo_open=True, hi_open=True,
                    unit="deg")
        check_range("n_plates", self.n_plates, 2)
        check_range("d", self.d, 0.0, lo_open=True, unit="m")
        check_range("t", self.t, 0.0, self.d, hi_open=True, unit="m")
        check_range("hole_diameter", self.hole_diameter, 0.0, self.hole_pitch, lo_open=True,
                    hi_open=True, unit="m")
        check_range("clearance", self.clearance, 0.0, unit="m")
        if self.member_c:
            check_range("member_c", self.member_c, 0.0, 1.0, lo_open=True, hi_open=True)
        if self.cell_model not in ("fem", "formula"):
            raise ValueError(f"cell_model = {self.cell_model!r} is not one of 'fem', 'formula'")
        if self.opening not in OPENINGS:
            raise ValueError(f"opening = {self.opening!r} is not one of "
                             f"{', '.join(map(repr, OPENINGS))}")
        if self.arrangement not in ARRANGEMENTS:
            raise ValueError(f"arrangement = {self.arrangement!r} is not one of "
                             f"{', '.join(map(repr, ARRANGEMENTS))}")
        plate_material(self.plate_material)  # ValueError naming the field and the choices
        if self.plate_motion not in PLATE_MOTIONS:
            raise ValueError(f"plate_motion = {self.plate_motion!r} is not one of "
                             f"{', '.join(map(repr, PLATE_MOTIONS))}")

    @property
    def porosity(self) -> float:
        """Open-area fraction: ``pi s^2 / (4 p^2)`` (square hole lattice) or ``s / p`` (slits)."""
        if self.opening == "slit":
            return float(self.hole_diameter / self.hole_pitch)
        return float(np.pi * self.hole_diameter**2 / (4 * self.hole_pitch**2))


@dataclass(frozen=True, eq=False)
class CloakDesign:
    """A derived cloak (see :func:`derive_design`)."""

    spec: CloakSpec
    plates: PlateMedium
    cmap: GroundCloakMap
    offsets: Array  # normal offsets n . P of the plate lines [m]
    stack: Stack | None
    chords: Array  # (n_plates, 2) s-range of each layer's chord in the triangle [m]
    # (chevron: the chord unfolded, from its mirror image's outer end to its right end)
    ell_formula: float
    ell_fem: float | None
    info: dict = field(default_factory=dict)

    @property
    def u(self) -> Array:
        """Plate direction of the right half (down towards +x)."""
        return np.array([np.cos(self.spec.tilt), -np.sin(self.spec.tilt)])

    @property
    def n(self) -> Array:
        """Plate normal of the right half (pointing up)."""
        return np.array([np.sin(self.spec.tilt), np.cos(self.spec.tilt)])


def _tri_projection(cmap: GroundCloakMap, n: Array) -> Array:
    return cmap.half_polygon(+1) @ n


def _chord(poly: Array, origin: Array, u: Array) -> tuple[float, float]:
    """Parameter range s of the line origin + s u inside the convex polygon."""
    lo, hi = -np.inf, np.inf
    m = len(poly)
    centre = poly.mean(axis=0)
    for i in range(m):  # loop over the 3 edges of a triangle
        p0, p1 = poly[i], poly[(i + 1) % m]
        e = p1 - p0
        nrm = np.array([e[1], -e[0]])
        if nrm @ (centre - p0) > 0:
            nrm = -nrm  # outward
        den = nrm @ u
        num = nrm @ (p0 - origin)
        if abs(den) < 1e-15:
            if num < 0:
                return np.nan, np.nan
            continue
        s = num / den
        if den > 0:
            hi = min(hi, s)
        else:
            lo = max(lo, s)
    return lo, hi


def cloak_stack(spec: CloakSpec, chords: Array) -> Stack:
    """The origami Stack of the cloak: one sheet per plate, ``spec.n_links`` links.

    ``chords[k] = (s_lo, s_hi)`` is the room along layer k's line [m]; the
    sheet gets the panels ``j0 .. j0 + ny - 1`` with ``j0 a >= s_lo + clearance``
    and ``(j0 + ny) a <= s_hi - clearance`` (the cut at the stack's middle is at
    a b-crease, where the zig-zag offset of the lattice is zero).
    """
    a = spec.a
    sheets, spans = [], []
    for k, (lo, hi) in enumerate(chords):
        j0 = int(np.ceil((lo + spec.clearance) / a - 1e-9))
        j1 = int(np.floor((hi - spec.clearance) / a + 1e-9))
        if j1 - j0 < 1:
            raise ValueError(f"plate {k}: its layer's chord {hi - lo:.3f} m holds no panel of "
                             f"a = {a:g} m with clearance {spec.clearance:g} m; use a smaller a")
        sheets.append(Sheet.rect(spec.nx, j1 - j0, i0=0, j0=j0, hole_pitch=spec.hole_pitch,
                                 hole_diameter=spec.hole_diameter, thickness=spec.t))
        spans.append((j0, j1))
    gaps = spec.n_plates - 1
    per_gap = np.full(gaps, spec.n_links // gaps)
    per_gap[: spec.n_links % gaps] += 1
    sites = []
    for k in range(gaps):
        lo = max(spans[k][0], spans[k + 1][0])
        hi = min(spans[k][1], spans[k + 1][1])
        rows = [j for j in range(lo, hi) if j % 2 == 0]
        if not rows:
            raise ValueError(f"gap {k}: plates {k} and {k + 1} share no even panel row for links")
        rows = sorted({rows[0], rows[-1]})
        n_k = int(per_gap[k])
        counts = [n_k // len(rows) + (r < n_k % len(rows)) for r in range(len(rows))]
        for j, cnt in zip(rows, counts, strict=True):
            cols = np.unique(np.linspace(0, spec.nx - 1, cnt + 2)[1:-1].round().astype(int))
            if cols.size < cnt:
                raise ValueError(f"gap {k}: {cnt} links do not fit on {spec.nx} panel columns")
            sites += [LinkSite(k, int(i), int(j)) for i in cols]
    cell = MiuraCell(spec.a, spec.b, spec.gamma)
    link = Link(spec.eta, spec.d, spec.link_w, spec.link_t)
    return Stack(cell, link, sheets, sites)


def derive_design(spec: CloakSpec | None = None, *, build_stack: bool = True,
                  **kw) -> CloakDesign:
    """Derive the triangle, the plate lines and the Stack from ``spec`` (or keywords).

    ``build_stack=False`` skips the Stack (enough for the ideal and homogenised
    models, e.g. in design-space scans where a layer may hold no whole panel).
    """
    spec = spec or CloakSpec(**kw)
    if kw and spec is not None:
        spec = replace(spec, **kw)
    formula = slit_inertance if spec.opening == "slit" else hole_inertance
    ell_formula = formula(spec.t, spec.hole_diameter, spec.hole_pitch)
    ell_fem = None
    if spec.cell_model == "fem":
        cell = plate_cell(spec.opening, spec.d, spec.t, spec.hole_diameter, spec.hole_pitch)
        ell_fem = cell.ell
    ell = ell_fem if ell_fem is not None else ell_formula
    pm = PlateMedium(spec.d, spec.t, ell, spec.porosity)
    if not spec.member_c:  # 0 (or None): the member whose anisotropy matches the plates
        alpha, c = design_triangle(spec.tilt, pm.anisotropy)
    else:  # another member of the same tilt (anisotropy no longer matched)
        c = spec.member_c
        alpha = family_member(spec.tilt, c)
    n = np.array([np.sin(spec.tilt), np.cos(spec.tilt)])
    u = np.array([np.cos(spec.tilt), -np.sin(spec.tilt)])
    unit = GroundCloakMap(1.0, alpha, alpha / (1.0 - c))
    proj = _tri_projection(unit, n)
    w = spec.n_plates * spec.d / (proj.max() - proj.min())
    cmap = GroundCloakMap(w, alpha * w, alpha * w / (1.0 - c))
    proj = _tri_projection(cmap, n)
    offsets = proj.min() + (np.arange(spec.n_plates) + 0.5) * spec.d
    base = proj.min() + 0.5 * spec.d  # layer 0 of the stack sits on this line
    poly = cmap.half_polygon(+1)
    chords = np.array([_chord(poly, o * n, u) for o in offsets])
    if spec.arrangement == "chevron":  # unfold: the chord's mirror image before its axis end
        axis = offsets * n[0] + chords[:, 0] * u[0]  # x of each chord's lower end
        if np.abs(axis).max() > 1e-9 * w:
            raise ValueError("chevron plates need every layer to start on the symmetry axis "
                             f"(H1/w = {alpha:.4f} < tan(tilt) = {np.tan(spec.tilt):.4f} fails)")
        chords = np.column_stack([2.0 * chords[:, 0] - chords[:, 1], chords[:, 1]])
    stack = cloak_stack(spec, chords) if build_stack else None
    info = dict(alpha=alpha, c=c, w=w, H1=cmap.H1, H2=cmap.H2, base_offset=base,
                anisotropy=pm.anisotropy, **impedance_mismatch(cmap, pm))
    return CloakDesign(spec, pm, cmap, offsets, stack, chords, ell_formula, ell_fem, info)


def plate_polylines(design: CloakDesign, theta: float = 0.0
                    ) -> tuple[list[Array], list[Array], object]:
    """Plate profiles and hole centres of both halves in scene coordinates [m].

    Returns ``(polylines, hole_centres, state)``; the right half's pieces come
    first, then their mirror images.
    """
    lines, holes, maps, state = _placed_pieces(design, theta)
    copies = range(2 if design.spec.arrangement == "mirrored" else 1)
    return ([m(p)[c] for c in copies for p, m in zip(lines, maps, strict=True)],
            [m(h, False)[c] for c in copies for h, m in zip(holes, maps, strict=True)], state)


_MIRROR = np.array([-1.0, 1.0])


def _placed_pieces(design: CloakDesign, theta: float
                   ) -> tuple[list[Array], list[Array], list[Callable[..., list[Array]]], object]:
    """The cut of every sheet piece placed straight in the right half's frame [m].

    Returns ``(polylines, hole_centres, maps, state)``: ``maps[i](q, apex=True)``
    takes points ``q`` (k, 2) of piece i in that frame to their scene copies
    (``"mirrored"``: ``[q, mirror image]``; ``"chevron"``: one polyline, the
    part before the apex folded onto the left half, the apex inserted where a
    segment crosses it when ``apex``).
    """
    if design.stack is None:
        raise ValueError("this design was derived with build_stack=False: no plates to place")
    u, n = design.u, design.n
    base = design.info["base_offset"]

    def place(cs):
        return ([yz[:, :1] * u + (base + yz[:, 1:]) * n for yz in cs.polylines],
                [yz[:, :1] * u + (base + yz[:, 1:]) * n for yz in cs.hole_centres])

    state = design.stack.state(theta)
    lines, holes = place(state.cross_section())
    if design.spec.arrangement == "mirrored":
        return lines, holes, [lambda q, apex=True: [q, q * _MIRROR]] * len(lines), state
    # chevron: the apex is the material point of each piece that lies on the symmetry
    # axis x = 0 when deployed (arc length along the cut = length in the panel); while
    # folding, each layer slides along its own plate line to keep it there, so both arms
    # shrink towards the axis and the layers keep the Stack's normal spacing
    flat, _ = place(design.stack.state(0.0).cross_section())
    if len(flat) != len(lines):
        raise ValueError("chevron plates need one piece per sheet at every theta")
    maps = []
    for k, (q0, q) in enumerate(zip(flat, lines, strict=True)):
        arc0 = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q0, axis=0), axis=1))])
        if not q0[0, 0] < 0.0 < q0[-1, 0]:
            raise ValueError(f"chevron plate {k} does not cross the symmetry axis x = 0 "
                             f"(x from {q0[0, 0]:.3f} to {q0[-1, 0]:.3f} m)")
        sigma = np.interp(0.0, q0[:, 0], arc0)  # x rises along the deployed (straight) cut
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
        top = np.array([np.interp(sigma, arc, q[:, 0]), np.interp(sigma, arc, q[:, 1])])
        maps.append(partial(_chevron, u=u, y_apex=float(top @ u), shift=float(top[0] / u[0])))
    return lines, holes, maps, state


def _chevron(q: Array, apex: bool = True, *, u: Array, y_apex: float, shift: float
             ) -> list[Array]:
    """Points ``q`` of a piece in the right half's frame on the chevron [m]: slid by
    ``-shift`` along the plate direction ``u`` (the apex onto x = 0, the normal offsets
    kept), the part with ``q . u < y_apex`` reflected across the apex's normal and
    mirrored onto the left half."""
    y = q @ u
    if apex:  # a vertex where a segment crosses the apex, so the kink is exact
        cross = np.flatnonzero((y[:-1] - y_apex) * (y[1:] - y_apex) < 0.0)
        f = ((y_apex - y[cross]) / (y[cross + 1] - y[cross]))[:, None]
        q = np.insert(q, cross + 1, q[cross] + f * (q[cross + 1] - q[cross]), axis=0)
        y = q @ u
    left = y < y_apex
    out = q - shift * u
    out[left] += 2.0 * (y_apex - y[left])[:, None] * u
    out[left, 0] *= -1.0
    return [out]


@dataclass(frozen=True)
class SceneLayout:
    """Physical box, observation region and beam of the ground scenes [m, rad]."""

    margin_x: float = 1.9
    margin_y: float = 1.9
    obs_gap: float = 0.2
    incidence: float = np.deg2rad(45.0)
    waist: float = 1.5

    def box(self, design: CloakDesign) -> tuple[float, float, float, float]:
        X = design.cmap.w + self.margin_x
        return (-X, X, 0.0, design.cmap.H2 + self.margin_y)

    def observation(self, design: CloakDesign) -> tuple[float, float, float, float]:
        x0, x1, _, y1 = self.box(design)
        return (x0, x1, design.cmap.H2 + self.obs_gap, y1)

    def beam(self, incidence: float | None = None) -> GaussianBeam:
        return GaussianBeam(self.incidence if incidence is None else incidence, self.waist)


def ground_scene(design: CloakDesign, layout: SceneLayout, name: str = "ground", **kw) -> Scene:
    beam = layout.beam()
    return Scene(name=name, box=layout.box(design), incident=beam, background=WithImage(beam),
                 ground=True, observation=layout.observation(design), **kw)


def object_scene(design: CloakDesign, layout: SceneLayout) -> Scene:
    """The bare triangular object on the ground."""
    return ground_scene(design, layout, "object",
                        obstacles=(Polygon(tuple(map(tuple, design.cmap.object_polygon()))),))


def _volume_media(design: CloakDesign) -> tuple[Medium, ...]:
    """Cloak halves with the plates' volume correction (along-plate density
    ``d / (d - t)``, bulk modulus ``kappa``), for crack models of plates with
    thickness (the inertance across is carried by the cracks)."""
    pm, tilt = design.plates, design.spec.tilt
    out = []
    for side in (+1, -1):
        ang = -side * tilt
        r = (1.0 / pm.rho_par - 1.0) * np.outer([np.cos(ang), np.sin(ang)],
                                                [np.cos(ang), np.sin(ang)]) + np.eye(2)
        out.append(Medium(Polygon(tuple(map(tuple, design.cmap.half_polygon(side)))),
                          tuple(map(tuple, r)), 1.0 / pm.kappa, name=f"plate_volume_{side:+d}"))
    return tuple(out)


def _split_at_holes(line: Array, holes: Array, width: float) -> list[Array]:
    """Pieces of a straight polyline with gaps of ``width`` centred at ``holes``."""
    p0, p1 = line[0], line[-1]
    L = np.linalg.norm(p1 - p0)
    e = (p1 - p0) / L
    s = np.sort((holes - p0) @ e)
    cuts = np.concatenate([[0.0], np.ravel(np.column_stack([s - width / 2, s + width / 2])),
                           [L]])
    pieces = cuts.reshape(-1, 2)
    return [np.array([p0 + a * e, p0 + b * e]) for a, b in pieces if b - a > 1e-6]


def _panel_dynamics(spec: CloakSpec, porosity: float, crack_offset: float
                    ) -> PlateDynamics | None:
    """The plates' motion of ``spec`` (None when rigid): its material, thickness, Miura panel
    ``a x b`` as the simply supported panel of the flexural model."""
    return plate_dynamics(spec.plate_material, spec.plate_motion, spec.t, spec.a, spec.b,
                          porosity, crack_offset)


def cloak_scene(design: CloakDesign, layout: SceneLayout, model: str = "impedance",
                theta: float = 0.0, plate_volume: bool | None = None,
                slit_width: float | None = None, ell: float | None = None) -> Scene:
    """The object covered by the cloak of ``model`` (see :data:`PLATE_MODELS`).

    ``plate_volume`` (default: True for the impedance models at theta = 0) adds
    the plates' volume correction as a medium over the cloak triangles.
    ``slit_width`` sets the openings of ``"literal_slit"`` (default:
    ``hole_diameter``: for ``opening = "slit"`` the design's own slits, for
    ``"hole"`` the naive 2-D reading of a hole).  ``ell`` [m] overrides the
    crack inertance of the impedance models.  ``"impedance_slit"`` (a hole
    design's holes read as slits) raises ValueError for a slit design, whose
    ``"impedance"`` model already carries the slit inertance.

    ``spec.plate_motion`` other than ``"rigid"`` gives every plate of the impedance
    models :class:`~acoustics.plates.PlateDynamics` (``spec.plate_material``,
    thickness ``t``, panels ``a x b``, the openings' porosity, crack offset ``t``
    with ``plate_volume``), and every solid piece of ``"literal_slit"`` the same
    panel with porosity 0 (its openings are meshed, so the pieces move beside
    them); the ``"rigid"`` model (no holes) stays rigid.
    """
    if model not in PLATE_MODELS:
        raise ValueError(f"model = {model!r} is not one of {', '.join(PLATE_MODELS)}")
    if model == "impedance_slit" and design.spec.opening == "slit":
        raise ValueError("model = 'impedance_slit' reads a hole design's holes as slits; this "
                         "design has opening = 'slit', whose 'impedance' model already uses "
                         "the slit inertance")
    obj = (Polygon(tuple(map(tuple, design.cmap.object_polygon()))),)
    cm, pm, spec = design.cmap, design.plates, design.spec
    name = f"cloak_{model}"
    if model in ("ideal", "homogenised"):
        if theta != 0.0:
            raise ValueError(f"model = {model!r} describes the deployed cloak only (theta = 0)")
        media = []
        for side in (+1, -1):
            poly = Polygon(tuple(map(tuple, cm.half_polygon(side))))
            if model == "ideal":
                media.append(Medium(poly, tuple(map(tuple, cm.rho_inv(side))), cm.kappa_inv,
                                    name=f"ideal_{side:+d}"))
            else:
                media.append(Medium(poly, tuple(map(tuple, pm.rho_inv(-side * spec.tilt))),
                                    1.0 / pm.kappa, name=f"plates_{side:+d}"))
        return ground_scene(design, layout, name, obstacles=obj, media=tuple(media))
    ell_override = ell
    lines, holes, _ = plate_polylines(design, theta)
    if plate_volume is None:
        plate_volume = model in ("impedance", "impedance_slit") and theta == 0.0
    if model == "impedance":
        ell = pm.crack_ell if plate_volume else pm.ell
    elif model == "impedance_slit":
        ell = slit_inertance(spec.t, spec.hole_diameter, spec.hole_pitch)
        ell = ell - spec.t if plate_volume else ell
    elif model == "literal_slit":
        width = spec.hole_diameter if slit_width is None else slit_width
        pieces = []
        flat, flat_holes, maps, _ = _placed_pieces(design, theta)  # split before the chevron fold
        for ln in flat:
            e = ln[-1] - ln[0]
            off = (ln - ln[0]) @ np.array([-e[1], e[0]]) / np.linalg.norm(e)
            if np.abs(off).max() > 1e-9:
                raise ValueError("literal_slit needs straight plates (the deployed state)")
        split = [[m(p) for p in _split_at_holes(ln, hc, width)]
                 for ln, hc, m in zip(flat, flat_holes, maps, strict=True)]
        for c in range(len(split[0][0])):  # the copies (mirrored: right half, then left)
            for j, ps in enumerate(split):
                k = c * len(split) + j
                pieces += [Plate(tuple(map(tuple, p[c])), None, name=f"plate{k}.{i}",
                                 dynamics=_panel_dynamics(spec, 0.0, 0.0))
                           for i, p in enumerate(ps)]
        return ground_scene(design, layout, name, obstacles=obj, plates=tuple(pieces))
    else:  # rigid
        ell = None
    if ell_override is not None:
        ell = ell_override
    dyn = None
    if model != "rigid":  # the holes' porosity: the panel covers the rest
        phi = spec.hole_diameter / spec.hole_pitch if model == "impedance_slit" else spec.porosity
        dyn = _panel_dynamics(spec, phi, spec.t if plate_volume else 0.0)
    plates = tuple(Plate(tuple(map(tuple, ln)), ell, name=f"plate{k}", dynamics=dyn)
                   for k, ln in enumerate(lines))
    media = _volume_media(design) if plate_volume else ()
    return ground_scene(design, layout, name, obstacles=obj, plates=plates, media=media)
