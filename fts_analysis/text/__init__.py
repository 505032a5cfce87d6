"""text/: the plain-text summaries the command line prints for people (summaries.py; sweep.py:
a sweep's, which loads no analysis; tune.py: the tune's before/after tables; layout.py: lines
fitted to the terminal, durations).

May import: sweep, tuning and everything below them; not plotting/ (its sibling).
"""
