"""Do refutations under mutation show a difference? Runs the mutants of
``reports/mutation.md`` (``sample_per_entry(generate_mutants(papers), 6)``, seed 1983) and,
for every claim a mutant makes ``refuted`` or ``erratum``, reads its witness for a printed and
a derived value that coincide: the keys ``printed``/``derived`` or ``Q``/``R`` with the same
text, or one text reading ``printed X, derived X`` (the forms the checks write). Such a
witness claims a difference at a point where there is none: the verdict may be right, the
evidence is not.

    python experiments/audit_witnesses.py [--per-entry 6] [--jobs 2]

Prints each coinciding witness (mutant, claim, label, value) and a count; exits 1 if any.
"""

from __future__ import annotations

import argparse
import multiprocessing
import re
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

#: Witness keys that name the two sides of one comparison.
PAIRS = (("printed", "derived"), ("Q", "R"))
#: One witness text stating both sides.
BOTH_SIDES = (
    re.compile(r"\\text\{printed\} = (?P<printed>.+?),\\ \\text\{derived\} = (?P<derived>.+)$"),
    re.compile(r"printed (?P<printed>[^,]+), derived (?P<derived>.+)$"),
)


def coinciding(witness: dict[str, str]) -> list[tuple[str, str]]:
    """``(label, value)`` for each comparison in ``witness`` whose two sides are the same text."""
    found = [(f"{a} / {b}", witness[a]) for a, b in PAIRS if a in witness and b in witness and witness[a] == witness[b]]
    for label, text in witness.items():
        for pattern in BOTH_SIDES:
            m = pattern.search(str(text))
            if m and m["printed"].strip() == m["derived"].strip():
                found.append((label, m["printed"].strip()))
    return found


def audit(mutants, root: Path = ROOT) -> list[tuple[str, str, str, str]]:
    """``(mutant, claim, label, value)`` for every coinciding witness of ``mutants``."""
    claims = collect(root)
    papers = root / "papers"
    out = []
    with tempfile.TemporaryDirectory(prefix="betaverify-audit-") as tmp:
        work = Path(tmp) / "papers"
        shutil.copytree(papers, work)
        for mutant in mutants:
            users = claims_using(mutant, claims)
            with mutant_applied(mutant, papers, work):
                try:
                    context = Context(work)
                    context.paper(mutant.paper)
                except TranscriptionError:  # an invalid mutant: the loader rejects it, nothing to audit
                    continue
                for claim in users:
                    outcome = run_one(claim, context).outcome
                    if outcome is None or outcome.verdict.value not in ("refuted", "erratum"):
                        continue
                    for label, value in coinciding({str(k): str(v) for k, v in outcome.witness}):
                        out.append((mutant.label, claim.id, label, value))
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
        found = [row for rows in pool.map(audit, chunks) for row in rows]
    for mutant, claim, label, value in sorted(found):
        print(f"{claim}: {mutant}: witness {label!r} shows {value} on both sides")
    print(f"{len(mutants)} mutants, {len(found)} coinciding witness entries")
    return 1 if found else 0


if __name__ == "__main__":
    raise SystemExit(main())
