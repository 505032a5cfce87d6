"""text/: the plain-text summaries the command line prints for people (summaries.py; tune.py:
the tune's before/after tables).

May import: sweep, tuning and everything below them; not plotting/ (its sibling).
"""
