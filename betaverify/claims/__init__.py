"""The claims engine: model, transcriptions, registry, lock."""

from .engine import ClaimContext, Context, Result, run_claims
from .expr import ExprError, parse_expr
from .model import Claim, Outcome, Verdict, claim, erratum, holds, index_shift, refuted, undecided
from .registry import RegistryError, collect, find_project_root
from .transcription import Entry, PrintedNumber, Procedure, Transcription, TranscriptionError, load_paper

__all__ = [
    "Claim",
    "ClaimContext",
    "Context",
    "Entry",
    "ExprError",
    "Outcome",
    "PrintedNumber",
    "Procedure",
    "RegistryError",
    "Result",
    "Transcription",
    "TranscriptionError",
    "Verdict",
    "claim",
    "collect",
    "erratum",
    "find_project_root",
    "holds",
    "index_shift",
    "load_paper",
    "parse_expr",
    "refuted",
    "run_claims",
    "undecided",
]
