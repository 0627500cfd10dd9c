"""Off-screen pictures: the scene of the robot and its overlays (`scene`) and the frames of
whole episodes (`episodes`).

Modules are imported by their full names; this file imports nothing (see
``tests/test_architecture.py``)."""
