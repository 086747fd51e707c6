"""The aeroelastic coupling: one attachment map moves the surface and returns the loads (paper Sec. II B-C, Eq. 12-21).

``geometry``       undeformed lifting surfaces of a card (Eq. 1, 12)
``card_wing``      the card's components as surfaces on its own MainSystem: one user of ``zfold_mbs.plugin``
``primitives``     card -> coupled descriptor primitives at one configuration (Eq. 19-21, 26, 35)

The station maps and the force element are the plugin's (``zfold_mbs.plugin.stations``,
``zfold_mbs.plugin.force_element``).
"""
