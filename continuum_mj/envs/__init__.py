"""The environments: the Gymnasium env (`env`) and its vectorised twin (`vector`), the dm_control
environment (`dm_env`), and what the policy is shown (`sensing`, `history`).

Modules are imported by their full names; this file imports nothing (see
``tests/test_architecture.py``)."""
