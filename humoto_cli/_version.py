"""The version of hmt (one place)."""

__version__ = "0.1.0"
