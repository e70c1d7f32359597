"""The README's set-up commands are the ones CI runs."""

import re

from .conftest import ROOT


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```sh\n(.*?)\n```", readme, re.S)
    setup = [b for b in blocks if b.startswith("python3 -m venv")]
    assert len(setup) == 2, "the README has exactly two set-up commands"
    install_and_report, tests = setup
    assert install_and_report.endswith("betaverify report")
    assert "pytest" in tests
    assert tests in (ROOT / ".ci" / "run").read_text()
