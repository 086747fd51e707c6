"""The aeroelastic coupling: one attachment map moves the surface and returns the loads (paper Sec. II B-C, Eq. 12-21).

``geometry``       undeformed lifting surfaces of a card (Eq. 1, 12)
``attachment``     stations on the structure, N_q1, N_v, P_out (Eq. 12-13, 16-17, App. B)
``primitives``     card -> coupled descriptor primitives at one configuration (Eq. 19-21, 26, 35)
``force_element``  the time-domain UVLM force element registered in Exudyn (Eq. 12-17)
"""
