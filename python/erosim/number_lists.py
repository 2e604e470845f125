"""Lists of numbers as users type them on the command line: "0-59,70" (members of a sample or
an ensemble), "8,6,7" (points of a rhomboid case file).  One grammar for every option that
takes one (--members, --points, --rows, --predict), so what works in one works in the others."""
from __future__ import annotations

import re
from collections.abc import Iterable

_PART = re.compile(r"(\d+)(?:\s*-\s*(\d+))?")


def describe_numbers(numbers: Iterable[int]) -> str:
    """Sorted numbers with runs folded: [0, 1, 2, 5, 7, 8] -> "0-2, 5, 7-8"."""
    values = sorted(set(numbers))
    runs: list[list[int]] = []
    for v in values:
        if runs and v == runs[-1][1] + 1:
            runs[-1][1] = v
        else:
            runs.append([v, v])
    return ", ".join(str(a) if a == b else f"{a}-{b}" for a, b in runs)


def parse_number_list(text: str, option: str, known: Iterable[int], what: str) -> list[int]:
    """The numbers of ``text`` (comma-separated numbers and inclusive ranges a-b) in the order
    given, a repeat dropped; each must be one of ``known``.

    option names the option in the errors, what names the known numbers ("members",
    "points of the case file").  A range reaching past the largest known number is refused
    without being expanded, so a typing slip such as 0-1000000000 costs nothing."""
    allowed = set(known)
    top = max(allowed, default=-1)
    out: list[int] = []
    unknown: list[str] = []
    for part in (p.strip() for p in str(text).split(",")):
        m = _PART.fullmatch(part)
        if not m:
            raise ValueError(f"{option} {text!r}: {part!r} is not a number or a range a-b (write e.g. 1-5,7)")
        a = int(m.group(1))
        b = int(m.group(2)) if m.group(2) is not None else a
        if a > b:
            raise ValueError(f"{option} {text!r}: the range {part!r} runs backwards (write {b}-{a})")
        inside = range(a, min(b, top) + 1)
        unknown.extend(str(v) for v in inside if v not in allowed)
        if b > top:
            lo = max(a, top + 1)
            unknown.append(str(lo) if lo == b else f"{lo}-{b}")
        out.extend(v for v in inside if v in allowed)
    if unknown:
        have = describe_numbers(allowed) or "none"
        raise ValueError(f"{option} {text!r}: {', '.join(unknown)} not among the {what} ({have})")
    return list(dict.fromkeys(out))
