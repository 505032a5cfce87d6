"""report/: HTML stability reports. The pieces of a section as plain data (panels.py), a case's
section computed in parts side by side (parts.py), the paper reproduction (paper.py), the
first screen (summary.py), provenance (provenance.py), and rendering with the Jinja2 template
(sections.py).

May import: plotting, text, sweep and everything below them.
"""
