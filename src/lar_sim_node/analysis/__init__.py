"""Analysis of the plant about its static equilibrium: linearisation (eqs. 3.30–3.33, 6.2)
and RK4 stability. May import ``model``, ``kernels``, ``statics``, ``plant``."""
