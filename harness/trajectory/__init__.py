"""The trajectory wing: receding-horizon closed loops on the UAV problem of the paper's Figs 10-13.

It owns the closed loop (:func:`closed_loop`: metaheuristic and exact controllers in lockstep over
seeds, with IPOPT as the reference on every visited state), trajectory experiments as data, their
execution over worker processes, their table in the results store, the per-run summaries and the
report (Figs 10-13 panels and the controller table).

May import: :mod:`harness.run`, :mod:`harness.report`, :mod:`problems`, :mod:`optimizers`.
Never :mod:`harness.bench` or :mod:`harness.cli`.
"""

from harness.trajectory.loop import Trajectory, closed_loop

__all__ = ["Trajectory", "closed_loop"]
