"""Model building: a target (preset, TOML spec, URDF file) and its options -> one arm model.

Specs are validated data; Lagrange's equations derive the symbolic ``W, V, X`` of eq. (1) from them,
the paper's printed models (eqs. 9, 35, 52) are typed in verbatim, and URDF chains become numeric models.
"""
