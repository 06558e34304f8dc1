"""The package version, declared once (imported by the package face and the generator)."""

__version__ = "0.2.0"
