"""The benchmarks' printed tables and their ratios to ours."""
from __future__ import annotations

import sys


def table(title, headers, rows, note=None):
    """Print rows under headers, the first column left-aligned, the others right."""
    cols = [[str(h)] + [str(r[i]) for r in rows] for i, h in enumerate(headers)]
    widths = [max(len(c) for c in col) for col in cols]
    print()
    print(title)
    line = "  ".join(h.ljust(w) if i == 0 else h.rjust(w)
                     for i, (h, w) in enumerate(zip(headers, widths)))
    print(line)
    print("-" * len(line))
    for r in rows:
        print("  ".join(str(v).ljust(w) if i == 0 else str(v).rjust(w)
                        for i, (v, w) in enumerate(zip(r, widths))))
    if note:
        print(note)
    sys.stdout.flush()


def ratio(t, ref):
    """t / ref as "12.3x" from ten times on, "1.23x" below."""
    return f"{t / ref:.1f}x" if t / ref >= 10 else f"{t / ref:.2f}x"
