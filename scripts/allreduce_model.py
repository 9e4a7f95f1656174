#!/usr/bin/python3
"""The alpha-beta model of data-parallel training's gradient averages (docs/distributed.md).

A ring allreduce of n bytes over p ranks takes T(p, n) = 2 (p - 1) alpha + 2 (p - 1) / p * n * beta: a
reduce-scatter and an allgather of p - 1 steps each, every step one message of n / p bytes (alpha: the latency
of one message, beta: seconds per byte of the link). An update averages two buffers (the critic's and the
actor's gradients), so it pays T twice. With a step (env step plus its share of an update) of t seconds alone,
a rank's parallel efficiency is t / (t + u * (T(p, critic) + T(p, actor))), u updates per env step.

    scripts/allreduce_model.py                       # the tables of docs/distributed.md
    scripts/allreduce_model.py --step-us 96.8 2540 --updates-per-step 1

Every input is a flag; the defaults are the measured sizes and times that docs/distributed.md gives.
"""

import argparse

# Gradient floats (actor, critic) of MAPG/DDPG's default networks, M = 1 (bench/allreduce_bench prints them).
NETWORKS = {
    "64-64": {"shape": "(17, 6)", "floats": (5702, 5761)},
    "256-256": {"shape": "(17, 6)", "floats": (71942, 72193)},
}
# (name, alpha seconds, beta seconds per byte): 10 Gb/s Ethernet over TCP, 100 Gb/s with RDMA.
LINKS = [("10 Gb/s", 20e-6, 8 / 10e9), ("100 Gb/s", 2e-6, 8 / 100e9)]
RANKS = [2, 8, 64, 512]


def ring_allreduce_seconds(ranks, size_bytes, alpha, beta):
    if ranks == 1:
        return 0.0
    return 2 * (ranks - 1) * alpha + 2 * (ranks - 1) / ranks * size_bytes * beta


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--step-us", type=float, nargs=2, metavar=("SMALL", "WIDE"), default=(None, None),
                        help="one env step with its share of an update, alone, in microseconds, for 64-64 and "
                             "256-256 (required)")
    parser.add_argument("--updates-per-step", type=float, default=1.0,
                        help="updates per env step (ddpg_paper: 1; baselines2018: 0.5)")
    args = parser.parse_args()
    if None in args.step_us:
        parser.error("--step-us SMALL WIDE is required (docs/distributed.md gives the measured values)")
    steps = dict(zip(NETWORKS, args.step_us))

    print(f"ring allreduce, {args.updates_per_step:g} updates per env step; efficiency at p ranks "
          f"(allreduce time per update in brackets)")
    print("| network | step alone | link | " + " | ".join(f"{p} ranks" for p in RANKS) + " |")
    print("|---" * (3 + len(RANKS)) + "|")
    for name, net in NETWORKS.items():
        step = steps[name] * 1e-6
        for link, alpha, beta in LINKS:
            cells = []
            for p in RANKS:
                per_update = sum(ring_allreduce_seconds(p, 4 * n, alpha, beta) for n in net["floats"])
                efficiency = step / (step + args.updates_per_step * per_update)
                cells.append(f"{100 * efficiency:.0f} % ({per_update * 1e6:,.0f} µs)")
            print(f"| {name} {net['shape']} | {steps[name]:g} µs | {link} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
