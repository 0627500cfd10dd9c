"""One controller for a batch of robots, run in worker processes: the rows split among them.

The model-based controllers (`continuum_mj.control.baselines`) treat every robot of a batch on
its own (a robot's plan, shape estimate and route are what it would get in another batch, only
computed at once), so a batch of B robots can be cut into contiguous pieces of at least
`MIN_ROWS`, each piece given to a copy of the controller in its own process, and the pieces'
actions put back together: the same actions bit for bit (tested), in about 1/W of the time on
W cores where planning dominates (the `hysteresis` teacher of a DAgger round on the spatial
robot spends nearly all of its time in its plans, one SLSQP polish per robot;
``python scripts/bench_teacher.py --task reach3d`` measures it).

``ControllerPool(make, workers)`` has the controllers' ``predict``; ``make`` builds one
controller (a picklable callable: `functools.partial` of the class and its arguments), called
in each worker at the start and again at ``renew()``.  Close it (``close()``, or use it as a
context manager): its workers are child processes.  With ``workers=1`` it is the controller
itself, in this process.
"""

from __future__ import annotations

import multiprocessing
from typing import Callable

import numpy as np

from continuum_mj.validation import check_field

# Robots per piece at least: numpy lays a one-robot stack of matrices out differently (it is
# contiguous where a larger one is not), its matrix products take another BLAS path and the
# last bits of a plan differ; from two robots on, every piece computes as the whole batch.
MIN_ROWS = 2


def _serve(make: Callable, connection) -> None:
    """A worker: build the controller, then answer ``("predict", obs, starts)`` with its actions
    and ``("renew",)`` with a fresh controller, until ``("close",)`` or the pipe closes."""
    controller = make()
    while True:
        try:
            message = connection.recv()
        except EOFError:
            return
        if message[0] == "close":
            return
        if message[0] == "renew":
            controller = make()
            connection.send(None)
            continue
        _, observation, starts = message
        try:
            connection.send(("ok", controller.predict(observation, episode_start=starts)[0]))
        except Exception as error:  # noqa: BLE001 - handed to the caller, who raises it
            connection.send(("error", f"{type(error).__name__}: {error}"))


class ControllerPool:
    """The controller ``make()`` builds, on a batch's rows split among ``workers`` processes (the
    module docstring)."""

    def __init__(self, make: Callable, workers: int = 1):
        self.workers = check_field("ControllerPool", "workers", workers, ("int", 1, True, 64, "processes"))
        self._make = make
        self._local = make() if self.workers == 1 else None
        self._pipes, self._processes = [], []
        if self._local is None:
            context = multiprocessing.get_context("spawn")  # no fork of torch's threads
            for _ in range(self.workers):
                mine, theirs = context.Pipe()
                process = context.Process(target=_serve, args=(make, theirs), daemon=True)
                process.start()
                theirs.close()
                self._pipes.append(mine)
                self._processes.append(process)

    def renew(self) -> None:
        """Fresh controllers everywhere (no memory of earlier episodes)."""
        if self._local is not None:
            self._local = self._make()
            return
        for pipe in self._pipes:
            pipe.send(("renew",))
        for pipe in self._pipes:
            pipe.recv()

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """The controllers' actions (B, N) for observations (B, D), as one controller's ``predict``."""
        if self._local is not None:
            return self._local.predict(observation, state, episode_start, deterministic)
        observation = np.atleast_2d(observation)
        starts = None if episode_start is None else np.broadcast_to(np.asarray(episode_start, bool),
                                                                    (len(observation),))
        pieces = np.array_split(np.arange(len(observation)), max(1, min(self.workers, len(observation) // MIN_ROWS)))
        busy = self._pipes[:len(pieces)]
        for pipe, rows in zip(busy, pieces):
            pipe.send(("predict", observation[rows], None if starts is None else starts[rows]))
        try:
            answers = [pipe.recv() for pipe in busy]
        except (EOFError, ConnectionError) as error:
            raise RuntimeError(f"a controller worker stopped ({type(error).__name__}): was the pool made "
                               "outside `if __name__ == '__main__':` in a script?") from None
        for status, value in answers:
            if status == "error":
                raise RuntimeError(f"a controller worker failed: {value}")
        return np.concatenate([value for _, value in answers]), state

    def close(self) -> None:
        """Stop the workers (a pool of one has none)."""
        for pipe in self._pipes:
            try:
                pipe.send(("close",))
            except (BrokenPipeError, OSError):
                pass
            pipe.close()
        for process in self._processes:
            process.join(timeout=10)
            if process.is_alive():
                process.terminate()
        self._pipes, self._processes = [], []

    def __enter__(self) -> "ControllerPool":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
