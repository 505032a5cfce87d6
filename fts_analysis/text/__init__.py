"""text/: the plain-text summaries the command line prints for people (summaries.py).

May import: sweep and everything below it; not plotting/ (its sibling).
"""
