"""Design tools on a linear model given as data, one module per algorithm family (like
python-control's ``statefbk.py``/``stochsys.py``/``dtime.py``):

* :mod:`~lar_controller.design.augment` — winch augmentation (eqs. 6.3–6.8);
* :mod:`~lar_controller.design.discretize` — ZOH model and noise covariance (eq. 6.15);
* :mod:`~lar_controller.design.lqr` — LQR with output weighting (eq. 6.9);
* :mod:`~lar_controller.design.kalman` — Kalman filter with shaping filter (eqs. 6.10–6.23);
* :mod:`~lar_controller.design.feedforward` — Friedland's gain (eq. 6.33);
* :mod:`~lar_controller.design.gauss_markov` — the shaping filter models (Table 6.3);
* :mod:`~lar_controller.design.closed_loop` — discrete closed loops and their statistics;
* :mod:`~lar_controller.design.pipeline` — :func:`design_gains`, the composition.

Nothing is imported here: SciPy and python-control load only when a module is used.
"""
