"""Double-Hopf localization on the Z-fold wing (paper Sec. V A, V C, Eq. 35-39, 45, Appendix E).

Modules (one concept each):

* ``pairs``       the L and H eigenpairs of a pencil; Eq. (38) conditions; nondegeneracy
* ``direct``      the direct coupled descriptor as a function of (eps_A, phi, V*)
* ``seeds``       switches of the controlling branch on one slice: starts of the curves
* ``resonant``    the 1:2 resonant point (Eq. 39, Table 4) by Newton (Eq. 80)
* ``local_chart`` the common-coordinate local chart of the wing (Eq. 35-37, Appendix E)
* ``curves``      the simultaneous-neutrality curves (Eq. 38, Fig. 13)
* ``unfolding``   the reachable unfolding (Eq. 45, Fig. 15)
* ``study``       the whole double-Hopf study and its JSON document
* ``figures``     Figs. 13 and 15
"""
from zfold_mbs.bifurcation.pairs import DoubleHopfError
from zfold_mbs.bifurcation.resonant import ResonantPoint, resonant_point

__all__ = ["DoubleHopfError", "ResonantPoint", "resonant_point"]
