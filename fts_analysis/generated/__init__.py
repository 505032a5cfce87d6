"""generated/: code written by symbolic/'s generators and never edited by hand: the 3-link arm's
closed-form kinematics and dynamics (planar3_terms.py, ``python -m
fts_analysis.symbolic.planar_codegen``) and the Section III results as constants
(section3_forms.py, ``python -m fts_analysis.symbolic.section3_codegen``). A test fails when
either is stale.

May import: the standard library and NumPy; nothing of this package.
"""
