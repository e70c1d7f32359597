"""Printed ranges, intervals, loop bounds and orders (small integers of the transcriptions):
a wrong one changes the verdict, where the checks once accepted it or raised."""

import pytest

from betaverify.claims import collect

from .conftest import ROOT, mutated_papers, outcome_of

CLAIMS = {c.id: c for c in collect(ROOT)}


@pytest.mark.parametrize("file, entry, old, new, claim_id, expected", [
    # B_(i+2) is zero on Q_i's interval: a range listing it says it is not
    ("bb83.s2_4.toml", "E9", 'given.r_max = "1"', 'given.r_max = "2"', "BB83:E9", "erratum"),
    ("bb83.s2_4.toml", "E9", 'given.interval_start = "-1"', 'given.interval_start = "-2"', "BB83:E9", "erratum"),
    ("bb83.s2_4.toml", "E10", 'given.r_min = "-2"', 'given.r_min = "-3"', "BB83:E10", "erratum"),
    ("bb83.s2_4.toml", "\"E19-E20\"", 'given.s_min = "-2"', 'given.s_min = "-3"', "BB83:E19-E20", "erratum"),
    ("bd85.subdivision.toml", "Subdivide_Bezier_Along_u", 'given.loop_last = "3"', 'given.loop_last = "4"',
     "BD85:Subdivide_Bezier_Along_u", "erratum"),
    ("bd85.subdivision.toml", "Subdivide_Bezier_Along_v", 'given.slice_axis = "1"', 'given.slice_axis = "2"',
     "BD85:Subdivide_Bezier_Along_v", "erratum"),
    # Q_1'''(0) = 0 leaves the curvature generally nonzero (the check once had jets to order 2 only)
    ("bb83.s5_5.toml", '"5.5-phantom-zero-second-derivative"', 'given.order = "2"', 'given.order = "3"',
     "BB83:5.5-phantom-zero-second-derivative", "refuted"),
])
def test_a_wrong_small_integer_changes_the_verdict(tmp_path, file, entry, old, new, claim_id, expected):
    papers = mutated_papers(tmp_path, file, old, new, entry=entry)
    assert outcome_of(CLAIMS[claim_id], papers).verdict.value == expected
