"""Structure-aware mutations for the fuzzers: they keep inputs mostly well-formed (XML, TOML) so
that the loaders get past the syntax check and into the interesting paths (unknown links,
odd joint types, non-finite numbers, missing keys, wrong types), then let libFuzzer's byte-level
mutator loose now and then."""

from __future__ import annotations

import random
import re
from pathlib import Path

import atheris

ROOT = Path(__file__).resolve().parents[2]
URDF_SEEDS = [p.read_text() for p in sorted((ROOT / "urdf").glob("*.urdf"))] + [
    p.read_text() for p in sorted((ROOT / "tests" / "fuzz" / "seeds").glob("*.urdf"))
]
TOML_SEEDS = [p.read_text() for p in sorted((ROOT / "scenarios").glob("*.toml"))]
NUMBERS = ["0", "-0", "1e308", "-1e308", "nan", "inf", "-inf", "1e-320", "3.5", "-2", "7", "1e9", "", "x"]
JOINT_TYPES = ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "screw", ""]
NUMBER_RE = re.compile(r"-?\d+(\.\d+)?(e-?\d+)?")


def _replace_random(rng, text, pattern, choices):
    matches = list(re.finditer(pattern, text))
    if not matches:
        return text
    m = rng.choice(matches)
    return text[: m.start()] + rng.choice(choices) + text[m.end() :]


def mutate_lines(rng, text):
    lines = text.splitlines()
    if not lines:
        return text
    i = rng.randrange(len(lines))
    op = rng.randrange(3)
    if op == 0:
        del lines[i]
    elif op == 1:
        lines.insert(rng.randrange(len(lines)), lines[i])
    else:
        j = rng.randrange(len(lines))
        lines[i], lines[j] = lines[j], lines[i]
    return "\n".join(lines)


def mutate_urdf(data: bytes, max_size: int, seed: int) -> bytes:
    rng = random.Random(seed)
    text = data.decode("utf-8", errors="replace")
    if "<robot" not in text or rng.random() < 0.1:
        text = rng.choice(URDF_SEEDS)
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(6)
        if op == 0:
            text = _replace_random(rng, text, NUMBER_RE, NUMBERS)
        elif op == 1:
            text = _replace_random(rng, text, r'type="[a-z]*"', [f'type="{t}"' for t in JOINT_TYPES])
        elif op == 2:
            names = re.findall(r'link name="([^"]+)"', text) or ["x"]
            text = _replace_random(rng, text, r'link="[^"]*"', [f'link="{n}"' for n in names + ["ghost"]])
        elif op == 3:
            text = _replace_random(rng, text, r'xyz="[^"]*"', ['xyz="0 0 0"', 'xyz="1"', 'xyz="nan 0 1"', 'xyz=""'])
        elif op == 4:
            text = mutate_lines(rng, text)
        elif op == 5:
            text = mutate_structure(rng, text)
        else:
            text = text[: rng.randrange(len(text) + 1)]
    out = text.encode()
    if rng.random() < 0.2:
        out = atheris.Mutate(out, max(len(out), 16))
    return out[:max_size]


def _entity(name: str) -> str:
    """``name`` with one character as an XML character reference (``l1`` -> ``&#108;1``)."""
    return f"&#{ord(name[0])};{name[1:]}" if name else name


def mutate_structure(rng, text):
    """Breaks the tree on purpose: a joint back to an ancestor (cycle, second parent), a link
    joined to itself, a long chain of fixed links, deep nesting of unknown elements, and the
    same edges written so that a text scan misses them (spaces around '=', character
    references), stray closing tags before the robot, more links than the loader accepts."""
    links = re.findall(r'link name="([^"]+)"', text) or ["a"]
    op = rng.randrange(8)
    extra = ""
    if op == 0:
        a, b = rng.choice(links), rng.choice(links)
        extra = f'<joint name="loop{rng.randrange(99)}" type="revolute"><parent link="{a}"/><child link="{b}"/></joint>'
    elif op == 1:
        a = rng.choice(links)
        extra = f'<joint name="self" type="fixed"><parent link="{a}"/><child link="{a}"/></joint>'
    elif op == 2:
        n = rng.choice([10, 300, 3000])
        start = rng.choice(links)
        extra = "".join(f'<link name="c{i}"/>' for i in range(n))
        extra += f'<joint name="c0j" type="fixed"><parent link="{start}"/><child link="c0"/></joint>'
        extra += "".join(f'<joint name="c{i}j" type="fixed"><parent link="c{i - 1}"/><child link="c{i}"/></joint>' for i in range(1, n))
    elif op == 3:
        depth = rng.choice([5, 99, 101, 1000])
        extra = "<x>" * depth + "</x>" * depth
    elif op == 4:  # a loop behind spaces and tabs
        a, b = rng.choice(links), rng.choice(links)
        extra = f'<joint name="spaced" type="fixed"><parent link = "{a}"/><child\tlink ="{b}"/></joint>'
    elif op == 5:  # a loop behind character references
        a, b = rng.choice(links), rng.choice(links)
        extra = f'<joint name="entity" type="fixed"><parent link="{_entity(a)}"/><child link="{_entity(b)}"/></joint>'
    elif op == 6:  # stray closing tags first, deep nesting inside
        depth = rng.choice([50, 200, 2000])
        return "</q>" * rng.choice([10, 2000]) + text.replace("</robot>", "<x>" * depth + "</x>" * depth + "</robot>", 1)
    else:  # past the link bound (30,000)
        extra = "".join(f'<link name="m{i}"/>' for i in range(rng.choice([29990, 30001])))
    return text.replace("</robot>", extra + "</robot>", 1)


