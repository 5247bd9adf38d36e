"""Settings of the whole-body balance controller: task gains, contact conditions, actuator limits.

One frozen, validated description (style §3); the defaults and their reasons are in
docs/octopod-balance.md and docs/decisions/octopod-control-*.md.

# code        meaning                                                        unit          default
# kp_x, kd_x  module-1 CG position task: a_d = a + kp_x e_x + kd_x e_v        1/s², 1/s     1000, 60
# kp_r, kd_r  module orientation tasks: α_d = α + kp_r e_R + kd_r e_Ω         1/s², 1/s     1000, 60
# kp_sw, kd_sw  swing-foot task (world path): a_d = a + kp_sw e_p + kd_sw e_v  1/s², 1/s     1000, 60
# mu          friction coefficient the controller assumes (the suite's)         —             1.0
# margin      the QP's cone is μ_ctrl = margin · μ                             —             0.8
# f_min       least normal force of a stance foot                              N             2
#             (gains: ω_n = √kp = 31.6 rad/s = 5 Hz, ζ = kd / (2 √kp) = 0.95, at a 100 Hz tick)
# tau_max     |τ| limit of the 24 drives (None: none)                          N m           None
# orient_length  L of the weight L² on angular accelerations in the relaxation  m             0.3
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from closed_chain_sim.core.errors import ParameterError

from ..dynamics.contact_model import DEFAULT_MU, ContactModel

__all__ = ['BalanceConfig']


def _number(value: object, name: str, *, lower: float = 0.0, strict: bool = False) -> float:
    ok = not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
    if not ok or (value <= lower if strict else value < lower):  # type: ignore[operator]
        bound = f"{'>' if strict else '>='} {lower:g}"
        msg = f'balance controller {name} = {value!r}: expected a finite number {bound}'
        raise ParameterError(msg)
    return float(value)  # type: ignore[arg-type]


@dataclass(frozen=True, slots=True, kw_only=True)
class BalanceConfig:
    """The whole-body balance controller's description (module docstring's table).

    Attributes:
        kp_x, kd_x: gains of module 1's CG task [1/s², 1/s].
        kp_r, kd_r: gains of both modules' orientation tasks [1/s², 1/s].
        kp_sw, kd_sw: gains of the swing feet's world-path task [1/s², 1/s].
        mu: friction coefficient the controller assumes for the ground (what it believes, not
            what the plant has).
        margin: the cones of the QP use μ_ctrl = margin · μ (< 1: room for the plant's soft
            contacts and the model's errors).
        faces: faces of the inscribed friction pyramid (4: MuJoCo's pyramidal cone, inside its
            elliptic one).
        f_min: least normal force of a stance foot [N] (> 0 keeps every stance foot loaded).
        tau_max: |τ| limit of every drive [N m], or None.
        orient_length: L in the relaxation's weight diag(1, 1, 1, L², …) on (a₁, α₁, α₂) [m].

    Raises:
        ParameterError: a value outside its bound (named).
    """

    kp_x: float = 1000.0
    kd_x: float = 60.0
    kp_r: float = 1000.0
    kd_r: float = 60.0
    kp_sw: float = 1000.0
    kd_sw: float = 60.0
    mu: float = DEFAULT_MU
    margin: float = 0.8
    faces: int = 4
    f_min: float = 2.0
    tau_max: float | None = None
    orient_length: float = 0.3

    def __post_init__(self) -> None:
        for name in ('kp_x', 'kd_x', 'kp_r', 'kd_r', 'kp_sw', 'kd_sw', 'f_min'):
            object.__setattr__(self, name, _number(getattr(self, name), name))
        object.__setattr__(self, 'mu', _number(self.mu, 'mu', strict=True))
        margin = _number(self.margin, 'margin', strict=True)
        if margin > 1.0:
            msg = f'balance controller margin = {margin!r}: expected 0 < margin <= 1 (mu_ctrl = margin * mu)'
            raise ParameterError(msg)
        object.__setattr__(self, 'margin', margin)
        object.__setattr__(self, 'orient_length', _number(self.orient_length, 'orient_length', strict=True))
        if self.tau_max is not None:
            object.__setattr__(self, 'tau_max', _number(self.tau_max, 'tau_max', strict=True))
        self.contact_model()  # validates faces

    def contact_model(self) -> ContactModel:
        """The QP's contact conditions: μ_ctrl = margin · μ, f_min, the pyramid's faces."""
        return ContactModel(mu=self.margin * self.mu, f_min=self.f_min, faces=self.faces)
