"""Parameters of every cloak pipeline: the cloak's design plus its scene and solver.

:class:`CloakParams` extends the design fields of :class:`acoustics.cloak.CloakSpec`
(declared once, there) with the beam, the box, the observation region and the
mesh; each cloak pipeline's ``Params`` extends it with what only it needs.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from origami_core.cases import param

from .cloak import CloakSpec, SceneLayout, derive_design
from .solve import SolverOptions

__all__ = ["CloakParams"]

_D = np.deg2rad


@dataclass(frozen=True)
class CloakParams(CloakSpec):
    """The cloak design (:class:`CloakSpec` fields) and its scene and solver settings."""

    frequency: float = param(300.0, "frequency", unit="Hz", lo=0, hi=1e6, lo_open=True)
    incidence: float = param(_D(45.0), "beam incidence from the vertical", angle=True, lo=-80,
                             hi=80)
    waist: float = param(1.5, "Gaussian beam waist radius", unit="m", lo=0, hi=100.0, lo_open=True)
    margin_x: float = param(1.9, "physical box beyond the cloak base, each side", unit="m",
                            lo=0, hi=100.0, lo_open=True)
    margin_y: float = param(1.9, "physical box above the cloak top", unit="m", lo=0, hi=100.0,
                            lo_open=True)
    obs_gap: float = param(0.2, "observation region starts this far above the cloak top",
                           unit="m", lo=0, hi=100.0)
    ppw: float = param(10.0, "mesh points per wavelength in air (lambda / h)", lo=4, hi=1000.0)
    h_plate: float = param(0.025, "element size along the plates", unit="m", lo=0, hi=100.0,
                           lo_open=True)
    pml_wavelengths: float = param(0.5, "PML thickness in wavelengths", lo=0, hi=100.0,
                                   lo_open=True)
    obs_step: float = param(0.05, "spacing of the observation points", unit="m", lo=0, hi=100.0,
                            lo_open=True)

    def spec(self, **kw) -> CloakSpec:
        """The design alone (``kw`` override fields)."""
        names = {f.name for f in fields(CloakSpec)}
        d = {k: getattr(self, k) for k in names}
        d.update(kw)
        return CloakSpec(**d)

    def member_spec(self, member_scale: float = 1.0, **kw) -> tuple[CloakSpec, float]:
        """The spec with the triangle member ``c = member_scale * c_matched`` and
        ``c_matched``, the anisotropy-matched member of the same plates (``kw``
        override the parameters as in :meth:`spec`)."""
        c0 = derive_design(self.spec(**kw, member_c=0.0), build_stack=False).info["c"]
        return self.spec(**kw, member_c=member_scale * c0), c0

    def layout(self) -> SceneLayout:
        """Box margins, observation gap, beam incidence and waist of the scene."""
        return SceneLayout(self.margin_x, self.margin_y, self.obs_gap, self.incidence,
                           self.waist)

    def options(self, quick: bool, **kw) -> SolverOptions:
        """Mesh and PML settings (``quick``: at most 8 points per wavelength)."""
        ppw = min(self.ppw, 8.0) if quick else self.ppw
        return SolverOptions(**{**dict(ppw=ppw, h_plate=self.h_plate,
                                       pml_wavelengths=self.pml_wavelengths), **kw})
