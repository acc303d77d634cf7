"""Fuzzes the sweep loader (TOML -> checked Sweep -> the draws of a few runs) with atheris.

Any input must end in a Sweep whose draws come out in bounded time, or in a kinstack.Error
(SweepError, ScenarioError, FileError, ...), never a crash, a hang or another exception.
    python tests/fuzz/fuzz_sweep.py -runs=3000 CORPUS_DIR
    mkdir -p /tmp/sweep_corpus && cp scenarios/sweeps/*.toml tests/fuzz/seeds/sweep_*.toml /tmp/sweep_corpus/
    python tests/fuzz/fuzz_sweep.py -max_total_time=600 -timeout=10 /tmp/sweep_corpus
"""

import sys
from pathlib import Path

import atheris

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from mutators import mutate_sweep  # noqa: E402

custom_mutator = mutate_sweep  # the structure-aware mutator, for atheris and tests/fuzz/replay.py

with atheris.instrument_imports():
    import kinstack
    from kinstack import scenario
    from kinstack import sweep

SWEEPS = Path(__file__).resolve().parents[2] / "scenarios" / "sweeps"


def one_input(data: bytes) -> None:
    text = data.decode("utf-8", errors="replace")
    try:
        spec = scenario._parse_toml(text, scenario.LoadContext("<fuzz>"))
        s = sweep.from_dict(spec, base_dir=SWEEPS, source="<fuzz>")
    except kinstack.Error:
        return
    # What loads also draws: the scenarios of a few runs, each a table the scenario loader reads.
    for i in (0, 1, s.runs - 1):
        s.scenario_for(i)
        sweep.to_toml(s.scenario_for(i))


if __name__ == "__main__":
    atheris.Setup(sys.argv, one_input, custom_mutator=custom_mutator)
    atheris.Fuzz()
