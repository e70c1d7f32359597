"""Which checks fail on the mutants of ``reports/mutation.md``? Runs those mutants
(``sample_per_entry(generate_mutants(papers), 6)``, seed 1983) as ``betaverify mutate`` does and
lists every one on which a check raised or returned an invalid outcome: among others a
refutation or erratum whose witness shows the same value on both sides (``Outcome`` rejects
it; see ``betaverify.claims.model.coinciding_sides``). The mutation report counts such a mutant
as killed ("check failed") without showing it; this lists them.

    python experiments/audit_check_failures.py [--per-entry 6] [--jobs 2]

Prints each such mutant with what the run found and a count; exits 1 if any.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from betaverify.claims.mutate import CHECK_FAILED, generate_mutants, run_mutants_parallel, sample_per_entry  # noqa: E402


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-entry", type=int, default=6)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    if args.per_entry < 1 or args.jobs < 1:
        parser.error("--per-entry and --jobs must be at least 1")
    mutants = sample_per_entry(generate_mutants(ROOT / "papers"), args.per_entry)
    results = run_mutants_parallel(mutants, ROOT, ROOT / "papers", args.jobs)
    failed = [r for r in results if f"{CHECK_FAILED} (" in r.detail]
    for r in failed:
        print(f"{r.mutant.label}: {r.detail if len(r.detail) <= 300 else r.detail[:300] + ' ...'}")
    print(f"{len(mutants)} mutants, {len(failed)} with a failed check")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
