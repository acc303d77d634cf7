"""Runs a fuzz target on its seeds and on structure-aware mutants of them, without libFuzzer.

For the sanitizer build (scripts/sanitize.sh): GCC's AddressSanitizer runtime, preloaded into
Python for the instrumented extension, provides the coverage hooks libFuzzer relies on, so
atheris's coverage-guided search degenerates there. This driver needs no coverage: input i is
seed i mod n with 1 to 4 rounds of the target's own mutator (the same one the fuzzer uses),
deterministic for a given --seed. Any exception other than a kinstack.Error, and any sanitizer
report, fails the run.

    python tests/fuzz/replay.py tests/fuzz/fuzz_urdf.py CORPUS_DIR --runs 2000
"""

from __future__ import annotations

import argparse
import importlib.util
import random
import sys
from pathlib import Path


def _byte_mutate(rng: random.Random):
    """Stands in for atheris.Mutate (libFuzzer's byte mutator, unavailable without Fuzz()):
    flips, inserts, deletes or duplicates a few bytes."""

    def mutate(data: bytes, max_size: int) -> bytes:
        b = bytearray(data)
        for _ in range(rng.randint(1, 8)):
            op = rng.randrange(4)
            i = rng.randrange(len(b) + 1)
            if op == 0 and b and i < len(b):
                b[i] ^= 1 << rng.randrange(8)
            elif op == 1:
                b[i:i] = bytes([rng.randrange(256)])
            elif op == 2 and b:
                del b[i : i + rng.randint(1, 16)]
            else:
                b[i:i] = b[i : i + rng.randint(1, 64)]
        return bytes(b[:max_size])

    return mutate


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("target", help="a fuzz target: tests/fuzz/fuzz_{urdf,scenario,sweep}.py")
    p.add_argument("corpus", help="folder of seed inputs")
    p.add_argument("--runs", type=int, default=2000)
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args(argv)
    rng = random.Random(args.seed)
    import atheris

    atheris.Mutate = _byte_mutate(rng)  # the targets' mutators fall back on it now and then
    spec = importlib.util.spec_from_file_location("fuzz_target", args.target)
    target = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(target)  # not __main__: defines one_input, does not start atheris
    mutate = target.custom_mutator
    seeds = [f.read_bytes() for f in sorted(Path(args.corpus).iterdir()) if f.is_file()]
    if not seeds:
        print(f"replay: no seed in {args.corpus}", file=sys.stderr)
        return 2
    for seed in seeds:
        target.one_input(seed)
    for i in range(args.runs):
        data = seeds[i % len(seeds)]
        for _ in range(rng.randint(1, 4)):
            data = mutate(data, 1 << 16, rng.randrange(1 << 30))
        target.one_input(data)
    print(f"replay: {len(seeds)} seeds and {args.runs} mutants of them through {Path(args.target).name}: no failure")
    return 0


if __name__ == "__main__":
    sys.exit(main())
