"""Bar-and-hinge mechanics of spaced Miura stacks (Tu & Filipov, Sec. "Modeling of the
elastic-folding mechanics", "Elastic folding paths", "Directional stiffness").

Modules: ``elements`` (bar and dihedral-hinge kinematics with analytic
derivatives), ``materials`` (Eqs. FBStiffness, BarArea), ``model`` (Eq. StrainEnergy
and sparse assembly), ``mesh`` (a Stack or a single sheet as bars and hinges, support
sets), ``linalg`` (factorisations of the tangent), ``solvers`` (linear, Newton, MGDCM),
``folding`` (elastic folding paths, the folding_paths study), ``stiffness``
(locked-state linear stiffness, the stiffness study), ``pipelines``, ``figures``,
``claims``.
"""

from .linalg import Factorization, SingularStiffnessError, factorize, factorize_data
from .materials import MYLAR, PAPERBOARD, Material
from .mesh import StackMesh, mesh_sheet, mesh_stack
from .model import BarHingeModel
from .solvers import ConvergenceError, PathResult, mgdcm, newton, solve_linear
from .stiffness import LockedStiffness, eta_sweep, isotropic_point, locked_stiffness

__all__ = ["Material", "PAPERBOARD", "MYLAR", "BarHingeModel", "StackMesh", "mesh_stack",
           "mesh_sheet", "mgdcm", "newton", "solve_linear", "PathResult", "ConvergenceError",
           "SingularStiffnessError", "Factorization", "factorize", "factorize_data",
           "locked_stiffness", "LockedStiffness", "eta_sweep", "isotropic_point"]
