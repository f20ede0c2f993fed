"""Design tools on a linear model given as data: augmentation (eq. 6.8), discretisation, LQR,
Kalman filter with the Gauss–Markov shaping filter (Table 6.3), feedforward, the pipeline."""
