"""Learning a policy: the algorithms (`algorithms`), a run's configuration and hyperparameter
files (`config`, `hyperparams/`), the training loop and its run directories (`training`,
`checkpoints`), the SB3 glue (`sb3_vec`) and distillation from a teacher (`distill`).

Modules are imported by their full names; this file imports nothing (see
``tests/test_architecture.py``)."""
