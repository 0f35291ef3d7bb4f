"""The path (paper §4.4 and §5): the B-spline cut-in from a new start point, path metrics
(length, curvature, jerk, variance tables) and the obstacle geometry of clearances.

The public names are exported by :mod:`lfd_sim.learning`.
"""
