"""Trained policies as files: where they are (`files`), loading them safely (`loading`),
ensembles of several (`ensemble`), and their actions through an episode (`actions`).

Modules are imported by their full names; this file imports nothing (see
``tests/test_architecture.py``)."""
