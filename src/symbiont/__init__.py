"""Symbiont: human-robot cooperative job planning and execution monitoring (Parker, ORNL 1989)."""

__version__ = "0.1.0"
