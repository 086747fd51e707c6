"""Z-fold parameter studies built on one-configuration flutter analyses.

``flutter_map``   tracked L/H neutral speeds over (eps_A, phi) (paper Sec. IV A, Eq. 30-31)
``calibration``   the calibrated baseline card: targets, objective, search (paper Sec. III-IV)
"""
