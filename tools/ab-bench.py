#!/usr/bin/env python3
"""Two builds of glint on the same rays, in one sitting: `glint bench` of build A and
build B run by turns, ROUNDS times each, then per ray kind the median Mrays/s of each and
the median (and range) of B/A over the rounds, each round's A and B run back to back.

    python3 tools/ab-bench.py 9 /tmp/glint-before target/release/glint -- \\
        ../shared/data/meshes/sponza.obj --camera -14,2.5,0,10,5,0 --threads 1

A shared machine's speed drifts over minutes; a ratio of two runs a few seconds apart
drifts less than two medians taken over the whole sitting, and its range shows how far
to trust it. It stops with status 1 where the two builds' checksums differ: a change
that moves a hit is not a speed change.
"""
import re
import statistics
import subprocess
import sys

RATE = re.compile(r'^(\w[\w ]*\w)\s+([0-9.]+) Mrays/s')


def bench(binary, args):
    """One `glint bench`: its Mrays/s per ray kind, and its checksum lines."""
    run = subprocess.run([binary, 'bench', *args], capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f'{binary} bench failed ({run.returncode}):\n{run.stderr}')
    rates, sums = {}, []
    for line in run.stdout.splitlines():
        m = RATE.match(line)
        if m:
            rates[m.group(1)] = float(m.group(2))
        elif 'checksums:' in line:
            sums.append(line.strip())
    if not rates:
        sys.exit(f'{binary} bench printed no Mrays/s lines:\n{run.stdout}')
    return rates, sums


def main():
    argv = sys.argv[1:]
    if len(argv) < 4 or argv[3] != '--' or not argv[0].isdigit() or int(argv[0]) < 1:
        sys.exit(__doc__)
    rounds, a, b, args = int(argv[0]), argv[1], argv[2], argv[4:]
    runs_a, runs_b = [], []
    for r in range(rounds):
        # Alternate which build goes first, so neither always runs on a warmer machine.
        order = ((a, runs_a), (b, runs_b)) if r % 2 == 0 else ((b, runs_b), (a, runs_a))
        for binary, runs in order:
            runs.append(bench(binary, args))
    for _, sums in runs_a + runs_b:
        if sums != runs_a[0][1]:
            print('checksums differ:', *runs_a[0][1], *sums, sep='\n  ')
            sys.exit(1)
    print(f'{rounds} rounds; A = {a}, B = {b}')
    print(f'{"":20} {"A":>8} {"B":>8} {"B/A":>7}  (range of B/A)')
    for kind in runs_a[0][0]:
        ra = [rates[kind] for rates, _ in runs_a]
        rb = [rates[kind] for rates, _ in runs_b]
        ratio = [y / x for x, y in zip(ra, rb)]
        print(f'{kind:20} {statistics.median(ra):8.2f} {statistics.median(rb):8.2f} '
              f'{statistics.median(ratio):7.3f}  ({min(ratio):.3f}-{max(ratio):.3f})')


if __name__ == '__main__':
    main()
