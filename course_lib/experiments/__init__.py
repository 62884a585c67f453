"""The thesis's chapter-6 experiments as batched functions (``mountain_car``).

Work in progress for the chapter on the thesis's experiments: the command-line runner
for paper scale and the ``results/`` cache do not exist yet.
"""
