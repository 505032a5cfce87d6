"""numerics/executor.py: results in submission order whichever executor computes them."""

import pytest

from fts_analysis.errors import CaseError
from fts_analysis.numerics.executor import ordered_map


@pytest.mark.parametrize("jobs", [1, 2])
def test_results_come_back_in_submission_order(jobs):
    arguments = [(k, 3, 1000) for k in range(9)]
    assert list(ordered_map(pow, arguments, "local", jobs)) == [
        pow(a, b, c) for a, b, c in arguments]


def test_an_unknown_executor_names_the_option():
    with pytest.raises(CaseError, match="--executor 'threads': expected one of local, dask"):
        ordered_map(abs, [(1,)], "threads")
