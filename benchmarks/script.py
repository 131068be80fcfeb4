"""Key-script parsing time against script length: linear means a constant time per item.

Parses scripts of about 12 KB, 240 KB and 1.2 MB (the audit's sizes; items like ``w 0.1s``) and,
in the same run, the old way of timing events (``math.fsum`` of every prefix, quadratic) on the
smallest only. Prints a table and writes JSON (default benchmarks/results/script.json).

    PYTHONPATH=src python benchmarks/script.py [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path

from surfwalk.motion.script import parse_script

HERE = Path(__file__).resolve().parent
ITEMS = ("w 0.1s", "a 250ms", "w+d 0.3s", "wait 1ms")
SIZES_BYTES = (12_000, 240_000, 1_200_000)
REPEATS = 3


def _script(size: int, distinct: bool) -> str:
    """A script of about ``size`` bytes (comma-separated items); ``distinct``: no item repeats
    (the parser's cache of repeated items does not help), else the four ``ITEMS`` in turn."""
    parts: list[str] = []
    total = 0
    keys = ("w", "a", "w+d", "wait")
    while total < size:
        k = len(parts)
        item = f"{keys[k % 4]} {0.1 + 1e-6 * k:.6f}s" if distinct else ITEMS[k % len(ITEMS)]
        parts.append(item)
        total += len(item) + 2
    return ", ".join(parts)


def _best(fn: object, *args: object) -> float:
    best = math.inf
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        fn(*args)  # type: ignore[operator]
        best = min(best, time.perf_counter() - t0)
    return best


def _old_event_times(durations: list[float]) -> list[float]:
    """The quadratic event timing the parser used before (math.fsum of every prefix)."""
    elapsed: list[float] = []
    out = []
    for d in durations:
        elapsed.append(d)
        out.append(math.fsum(elapsed))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, default=HERE / "results" / "script.json")
    args = ap.parse_args()
    load_before = os.getloadavg()
    rows = []
    for distinct in (True, False):
        for size in SIZES_BYTES:
            text = _script(size, distinct)
            n = len(parse_script(text).items)
            s = _best(parse_script, text)
            rows.append(
                {
                    "items_distinct": distinct,
                    "bytes": len(text),
                    "items": n,
                    "parse_s": s,
                    "us_per_item": 1e6 * s / n,
                }
            )
    small = parse_script(_script(SIZES_BYTES[0], True))
    old_s = _best(_old_event_times, [i.duration for i in small.items])
    print(f"load average {load_before[0]:.2f} (1 min)")
    print(
        f"{'items':>9} {'bytes':>10} {'items':>8} {'parse s':>9} {'µs/item':>8} {'vs smallest':>11}"
    )
    for r in rows:
        base = next(b for b in rows if b["items_distinct"] == r["items_distinct"])
        ratio = r["us_per_item"] / base["us_per_item"]
        r["per_item_vs_smallest"] = ratio
        kind = "distinct" if r["items_distinct"] else "repeated"
        print(
            f"{kind:>9} {r['bytes']:>10,} {r['items']:>8,} {r['parse_s']:>9.3f} "
            f"{r['us_per_item']:>8.2f} {ratio:>10.2f}x"
        )
    print(
        f"old prefix-fsum timing alone, {len(small.items):,} items: {old_s:.3f} s "
        f"({old_s / rows[0]['parse_s']:.1f}x the whole new parse of the same script)"
    )
    result = {
        "rows": rows,
        "old_prefix_fsum_s_smallest": old_s,
        "load_average": {"before": load_before, "after": os.getloadavg()},
    }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
