"""The exam room: what an evaluation episode asks and when it is accomplished.

Below the environment and above the scenes: ``references`` (the held-out OC solution
of every evaluation task), ``success`` (the rules that end an episode), ``start`` (the
seeded perturbation of the start pose), ``pushes`` (seeded external pushes). The
benchmark, which scores episodes (ROM, tables), sits above the environment; nothing
here imports it.
"""
