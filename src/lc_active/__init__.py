"""lc_active: active perception with programmable light curtains (Ancha et al., ECCV 2020)."""

__version__ = "0.1.0"
