#!/usr/bin/env python3
"""The hottest instructions of one function in a callgrind profile, by any event it counted.

Usage (from the repository root; callgrind needs `--dump-instr=yes`):
    cargo build --release -p rayscope-core --features bench --example trace_files
    valgrind --tool=callgrind --dump-instr=yes --branch-sim=yes --cache-sim=yes \\
        --callgrind-out-file=/tmp/cg.out --toggle-collect='*trace_wide8_batch_avx2*' \\
        target/release/examples/trace_files DIR diffuse 16 1
    python3 bench/cg_hot.py /tmp/cg.out target/release/examples/trace_files trace_wide8_batch_avx2 Bcm

EVENT is one of the profile's events (`Ir` instructions, `Bcm` mispredicted conditional
branches, `D1mr` first-level read misses, ...). Prints the `--top` instructions by that event,
each with its count, its instruction count and the instructions before it (objdump, Intel
syntax), so that a branch shows its compare. callgrind_annotate gives source lines; inlined
SIMD code needs the instructions.

Two views count visits instead (the event is then ignored):
    --count REGEX (repeatable): how often the function's instructions matching REGEX ran, so
        an instruction that occurs once per node test (`vcmple_oqps ymm` in tinybvh's walk,
        `vrcpps` in its leaf) counts node or leaf tests;
    --runs: the instructions grouped by how often each ran (a straight-line block of k
        instructions run n times shows as n: k), largest total first, so that a walk's node
        test, leaf test and per-ray setup show as their instruction counts and run counts.
"""
import argparse
import collections
import re
import subprocess


def costs(profile, function):
    """Per event, per address: the costs of `function`'s own instructions (not its callees')."""
    events, per = [], collections.defaultdict(collections.Counter)
    ids, inside, skip, addr = {}, False, False, 0
    for line in open(profile):
        line = line.rstrip("\n")
        if line.startswith("events:"):
            events = line.split()[1:]
        elif line.startswith(("fn=", "cfn=")):
            # A function is named in full once, then by its "(id)" alone.
            m = re.match(r"c?fn=\((\d+)\)(?: (.*))?", line)
            if m.group(2):
                ids[m.group(1)] = m.group(2)
            if line.startswith("fn="):
                inside = function in ids.get(m.group(1), "")
        elif inside and line.startswith("calls="):
            skip = True  # the next cost line is the call's inclusive cost
        elif inside and line[:1] in ("+", "-", "*", "0"):
            fields = line.split()
            step = fields[0]
            addr = addr if step == "*" else addr + int(step, 0) if step[0] in "+-" else int(step, 0)
            if skip:
                skip = False
                continue
            for name, value in zip(events, fields[2:]):
                if value != "*":
                    per[name][addr] += int(value)
    return per


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("profile")
    ap.add_argument("binary")
    ap.add_argument("function", help="part of the function's (mangled or demangled) name")
    ap.add_argument("event", nargs="?", default="Ir")
    ap.add_argument("--top", type=int, default=15)
    ap.add_argument("--context", type=int, default=3, help="instructions shown before each")
    ap.add_argument("--count", action="append", default=[], metavar="REGEX", help="runs of matching instructions")
    ap.add_argument("--runs", action="store_true", help="instructions grouped by how often each ran")
    args = ap.parse_args()
    per = costs(args.profile, args.function)
    if not per["Ir"]:
        raise SystemExit(f"no instructions of a function named like {args.function!r} in {args.profile}")
    lo, hi = min(per["Ir"]), max(per["Ir"]) + 16
    dump = subprocess.run(
        ["objdump", "-d", "--no-show-raw-insn", "-M", "intel", f"--start-address={lo:#x}", f"--stop-address={hi:#x}",
         args.binary], capture_output=True, text=True, check=True).stdout
    code = [(int(m.group(1), 16), m.group(2)) for m in re.finditer(r"^\s*([0-9a-f]+):\s*(.*)$", dump, re.M)]
    if args.count or args.runs:
        visits(per["Ir"], dict(code), args.count, args.runs)
        return
    at = {a: i for i, (a, _) in enumerate(code)}
    print(f"{args.event:>10} {'Ir':>10}  (total {sum(per[args.event].values())} {args.event}, {sum(per['Ir'].values())} Ir)")
    for addr, value in per[args.event].most_common(args.top):
        i = at.get(addr)
        if i is None:
            continue
        for a, text in code[max(0, i - args.context):i]:
            print(f"{'':22}{a:x}  {text[:80]}")
        print(f"{value:10d} {per['Ir'][addr]:10d}  {addr:x}  {code[i][1][:80]}")


def visits(ran, text, patterns, runs):
    """Print the `--count` and `--runs` views of `ran` (address -> times run)."""
    print(f"{sum(ran.values())} instructions run")
    for pattern in patterns:
        total = sum(n for addr, n in ran.items() if re.search(pattern, text.get(addr, "")))
        print(f"{total:10d}  runs of instructions matching {pattern!r}")
    if runs:
        groups = collections.Counter(ran.values())
        print(f"{'runs':>10} {'instructions':>12} {'total':>10}")
        for n, k in sorted(groups.items(), key=lambda g: -g[0] * g[1])[:25]:
            print(f"{n:10d} {k:12d} {n * k:10d}")


if __name__ == "__main__":
    main()
