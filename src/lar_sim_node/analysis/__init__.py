"""Analysis of the plant: static equilibrium (section 3.7), catenary initial guess, linearisation
(eqs. 3.30–3.33, 6.2) and RK4 stability. May import ``model``, ``kernels``, ``plant``."""
