"""Flutter of one configuration: tracked branches, neutral speeds, shares (paper Sec. III-IV, Eq. 22, 30-34, 37).

``study``  card -> descriptor sweep in speed, neutral crossings, L/H naming, shares, sensitivities
``plots``  V-g, V-f (Eq. 32) and root-locus (Eq. 30) figures of a study
``export`` the coupled state space (A, B, C, D) in standard form at one speed, named signals, .mat/.npz
"""
