"""The bookkeeping block every run's output carries, and its ``summary.json`` form.

A solver's output (:class:`bowarrow.result.Result` of an arrow model,
:class:`bowarrow.bow_result.DrawCurve` and :class:`bowarrow.bow_result.BowRelease` of a bow
model) says which model made it, by which method, at which resolution and settings, what the
solver counted, what happened, how long it took and what its engine printed. :class:`RunRecord` holds that block once;
its :attr:`RunRecord.SUMMARY_KEYS` fixes the keys and their order in the output's
``summary.json``, which a user's tools read.
"""

from __future__ import annotations

from dataclasses import KW_ONLY, dataclass, field
from typing import ClassVar


@dataclass
class RunRecord:
    """How a run was made.

    Attributes
    ----------
    model : str
        The model's name ('fd', 'exudyn', 'hickman', ...).
    method : dict
        The method in words and its formal orders (``order_space``, ``order_time``) where it has
        them.
    resolution : dict
        Grid sizes and steps.
    settings : dict
        Solver settings and modelling choices.
    counters : dict
        Step, iteration and evaluation counts.
    message : str
        What happened, in words.
    wall_time : float
        Seconds spent in the solver.
    log : list of str
        What the solver's engine printed during the run (Exudyn's console output: its
        warnings), captured line by line instead of printed; empty if it printed nothing.

    Every attribute but ``model`` is keyword-only in the constructors.
    """

    #: The block's entries of ``summary.json`` in their order: attribute -> key.
    SUMMARY_KEYS: ClassVar[dict] = {"model": "model", "method": "method",
                                    "resolution": "resolution", "settings": "settings",
                                    "counters": "counters", "message": "message",
                                    "wall_time": "wall_time", "log": "log"}

    model: str
    _: KW_ONLY
    method: dict = field(default_factory=dict)
    resolution: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    counters: dict = field(default_factory=dict)
    message: str = ""
    wall_time: float = 0.0
    log: list = field(default_factory=list)

    def record_summary(self) -> dict:
        """The block as ``summary.json`` holds it: :attr:`SUMMARY_KEYS` in order (not yet
        JSON-converted, see :func:`bowarrow.result.jsonable`)."""
        return {key: getattr(self, name) for name, key in self.SUMMARY_KEYS.items()}

    @classmethod
    def record_arguments(cls, summary: dict) -> dict:
        """The constructor's keyword arguments for the block, read back from a summary written
        by :meth:`record_summary` (a summary written before ``log`` existed reads with an empty
        one)."""
        return {name: summary[key] if key != "log" else summary.get(key, [])
                for name, key in cls.SUMMARY_KEYS.items()}
