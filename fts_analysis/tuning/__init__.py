"""tuning/: the search behind ``fts-analyze tune``. The free parameters and the unit box
(space.py), what a design scores (objective.py), one design through ``analyze`` (points.py),
differential evolution then Nelder-Mead over the executor (search.py), the result and the
tuned case (result.py). Beside sweep/: both evaluate the whole verdict at many points, and
neither imports the other.

May import: analysis, simulation and everything below them.
"""
