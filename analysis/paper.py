"""The paper's published numbers (Tomiati, Colombo & Magnani 2018), read from one package data file.

Tests, the report and the calibration all read ``analysis/data/tomiati2018_targets.json`` through
:func:`paper_targets`; nothing else in the project types those numbers in again.
"""
from __future__ import annotations

import copy
import json
from functools import lru_cache
from importlib import resources


@lru_cache(maxsize=1)
def _load() -> dict:
    text = resources.files("analysis").joinpath("data", "tomiati2018_targets.json").read_text(encoding="utf-8")
    return json.loads(text)


def paper_targets() -> dict:
    """A fresh copy of the paper's numbers (speeds in m/s, frequencies in Hz, k_beta in N m/rad)."""
    return copy.deepcopy(_load())