def mutate_toml(data: bytes, max_size: int, seed: int) -> bytes:
    rng = random.Random(seed)
    text = data.decode("utf-8", errors="replace")
    if "[" not in text or rng.random() < 0.1:
        text = rng.choice(TOML_SEEDS)
    values = NUMBERS[:-2] + ['"all"', "true", "[]", "[1, 2]", '"x"', "{}", '"planar3"', '"obstacle"', '"joint_limit"']
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(4)
        if op == 0:
            text = _replace_random(rng, text, r"(?<== )[^\n#]+", values)
        elif op == 1:
            text = _replace_random(rng, text, r"\n[a-z_]+ =", ["\nbogus =", "\ntype =", "\nactivation =", "\njoints ="])
        elif op == 2:
            text = mutate_lines(rng, text)
        else:
            text = _replace_random(rng, text, r"\[\[?[a-z]+\]\]?", ["[[tasks]]", "[[goals]]", "[base]", "[[events]]", "[initial]"])
    out = text.encode()
    if rng.random() < 0.2:
        out = atheris.Mutate(out, max(len(out), 16))
    return out[:max_size]


SWEEP_SEEDS = [p.read_text() for p in sorted((ROOT / "scenarios" / "sweeps").glob("*.toml"))] + [
    p.read_text() for p in sorted((ROOT / "tests" / "fuzz" / "seeds").glob("sweep_*.toml"))
]


def mutate_sweep(data: bytes, max_size: int, seed: int) -> bytes:
    """Sweep files: distributions of every kind and shape, ranges with tiny steps, huge run
    counts and seeds, keys that name nothing, a [set] that fights the duration."""
    rng = random.Random(seed)
    text = data.decode("utf-8", errors="replace")
    if "[[vary]]" not in text or rng.random() < 0.1:
        text = rng.choice(SWEEP_SEEDS)
    values = ["1e9", "0", "-1", "1000000000000", "9223372036854775808", "1" + "0" * 400, "nan", "inf", '"x"', "[]",
              "[0.05, 0.1, 1e-12]", "[0.0, 1.0, 1e-300]", "[1, 0, 0.1]", "[[0, 0], [1, 1]]", "{ mean = 0, std = -1 }"]
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(5)
        if op == 0:
            text = _replace_random(rng, text, r"(?<== )[^\n#]+", values)
        elif op == 1:
            text = _replace_random(rng, text, r"\n(runs|seed|duration|range|uniform|choice|key) =",
                                   ["\nruns =", "\nseed =", "\nduration =", "\nrange =", "\nchoice =", "\nbogus ="])
        elif op == 2:
            text = text + rng.choice(['\n[set]\n"simulation.duration" = 3.0\n', '\n[[vary]]\nkey = "nowhere[9].x"\nchoice = [1]\n',
                                      '\n[[vary]]\nkey = ["goals[0].offset", "goals[0].offset"]\nchoice = [[1, 2, 3]]\n'])
        elif op == 3:
            text = mutate_lines(rng, text)
        else:
            text = _replace_random(rng, text, r'scenario = "[^"]*"', ['scenario = "obstacle"', 'scenario = "/dev/zero.toml"',
                                                                      'scenario = "../../x.toml"', 'scenario = "nowhere"'])
    out = text.encode()
    if rng.random() < 0.2:
        out = atheris.Mutate(out, max(len(out), 16))
    return out[:max_size]
