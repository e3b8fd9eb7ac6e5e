"""What a planner is to the rest of locoplan: the calls the trial, the kinematic rollout and the
bench make on it, and nothing else.

- :class:`Planner`: every planner (``planner.name`` in :data:`locoplan.planning.factory.PLANNERS`).
  The trial (experiment/trial.py) and the rollout (planning/rollout.py) call ``plan(state)`` at
  each phase start and execute ``phases[0]`` of what it returns; the trial calls
  ``set_map(heightmap, costmap)`` when the perceived map is rebuilt (``errors.map``). A planner
  may keep state between plans (a warm start, the first plan's free start CoP): one planner
  serves one trial, from its start.
- :class:`OptimizingPlanner`: the CMA-ES planners (coupled, decoupled), whose single replans the
  bench (locoplan/bench.py) and the sweep's kernel warm-up (experiment/warm.py) build and
  evaluate outside ``plan``.

To add a planner: a class with these methods, and a constructor
``(cfg, robot, heightmap, costmap, gait, rng, controller)`` (``controller``: the checked
:class:`~locoplan.control.params.ControllerParams`) registered in ``factory.PLANNERS`` under its
``planner.name``, with a ``configs/planner/<name>.yaml``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from locoplan.planning.optimizer import CMASettings
    from locoplan.planning.plan import PhasePlan, PlanState
    from locoplan.planning.variables import Layout


@runtime_checkable
class Planner(Protocol):
    """A receding-horizon planner: ``plan`` the next phases from a state."""

    def plan(self, state: PlanState) -> PhasePlan:
        """Plan the horizon from ``state``; ``phases[0]`` is the phase to execute now."""
        ...

    def set_map(self, heightmap: Any, costmap: Any) -> None:
        """Plan on these maps (a HeightMap and its CostMap) from the next ``plan`` on."""
        ...

    @property
    def stability_margin(self) -> float:
        """[m] how far inside the support polygon the plans keep the CoP: the executor's
        flywheel bound on the trunk's angular acceleration and the standing robot's first CoP
        shift use the same margin."""
        ...


@runtime_checkable
class OptimizingPlanner(Planner, Protocol):
    """A planner that optimizes one replan's Problem with CMA-ES (planning/coupled.py)."""

    @property
    def settings(self) -> CMASettings:
        """The CMA-ES settings of a replan (population, budget, patience)."""
        ...

    def problem(self, state: PlanState, *, first: bool | None = None) -> Any:
        """The replan's Problem from ``state`` (its ``u0`` the initial guess). ``first``: plan
        it as the trial's first plan (robot standing: the start CoP free when
        ``planner.free_start_cop``) or not; None: first if this planner has not planned yet."""
        ...

    def kernel_problem(self, pb: Any) -> Any:
        """The compiled objective's view of a Problem (planning/kernel.py)."""
        ...

    def evaluate(self, u: NDArray, pb: Any, excess: NDArray | None = None
                 ) -> tuple[NDArray, dict[str, NDArray]]:
        """The numpy reference objective: weighted total (P,) and the unweighted terms."""
        ...

    def stds(self, layout: Layout) -> NDArray:
        """Per-free-variable multipliers of CMA-ES's sigma0."""
        ...
