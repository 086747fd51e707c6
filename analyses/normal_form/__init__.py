"""Normal forms of E x' = L x + F2(x, x) + F3(x, x, x) on the descriptor pencil (Eq. 40-46, 81-82).

* :func:`double_hopf_normal_form`: Eq. (44a-b), non-resonant or 1:2 resonant,
  scaled by Eq. (42-43), with the parameterization K, reduced field N and the
  invariance residual of Eq. (41).
* :func:`hopf_normal_form`: zeta' = lam zeta + l zeta |zeta|^2.
* :func:`cubic_parameterization`: the bordered homological solver (Eq. 82)
  for any critical basis and resonance set.
* :func:`polar_quotient`: (r_L', r_H', psi') of Eq. (46).
* :func:`as_multilinear`: callables, forms or tensors -> symmetric
  multilinear maps on complex vectors.

Conventions (coordinates, coefficient scaling, gauges, invariants):
docs/normal-form.md.
"""
from analyses.normal_form.gauge import hopf_pair
from analyses.normal_form.homological import CubicParameterization, cubic_parameterization
from analyses.normal_form.hopf import (DOUBLE_HOPF_TERMS, DoubleHopfNormalForm, HopfNormalForm,
                                       double_hopf_normal_form, hopf_normal_form)
from analyses.normal_form.multilinear import SymmetricMultilinear, as_multilinear
from analyses.normal_form.quotient import polar_quotient

__all__ = ["DOUBLE_HOPF_TERMS", "CubicParameterization", "DoubleHopfNormalForm", "HopfNormalForm",
           "SymmetricMultilinear", "as_multilinear", "cubic_parameterization",
           "double_hopf_normal_form", "hopf_normal_form", "hopf_pair", "polar_quotient"]
