"""Which checks fail on the mutants of ``reports/mutation.md``? Runs those mutants
(``sample_per_entry(generate_mutants(papers), 6)``, seed 1983) and lists every claim whose check
raised or returned an invalid outcome on one of them: among others a refutation or erratum
whose witness shows the same value on both sides (``Outcome`` rejects it; see
``betaverify.claims.model.coinciding_sides``). The mutation report counts such a mutant as
killed ("check failed"); this lists the failures themselves.

    python experiments/audit_check_failures.py [--per-entry 6] [--jobs 2]

Prints each failure (claim, mutant, error) and a count; exits 1 if any.
"""

from __future__ import annotations

import argparse
import multiprocessing
import shutil
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from betaverify.claims import Context, collect  # noqa: E402
from betaverify.claims.engine import run_one  # noqa: E402
from betaverify.claims.mutate import claims_using, generate_mutants, mutant_applied, sample_per_entry  # noqa: E402
from betaverify.claims.transcription import TranscriptionError  # noqa: E402


def check_failures(mutants, root: Path = ROOT) -> list[tuple[str, str, str]]:
    """``(claim, mutant, error)`` for every check that failed on one of ``mutants``."""
    claims = collect(root)
    papers = root / "papers"
    out = []
    with tempfile.TemporaryDirectory(prefix="betaverify-audit-") as tmp:
        work = Path(tmp) / "papers"
        shutil.copytree(papers, work)
        for mutant in mutants:
            with mutant_applied(mutant, papers, work):
                context = Context(work)
                try:
                    context.paper(mutant.paper)
                except TranscriptionError:  # an invalid mutant: the loader rejects it
                    continue
                for claim in claims_using(mutant, claims):
                    result = run_one(claim, context)
                    if result.outcome is None:
                        out.append((claim.id, mutant.label, result.error))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-entry", type=int, default=6)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    if args.per_entry < 1 or args.jobs < 1:
        parser.error("--per-entry and --jobs must be at least 1")
    mutants = sample_per_entry(generate_mutants(ROOT / "papers"), args.per_entry)
    chunks = [mutants[k::args.jobs * 4] for k in range(args.jobs * 4)]
    with ProcessPoolExecutor(max_workers=args.jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        found = [row for rows in pool.map(check_failures, chunks) for row in rows]
    for claim, mutant, error in sorted(found):
        print(f"{claim}: {mutant}: {error if len(error) <= 300 else error[:300] + ' ...'}")
    print(f"{len(mutants)} mutants, {len(found)} failed checks")
    return 1 if found else 0


if __name__ == "__main__":
    raise SystemExit(main())
