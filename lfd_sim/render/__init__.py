"""Frames of the simulation: the offscreen OpenGL platform, chosen before MuJoCo loads
(:mod:`~lfd_sim.render.gl`), and a cell rendered at recorded states with the learning
drawn in (:mod:`~lfd_sim.render.frames`).

Imports :mod:`lfd_sim.sim`, MuJoCo and Pillow; never rerun or the benchmark. The video
files and the gallery are :mod:`lfd_sim.viz.video`.
"""
