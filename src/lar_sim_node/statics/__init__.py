"""Static equilibrium (section 3.7), the initial condition of every run: the tethered
structure held at the commanded point (``equilibrium``), the leash at rest (``leash``),
the aerostat's trim on it (``aerostat``) and the elastic-catenary first guess
(``catenary``). Below the plant, which starts from it; imports ``model`` and ``kernels``
(the residual check), never ``plant`` or ``analysis``."""
