"""Z-fold parameter studies built on one-configuration flutter analyses (paper Sec. III-IV).

``flutter_map``          tracked L/H neutral speeds over (eps_A, phi) (Sec. IV A, Eq. 30-31)
``map_figures``          Figs. 8, G1, G2
``branch_figures``       root loci, V-g/V-f, shares and shapes around the switches (Sec. IV B-C, Figs. 9-12)
``calibration``          the calibrated baseline card: targets, objective, search (Sec. III-IV)
``verification``         spatial and reduced-order convergence, Table 3 (Sec. III B-C)
``verification_report``  its figures and table
``engine``               where the points of a study run: in-process or dask.distributed (local or a cluster)
``sweep``                Cartesian sweeps over card keys, one flutter study per point, resumable
"""
