"""Small helpers the chapters share: fast mode, the device, the versions in use."""

from __future__ import annotations

import os

import torch

FAST_ENV = "MINGLE_FAST"


def fast_mode() -> bool:
    """True when ``MINGLE_FAST=1``: every training budget shrinks so CI runs the book quickly."""
    return os.environ.get(FAST_ENV, "0").strip().lower() in ("1", "true", "yes")


def budget(normal, fast):
    """``fast`` in fast mode, ``normal`` otherwise (frames, episodes, steps, ...)."""
    return fast if fast_mode() else normal


DEVICE_ENV = "MINGLE_DEVICE"


def device() -> torch.device:
    """Where the chapters train: the CPU unless ``MINGLE_DEVICE`` names another device (e.g.
    ``cuda``). The chapters' timings were measured on 2 CPU cores and none on a GPU, and their
    small batches are not known to run faster there, so a GPU is used only when asked for."""
    name = os.environ.get(DEVICE_ENV, "cpu").strip() or "cpu"
    try:
        chosen = torch.device(name)
    except RuntimeError:
        raise ValueError(f"{DEVICE_ENV} must name a torch device such as 'cpu' or 'cuda', got {name!r}") from None
    if chosen.type == "cuda" and not torch.cuda.is_available():
        raise ValueError(f"{DEVICE_ENV}={name!r} but torch finds no CUDA GPU here")
    return chosen


def versions() -> str:
    """The versions this session ended with, whether a GPU was found, and where the chapters
    will train (the first cell of every chapter prints it).

    >>> versions().startswith("torch ")
    True
    """
    import tensordict
    import torchrl
    import vmas

    from .version import __version__

    line = (
        f"torch {torch.__version__}, torchrl {torchrl.__version__}, tensordict {tensordict.__version__}, "
        f"vmas {vmas.__version__}, mingle {__version__}"
    )
    if torch.cuda.is_available():
        gpu = f"GPU found: {torch.cuda.get_device_name(0)}"
        gpu += f"; chapters train on {device()} (set {DEVICE_ENV}=cuda to use it; timings then differ from the book's"
        gpu += " CPU figures)"
    else:
        gpu = "no GPU found; chapters train on the CPU (the book's timings are for 2 CPU cores)"
    return f"{line}\n{gpu}"


def glue(name: str, value: float) -> float:
    """Hand a number a cell computed to the book's prose (``{glue:text}`name:.2f``` in the
    markdown, myst-nb's glue) and return it. Outside a book build (Colab, Jupyter) myst-nb may
    be missing: the number is then only returned, and the cell's printout is where to read it."""
    try:
        from myst_nb import glue as _glue
    except ImportError:
        return value
    _glue(name, value, display=False)
    return value
