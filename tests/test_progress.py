"""betaverify.progress: a tqdm bar on a terminal, cleared at the end; a plain line each tenth of
the way elsewhere; and the commands that show it (check, report)."""

import io
import subprocess
import sys

from betaverify.progress import PLAIN_LINES, progress

from .conftest import ROOT


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_off_a_terminal_a_stage_prints_a_line_each_tenth_of_the_way():
    stream = io.StringIO()
    with progress("claims", 194, stream) as shown:
        for k in range(194):
            shown.step(f"claim {k}")
    lines = stream.getvalue().splitlines()
    assert len(lines) == PLAIN_LINES
    assert lines[0].startswith("betaverify: claims 20/194 (") and lines[-1].startswith("betaverify: claims 194/194 (")
    few = io.StringIO()
    with progress("figures", 3, few) as shown:
        for k in range(3):
            shown.step()
    assert [line.split(" (")[0] for line in few.getvalue().splitlines()] == [
        "betaverify: figures 1/3", "betaverify: figures 2/3", "betaverify: figures 3/3"]


def test_on_a_terminal_a_stage_draws_a_tqdm_bar_and_clears_it():
    stream = _Terminal()
    with progress("figures", 4, stream) as shown:
        for k in range(4):
            shown.step(f"figure {k}")
    text = stream.getvalue()
    assert "figures:" in text and "0/4" in text and "betaverify:" not in text  # the bar, not the plain lines
    assert text.endswith("\r"), repr(text[-40:])  # leave=False: the line is blanked at the end
    assert text.rsplit("\r", 2)[-2].strip() == ""


def test_check_off_a_terminal_reports_its_progress_on_stderr():
    done = subprocess.run([sys.executable, "-m", "betaverify", "check", "--only", "BD85:beta2*"], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    lines = done.stderr.splitlines()
    assert lines and all(line.startswith("betaverify: claims ") for line in lines), done.stderr
    total = lines[-1].split()[2].split("/")[1]
    assert lines[-1].split()[2] == f"{total}/{total}" and f"{total} claims checked" in done.stdout
