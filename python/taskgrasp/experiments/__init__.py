"""Experiments that reproduce the thesis's tables in simulation (run with ``python -m``)."""
