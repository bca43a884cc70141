"""Intro sandbox: a live-coding workbench for a 64 KiB demoscene intro."""

__version__ = "0.1.0"
