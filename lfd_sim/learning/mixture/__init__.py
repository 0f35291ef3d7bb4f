"""The mixture (paper §3.2-3.3, eq. 3-10 and 20): GMM by K-means + EM on standardised
columns, BIC, GMR's conditional mean and covariance, and the scikit-learn estimator.

The public names are exported by :mod:`lfd_sim.learning`.
"""
