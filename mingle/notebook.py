"""Small helpers the chapters share: fast mode, the device, Colab detection."""

from __future__ import annotations

import os
import sys

import torch

FAST_ENV = "MINGLE_FAST"


def fast_mode() -> bool:
    """True when ``MINGLE_FAST=1``: every training budget shrinks so CI runs the book quickly."""
    return os.environ.get(FAST_ENV, "0").strip().lower() in ("1", "true", "yes")


def budget(normal, fast):
    """``fast`` in fast mode, ``normal`` otherwise (frames, episodes, steps, ...)."""
    return fast if fast_mode() else normal


def in_colab() -> bool:
    return "google.colab" in sys.modules


def device() -> torch.device:
    """A GPU when one is present, else the CPU; nothing in the kit requires a GPU."""
    return torch.device("cuda" if torch.cuda.is_available() else "cpu")
