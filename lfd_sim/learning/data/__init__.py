"""The demonstrations (paper §3.1, §5.3 (1)): the resampled set (n x T x 3), demo files,
the synthetic trembling hand, and the Gaussian noise strategy that scatters them.

The public names are exported by :mod:`lfd_sim.learning`.
"""
