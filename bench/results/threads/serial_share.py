#!/usr/bin/python3
"""Where a one-thread fit spends its time: inside the work that `--threads N` splits, or not.

Reads the samples of `perf record --call-graph dwarf` on `sddt fit ... --threads 1` as
`perf script -F tid,ip,sym,dso` prints them (one blank-line-separated stack per sample) and
prints the share of samples

  * inside sddt::internal::RunOnPassWorkers (the INN's batched passes, split into chunks);
  * in HausdorffProblem::CycleDistances outside it (with one thread the distance queries run on
    the calling thread directly; with two they are split too);
  * everywhere else (serial at any thread count): NLopt's share (any frame in libnlopt, its
    own code and what it calls), then the rest by the library of the sampled function (the
    innermost frame that is not inlined) and the innermost sddt function on the stack.

The last line is Amdahl's bound on two threads: 1 / (serial + parallel / 2).

  perf record -F 1000 --call-graph dwarf,32768 -o fit.data build/sddt fit SHAPE.csv --threads 1 ...
  perf script -i fit.data -F tid,ip,sym,dso > fit.txt
  bench/results/threads/serial_share.py fit.txt
"""
import collections
import re
import sys


def innermost_sddt(frames):
    for frame in frames:
        if 'sddt::' in frame:
            name = frame.split(' ', 1)[1] if ' ' in frame else frame
            name = re.sub(r'\s*\(/.*$', '', name).replace('(anonymous namespace)::', '')
            return re.sub(r'\(.*', '(..)', name)[:80]
    return '(start-up, no sddt frame)'


def library(frames):
    for frame in frames:
        match = re.search(r'\(([^()]*)\)\s*$', frame)
        if match and match.group(1) != 'inlined':
            return match.group(1).split('/')[-1]
    return '?'


def main():
    if len(sys.argv) != 2:
        sys.exit('usage: serial_share.py PERF_SCRIPT_OUTPUT')
    with open(sys.argv[1]) as f:
        stacks = f.read().split('\n\n')
    total = in_passes = in_queries = in_nlopt = 0
    serial = collections.Counter()
    for stack in stacks:
        lines = [line.strip() for line in stack.strip().split('\n') if line.strip()]
        if len(lines) < 2:
            continue
        frames = lines[1:]  # lines[0] is the thread id
        total += 1
        if any('RunOnPassWorkers' in frame for frame in frames):
            in_passes += 1
        elif any('HausdorffProblem::CycleDistances' in frame for frame in frames):
            in_queries += 1
        elif any('libnlopt' in frame for frame in frames):
            in_nlopt += 1
        else:
            serial[(library(frames), innermost_sddt(frames))] += 1
    if total == 0:
        sys.exit(f'{sys.argv[1]}: no samples (expected perf script -F tid,ip,sym,dso output)')
    parallel = (in_passes + in_queries) / total
    print(f'{total} samples')
    print(f'{100 * in_passes / total:5.1f} %  inside RunOnPassWorkers (the INN passes)')
    print(f'{100 * in_queries / total:5.1f} %  distance queries split at --threads >= 2')
    print(f'{100 * (1 - parallel):5.1f} %  serial:')
    print(f'        {100 * in_nlopt / total:5.1f} %  NLopt (its L-BFGS and what it calls)')
    print('        the largest of the rest:')
    for (lib, name), count in serial.most_common(12):
        print(f'        {100 * count / total:5.1f} %  {lib:28s} {name}')
    print(f'Amdahl bound on 2 threads: {1 / ((1 - parallel) + parallel / 2):.2f} x')


if __name__ == '__main__':
    main()
