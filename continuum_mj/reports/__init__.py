"""Reports made from evaluations: the gap ladder (`gap`), robustness sweeps (`sweep`), the
methods table (`methods`), the leaderboard (`leaderboard`), figures (`plots`) and where a
command's results go (`outputs`).

Modules are imported by their full names; this file imports nothing (see
``tests/test_architecture.py``)."""
