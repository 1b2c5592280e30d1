"""The kit's release, ``MAJOR.MINOR.PATCH`` (``pyproject.toml`` says the same; git tag ``v<version>``):
a module of its own, so that every layer may name it without importing the package's front door."""

__version__ = "0.3.0"
