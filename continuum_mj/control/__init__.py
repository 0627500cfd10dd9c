"""Model-based control: the classical baselines (`baselines`) and the search for what the
physical model can reach (`reachability`).

Modules are imported by their full names; this file imports nothing (see
``tests/test_architecture.py``)."""
