"""case/: what a design is. The schema of every key (schema.py), loading a TOML file or a
preset with ``--set`` overrides and validating it once (document.py), the typed sections as
frozen dataclasses (sections.py), resource limits (limits.py), the resolved case as TOML
(toml_text.py), the presets (presets/) and the generated key reference (reference.py).

May import: errors and numerics; nothing above (no model: what needs the robot, such as a
URDF's joints and frames, is checked where the model is built, in models/).
"""
