"""The lock file ``reports/claims.json``: each claim's verdict and evidence digest.

It holds no timings, so regenerating it gives the same bytes. ``betaverify
check`` recomputes every claim and reports a *drift* when a verdict or an
evidence digest differs from the lock, or a claim is new or gone.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .engine import Result

__all__ = ["Drift", "LockError", "compare", "lock_json", "read_lock"]

FORMAT = 1


class LockError(ValueError):
    """The lock file is missing or malformed."""


@dataclass(frozen=True)
class Drift:
    claim_id: str
    locked: str  # verdict in the lock, or "absent"
    now: str  # verdict now, "error", or "absent"
    detail: str

    def __str__(self) -> str:
        return f"{self.claim_id}: {self.locked} -> {self.now} ({self.detail})"


def lock_json(results: Sequence[Result]) -> str:
    """The lock file's text for ``results`` (sorted, stable, newline-terminated)."""
    claims = {}
    for r in sorted(results, key=lambda r: r.claim.id):
        if r.outcome is None:
            raise LockError(f"cannot lock {r.claim.id}: its check failed ({r.error})")
        claims[r.claim.id] = {
            "source": r.claim.source,
            "title": r.claim.title,
            "verdict": r.outcome.verdict.value,
            "method": r.outcome.method,
            "summary": r.outcome.summary,
            "digest": r.outcome.digest,
        }
        # Only when present: the entries of all other claims keep their bytes.
        if r.outcome.unresolved:
            claims[r.claim.id]["unresolved"] = [label for label, _ in r.outcome.unresolved]
    return json.dumps({"format": FORMAT, "claims": claims}, indent=2, ensure_ascii=False) + "\n"


def read_lock(path: Path) -> dict[str, dict]:
    """The locked claims, by id.

    Raises:
        LockError: if the file is missing or not a lock file.
    """
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise LockError(f"{path}: no lock file; run 'betaverify report' to create it") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise LockError(f"{path}: not a valid lock file ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT or not isinstance(data.get("claims"), dict):
        raise LockError(f"{path}: not a betaverify lock file of format {FORMAT}")
    return data["claims"]


def compare(results: Sequence[Result], locked: dict[str, dict], *, partial: bool = False) -> list[Drift]:
    """Drifts between a run and the lock. With ``partial`` (a ``--only`` run),
    claims in the lock that were not run are not reported as gone."""
    drifts = []
    seen = set()
    for r in results:
        seen.add(r.claim.id)
        entry = locked.get(r.claim.id)
        if r.outcome is None:
            drifts.append(Drift(r.claim.id, entry["verdict"] if entry else "absent", "error", r.error))
        elif entry is None:
            drifts.append(Drift(r.claim.id, "absent", r.verdict, "new claim, not in the lock"))
        elif entry.get("verdict") != r.verdict:
            drifts.append(Drift(r.claim.id, entry.get("verdict", "?"), r.verdict, r.outcome.summary))
        elif (was := entry.get("unresolved", [])) != (now := [label for label, _ in r.outcome.unresolved]):
            drifts.append(Drift(r.claim.id, entry["verdict"], r.verdict, f"same verdict, unresolved parts {was} -> {now}"))
        elif entry.get("digest") != r.outcome.digest:
            drifts.append(Drift(r.claim.id, entry["verdict"], r.verdict, "same verdict, evidence changed"))
    if not partial:
        for claim_id in sorted(set(locked) - seen):
            drifts.append(Drift(claim_id, locked[claim_id].get("verdict", "?"), "absent", "claim no longer registered"))
    return drifts
