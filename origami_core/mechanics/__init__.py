"""Bar-and-hinge mechanics of spaced Miura stacks (Tu & Filipov, Sec. "Modeling of the
elastic-folding mechanics", "Elastic folding paths", "Directional stiffness").

Modules: ``elements`` (bar and dihedral-hinge kinematics with analytic
derivatives), ``materials`` (Eqs. FBStiffness, BarArea), ``model`` (energy and
sparse assembly), ``mesh`` (a Stack or a single sheet as bars and hinges),
``solvers`` (linear, Newton, MGDCM), ``folding`` (elastic folding paths),
``stiffness`` (locked-state linear stiffness), ``pipelines``, ``claims``.
"""

from .materials import MYLAR, PAPERBOARD, Material
from .mesh import StackMesh, mesh_sheet, mesh_stack
from .model import BarHingeModel
from .solvers import ConvergenceError, SingularStiffnessError, mgdcm, newton
from .stiffness import LockedStiffness, eta_sweep, isotropic_point, locked_stiffness

__all__ = ["Material", "PAPERBOARD", "MYLAR", "BarHingeModel", "StackMesh", "mesh_stack",
           "mesh_sheet", "mgdcm", "newton", "ConvergenceError", "SingularStiffnessError",
           "locked_stiffness", "LockedStiffness", "eta_sweep", "isotropic_point"]
