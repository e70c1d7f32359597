"""The README's ``betaverify`` commands run as written, on the data in examples/.

Every line of the README's fenced ``sh`` blocks that starts with ``.venv/bin/betaverify``
is run, in README order, with the working directory a scratch folder holding a copy of
``examples/`` (so the files the commands write land there, not in the repository), and
must exit 0 and write each file it names with ``--out``/``--plot``.

Not run (too slow for a test, or not self-contained), listed in :data:`NOT_RUN`:
``mutate`` (minutes), ``report`` (regenerates reports/ of the whole project, minutes; and
``betaverify report`` is what the set-up block runs anyway), ``check`` (rechecks every
claim) and the lines that use ``/tmp/mutant`` (they need the ``cp``/``sed`` line before them
and are a ``check``). :func:`test_only_the_slow_commands_are_left_out` fails when a README
command is left out for any other reason.

Each ``fit`` is a fresh process that compiles its solver (10-25 s cold); the compiled
programs go to the test run's shared JAX cache (``BETAVERIFY_JAX_CACHE``, set by conftest.py)
when there is one.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from .conftest import ROOT

PREFIX = ".venv/bin/betaverify"

#: Subcommands (or strings in the line) whose README lines are not run, with why.
NOT_RUN = {
    "mutate": "mutation analysis: minutes",
    "report": "regenerates reports/: minutes",
    "check": "rechecks every claim: minutes",
    "/tmp/mutant": "needs the cp/sed line before it (and is a check)",
}

#: Options whose value is a file the command writes.
OUTPUT_OPTIONS = ("--out", "--plot")


def readme_commands() -> list[str]:
    """Every ``.venv/bin/betaverify`` line of the README's ``sh`` blocks, in order."""
    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```sh\n(.*?)\n```", readme, re.S)
    return [line.strip() for block in blocks for line in block.splitlines() if line.strip().startswith(PREFIX)]


def why_not_run(line: str) -> str | None:
    """The reason a README line is not run, or ``None`` when it is run."""
    words = shlex.split(line, comments=True)
    for key, reason in NOT_RUN.items():
        if key in words or (key.startswith("/") and key in line):
            return reason
    return None


def betaverify_command() -> list[str]:
    """How to start ``betaverify``: ``python -m betaverify`` when the package has a
    ``__main__``, else the console script installed next to this Python."""
    if (ROOT / "betaverify" / "__main__.py").exists():
        return [sys.executable, "-m", "betaverify"]
    script = Path(sys.executable).parent / "betaverify"  # not resolved: the venv's bin/
    assert script.exists(), f"no betaverify console script next to {sys.executable}; pip install -e ."
    return [str(script)]


def outputs(words: list[str]) -> list[str]:
    """The files named by ``--out``/``--plot`` (``--out X`` or ``--out=X``)."""
    found = []
    for i, word in enumerate(words):
        for option in OUTPUT_OPTIONS:
            if word == option and i + 1 < len(words):
                found.append(words[i + 1])
            elif word.startswith(option + "="):
                found.append(word.split("=", 1)[1])
    return found


def test_only_the_slow_commands_are_left_out():
    commands = readme_commands()
    assert commands, "no .venv/bin/betaverify lines in the README's sh blocks"
    run = [line for line in commands if why_not_run(line) is None]
    subcommands = {word for line in run for word in shlex.split(line, comments=True)[1:2]}
    # the "Beyond checking" block: the examples must be there
    assert {"fit", "render"} <= subcommands, f"expected fit and render commands, found {sorted(subcommands)}"
    for line in commands:
        if line not in run:
            words = shlex.split(line, comments=True)
            assert set(words) & {"mutate", "report", "check"} or "/tmp/mutant" in line, line


def test_readme_commands_run_as_written(tmp_path):
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    env = dict(os.environ)
    if "BETAVERIFY_JAX_CACHE" in os.environ:  # the test run's shared JAX cache (conftest.py)
        env["BETAVERIFY_JAX_CACHE"] = os.environ["BETAVERIFY_JAX_CACHE"]
    start = betaverify_command()
    ran = []
    for line in readme_commands():
        if why_not_run(line) is not None:
            continue
        words = shlex.split(line, comments=True)
        assert words[0] == PREFIX
        done = subprocess.run(start + words[1:], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, (
            f"README command exited {done.returncode}: {line}\nstdout:\n{done.stdout[-2000:]}\nstderr:\n{done.stderr[-2000:]}"
        )
        for name in outputs(words):
            written = tmp_path / name
            assert written.is_file() and written.stat().st_size > 0, f"{line}: {name} was not written (or is empty)"
        ran.append(words[1])
    assert "fit" in ran and "render" in ran, ran
