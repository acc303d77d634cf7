"""Fuzzes the scenario parser (TOML -> validated Scenario) with atheris.

Any input must end in a Scenario or a kinstack.Error (ScenarioError, ModelError, ...), never a
crash, a hang or another exception (a KeyError or TypeError here is a parser bug).
    python tests/fuzz/fuzz_scenario.py -runs=3000 CORPUS_DIR
    mkdir -p /tmp/scenario_corpus && cp scenarios/*.toml /tmp/scenario_corpus/
    python tests/fuzz/fuzz_scenario.py -max_total_time=600 -timeout=10 /tmp/scenario_corpus
"""

import sys

import atheris

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from mutators import mutate_toml  # noqa: E402

custom_mutator = mutate_toml  # the structure-aware mutator, for atheris and tests/fuzz/replay.py

with atheris.instrument_imports():
    import kinstack
    from kinstack import scenario


def one_input(data: bytes) -> None:
    text = data.decode("utf-8", errors="replace")
    try:
        sc = scenario.loads(text, source="<fuzz>")
    except kinstack.Error:
        return
    # What loads also runs: one cycle of its controller and the margins of its set tasks.
    try:
        sc.controller.update(sc.eta0, sc.q0)
        sc.controller.margins(sc.eta0, sc.q0)
    except kinstack.Error:
        pass


if __name__ == "__main__":
    atheris.Setup(sys.argv, one_input, custom_mutator=custom_mutator)
    atheris.Fuzz()
