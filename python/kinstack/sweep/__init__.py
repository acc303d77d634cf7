"""Campaigns: thousands of randomised runs of one scenario, on this machine's cores or on Ray.

A sweep file names a scenario and the scenario keys to draw, with their distributions::

    scenario = "flagship"        # a shipped scenario or a .toml path (relative to the sweep file)
    runs = 2000
    seed = 7
    duration = 20.0              # optional: shortens every run [s]
    success = "converged"        # optional: "converged" (default: converged and every [expect]
                                 # holds), "expectations" (only the [expect] table) or "no_error"
    [set]                        # optional: scenario keys given one value for every run
    "simulation.tolerance" = 0.05
    [[vary]]
    key = "goals[0].offset"
    uniform = [[3.5, -1.0, 0.2], [5.0, 1.5, 1.2]]      # low, high (per component)
    [[vary]]
    key = "obstacles[0].center"
    normal = { mean = [3.0, 0.6, 2.4], std = [0.3, 0.3, 0.2] }
    [[vary]]
    key = "tasks[1].radius"
    choice = [0.3, 0.4, 0.5]
    [[vary]]
    key = "controller.max_velocity"
    range = [0.3, 0.7, 0.1]                           # start, stop (exclusive), step: a choice
    [[vary]]
    key = ["obstacles[0].radius", "tasks[1].radius"]   # one draw for several keys
    choice = [0.3, 0.4]
    [[vary]]
    key = "obstacles[1].b"                            # an offset from another key's value in the run:
    offset_of = "obstacles[1].a"                      # b = a + draw (a capsule keeps its length)
    uniform = [[1.0, 0.0, 0.0], [1.5, 0.0, 0.0]]

Tuning: with ``objective = "min_obstacle_clearance"`` (a figure of the runs: one of ``FIGURES`` or
``min_clearance[TASK]``) and ``direction = "maximize"`` or ``"minimize"`` (default: maximize a
``min_*`` figure or ``goals_reached``, minimize the others), the sweep is a random search over the
``[[vary]]`` keys (gains, thresholds, ...): ``summary.json`` gains ``tuning`` (the best runs,
successful ones first, with their parameters), ``best.toml`` is the best run's complete scenario
and ``objective.png`` the objective against each parameter. On the ``ray`` engine the runs are the
trials of a Ray Tune experiment (``ray.tune.Tuner``, its logs in ``DIR/tune``), with the same draws.

Each draw's support is checked before any run: the scenario must load at every edge of each
[[vary]] (low and high, every choice, a range's ends, a normal's mean +- 3 std). Draws of several
keys can still break a constraint between them together: such runs are invalid draws, counted
in ``summary.json`` (``invalid_draws``) apart from the runs the controller failed
(``control_failures``).

Run ``i`` draws from ``(seed, i)`` only, so its parameters and results do not depend on the
engine, the number of workers or the order in which runs finish. Every key is checked before any
run starts (it must exist in the scenario, the distribution must have its shape, and the scenario
must load with a draw), with an error naming the key. A run that raises is recorded as failed with
its error and does not stop the sweep. ``DIR/runs.jsonl`` grows by one line per finished run, so
an interrupted sweep resumes (``resume=True``) without redoing finished runs.

Output in ``DIR``: ``runs.csv`` (one row per run: its drawn parameters, one column per component,
and every scalar figure of ``summary.json``) and, with pyarrow installed (``kinstack[parquet]``, part
of ``kinstack[ray]``), the same table with its types in ``runs.parquet``; ``summary.json`` (success rate, quantiles of each
figure, the worst runs), ``histograms.png``, ``success.png`` (the success rate against each parameter) and
``failures/run_NNNN.toml``, a complete scenario file for every failed run: ``kinstack run
failures/run_0042.toml`` reproduces it exactly.
"""


from __future__ import annotations

from kinstack.sweep.toml_writer import (  # noqa: F401
    _TOML_ESCAPES,
    _toml_key,
    _toml_string,
    _toml_value,
    to_toml,
)
from kinstack.sweep.spec import (  # noqa: F401
    DIRECTIONS,
    FIGURES,
    JOURNAL_FORMAT,
    MAX_RANGE_VALUES,
    MAX_RUNS,
    MAX_SUPPORT_CHECKS,
    MAX_SWEEP_BYTES,
    SUCCESS,
    Sweep,
    SweepError,
    Vary,
    _check_distribution,
    _check_support,
    _like,
    _range_count,
    _read_toml,
    _support,
    from_dict,
    load,
)
from kinstack.sweep.runs import (  # noqa: F401
    SweepInterrupted,
    _Journal,
    _Progress,
    _duration,
    _figures,
    _flatten_params,
    _worker_run,
    digest,
    run_one,
)
from kinstack.sweep.engines import (  # noqa: F401
    _ignore_sigint,
    _ray_init,
    _run_on_pool,
    _run_on_ray,
    _run_on_ray_tune,
    _tune_journal,
    run,
)
from kinstack.sweep.results import (  # noqa: F401
    _objective_value,
    _plots,
    _tuning,
    _write_parquet,
    _write_results,
)
