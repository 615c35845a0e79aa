#!/usr/bin/env python3
"""Shares of run time by function, from a `perf record --call-graph dwarf` profile.

    perf script -i perf.data -F comm,tid,time,ip,sym > perf.txt
    tests/bench/perf_shares.py perf.txt                   # top functions, inclusive and self
    tests/bench/perf_shares.py perf.txt FUNC...           # inclusive and self share of each FUNC
    tests/bench/perf_shares.py perf.txt --within FUNC ... # the same among samples under FUNC

A function matches when its name contains FUNC. Inclusive: samples with the function anywhere on
the stack; self: samples in the function itself. Deep recursions can be cut by perf's stack copy
(16 kB with `--call-graph dwarf,16384`), so inclusive shares of outer functions are lower bounds.
"""

import collections
import re
import sys


def read_samples(path):
    samples, cur = [], None
    with open(path, errors="replace") as f:
        for line in f:
            if not line.strip():
                if cur is not None:
                    samples.append(cur)
                cur = None
            elif not line[0].isspace():
                cur = []
            elif cur is not None:
                parts = line.strip().split(None, 1)
                sym = parts[1] if len(parts) > 1 else "?"
                cur.append(re.sub(r"\+0x[0-9a-f]+$", "", re.sub(r"\s*\(inlined\)$", "", sym)))
    if cur is not None:
        samples.append(cur)
    return samples


def main():
    args = sys.argv[1:]
    if not args or args[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if args else 2
    path, args = args[0], args[1:]
    within, top, funcs = None, 30, []
    while args:
        a = args.pop(0)
        if a == "--within":
            within = args.pop(0)
        elif a == "--top":
            top = int(args.pop(0))
        else:
            funcs.append(a)
    samples = read_samples(path)
    if within:
        samples = [s for s in samples if any(within in f for f in s)]
    n = len(samples)
    if n == 0:
        print("no samples")
        return 1
    print(f"samples: {n}" + (f" (under {within})" if within else ""))
    if funcs:
        for func in funcs:
            inc = sum(1 for s in samples if any(func in f for f in s))
            own = sum(1 for s in samples if s and func in s[0])
            print(f"{100 * inc / n:6.1f}% inclusive {100 * own / n:6.1f}% self  {func}")
        return 0
    inclusive, own = collections.Counter(), collections.Counter()
    for s in samples:
        if s:
            own[s[0]] += 1
        for f in set(s):
            inclusive[f] += 1
    print("inclusive:")
    for f, c in inclusive.most_common(top):
        print(f"{100 * c / n:6.1f}%  {f[:150]}")
    print("self:")
    for f, c in own.most_common(top):
        print(f"{100 * c / n:6.1f}%  {f[:150]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
