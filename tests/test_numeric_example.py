"""The usage example that opens ``help(betaverify.numeric)`` runs as printed."""

import doctest

import betaverify.numeric


def test_the_numeric_package_example_runs_as_printed():
    failed, attempted = doctest.testmod(betaverify.numeric, verbose=False, report=True)
    assert attempted >= 7 and failed == 0
