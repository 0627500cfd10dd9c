"""The evaluation protocol: the held-out episodes, running a policy through them on either
model, and the result files with their statistics (`protocol`).

Modules are imported by their full names; this file imports nothing (see
``tests/test_architecture.py``)."""
