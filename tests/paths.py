"""Locations of the shared, read-only test data (``../shared`` beside the repository)."""

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
SHARED = REPO_ROOT.parent / "shared"
TIRES = SHARED / "tires"
MFEVAL_REFERENCE = SHARED / "reference" / "mfeval"

MF61_TIR = TIRES / "MagicFormula61_Paramerters.tir"
MF62_TIR = TIRES / "MagicFormula62_Paramerters.tir"
MF52_TIR = TIRES / "MagicFormula52_Paramerters.tir"
FEDA_TIR = TIRES / "335_65R22_5_G275MSA_40psi.tir"
ALL_TIRS = (MF61_TIR, MF62_TIR, MF52_TIR, FEDA_TIR)
