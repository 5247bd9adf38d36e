"""Octopod inverse dynamics (Silva Rico 2009, chapter III and Appendix D).

newton_euler (the 309 × 342 Newton–Euler system A x = b, stored as blocks) → reduction (each
chain's wrenches affine in u_i = (F_57, F_07), what is left of A x = b) → min_norm (its
minimum-norm solution x = Aᵀ(AAᵀ)⁻¹b, eq. 3.68, on that reduction) → walk_dynamics (the same over
every sample of a plan); contact_qp (the same equations with feet that can only push, inside a
friction cone: a QP on the same reduction beside the thesis' minimum norm,
docs/decisions/octopod-dynamics-contact-qp.md); required_mu (the least friction coefficient a
sample needs, by bisection of the contact QP's feasibility); walk_contact (both over a whole plan).
The input is the body kinematics of :mod:`octopod_ros.core.kinematics.body`.
"""

from .contact_model import DEFAULT_F_MIN, DEFAULT_MU, ContactModel
from .contact_qp import FORCE_DISTRIBUTIONS, ContactSolution, solve_contact_qp, solve_force_distribution
from .min_norm import DynamicsSolution, body_residual, residual_norm, solve_min_norm, solve_min_norm_many
from .newton_euler import (
    SLOTS,
    DenseSystem,
    NEBlocks,
    NEKinematics,
    NERhs,
    assemble,
    assemble_blocks,
    assemble_rhs,
    free_mask,
    to_dense,
    unknown_index,
)
from .reduction import ChainReduction, chain_reduction
from .required_mu import CONES, RequiredMu, required_mu
from .walk_contact import WalkContact, WalkFriction, walk_force_distribution, walk_required_mu
from .walk_dynamics import (
    StaticAndDynamic,
    WalkDynamics,
    walk_dynamics,
    walk_dynamics_both,
    walk_joints,
    walk_kinematics,
)

__all__ = [
    'CONES',
    'DEFAULT_F_MIN',
    'DEFAULT_MU',
    'FORCE_DISTRIBUTIONS',
    'SLOTS',
    'ChainReduction',
    'ContactModel',
    'ContactSolution',
    'DenseSystem',
    'DynamicsSolution',
    'NEBlocks',
    'NEKinematics',
    'NERhs',
    'RequiredMu',
    'StaticAndDynamic',
    'WalkContact',
    'WalkDynamics',
    'WalkFriction',
    'assemble',
    'assemble_blocks',
    'assemble_rhs',
    'body_residual',
    'chain_reduction',
    'free_mask',
    'required_mu',
    'residual_norm',
    'solve_contact_qp',
    'solve_force_distribution',
    'solve_min_norm',
    'solve_min_norm_many',
    'to_dense',
    'unknown_index',
    'walk_dynamics',
    'walk_dynamics_both',
    'walk_force_distribution',
    'walk_joints',
    'walk_kinematics',
    'walk_required_mu',
]
