"""The thesis's chapter-6 experiments as batched functions (``mountain_car``), and their runner.

``python -m course_lib.experiments <figure> --scale paper`` runs one at the published
scale and records it under ``results/`` (see :mod:`course_lib.experiments.__main__`).
``fig6_8`` (Q-learning) and ``fig6_9`` (NPGA) on mountain car are wired up so far.
"""
