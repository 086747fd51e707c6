"""Local nonlinear dynamics of the wing at the 1:2 double-Hopf point (paper Sec. V B-C, VI A, App. D, F).

* ``model``           the 26-state model E x' = L x + F2 + F3 (Eq. 40) at a point
* ``normal_form``     its 1:2 normal form, rho_work, Table 5 and the gauge invariants (Eq. 41-44)
* ``reconstruction``  normal form vs 26-state integration (Eq. 47-49, Table 6), quotient (Eq. 46)
"""
from zfold_mbs.nonlinear.model import OBSERVATIONS, NonlinearModel, WingPoint, nonlinear_model, wing_point_model
from zfold_mbs.nonlinear.normal_form import PAPER_TABLE5, WingNormalForm, invariants, wing_normal_form

__all__ = ["OBSERVATIONS", "PAPER_TABLE5", "NonlinearModel", "WingNormalForm", "WingPoint", "invariants",
           "nonlinear_model", "wing_normal_form", "wing_point_model"]
