"""Thin runner and command line over :mod:`paper_checks` and :mod:`liealg` (``python -m verify``)."""
