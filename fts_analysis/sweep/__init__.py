"""sweep/: feasibility maps. Grid axes (grid.py), the table's columns (columns.py), the rows of a
chunk of points (points.py), the sweep streamed chunk by chunk in this process, in worker
processes or on a Dask cluster (stream.py), what a streamed sweep keeps (summary.py), the
rows as CSV and JSON text (row_text.py, output.py) and the held table (evaluate.py).

May import: analysis, simulation and everything below them.
"""
