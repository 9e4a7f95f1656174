#!/usr/bin/python3
"""A strip of frames side by side, for the docs: every K-th of the PNGs that `rollout --frames DIR` wrote.

    scripts/frame_strip.py FRAMES_DIR OUT.png [--count N] [--every K] [--first F]

It takes N frames (default 6), K steps apart (default 10), from frame F (default 1), each scaled to half size,
and writes them in one row to OUT.png with matplotlib (Debian's python3-matplotlib).
"""

import argparse
import os
import sys


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("frames", help="the directory of frame-NNNNN.png files")
    parser.add_argument("out", help="the strip's PNG file")
    parser.add_argument("--count", type=int, default=6)
    parser.add_argument("--every", type=int, default=10)
    parser.add_argument("--first", type=int, default=1)
    args = parser.parse_args()
    if args.count < 1 or args.every < 1 or args.first < 1:
        parser.error("--count, --every and --first must be at least 1")
    names = [f"frame-{args.first + i * args.every:05d}.png" for i in range(args.count)]
    missing = [n for n in names if not os.path.exists(os.path.join(args.frames, n))]
    if missing:
        sys.exit(f"frame_strip: {args.frames} has no {missing[0]} (it has {len(os.listdir(args.frames))} frames)")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image as image
    import matplotlib.pyplot as plt

    pictures = [image.imread(os.path.join(args.frames, n)) for n in names]
    height, width = pictures[0].shape[:2]
    figure = plt.figure(figsize=(args.count * width / 200, height / 200), dpi=100)
    for i, picture in enumerate(pictures):
        axes = figure.add_axes([i / args.count, 0, 1 / args.count, 1])
        axes.imshow(picture)
        axes.axis("off")
    figure.savefig(args.out, dpi=100)
    print(f"frame_strip: {args.out}: {', '.join(names)}")


if __name__ == "__main__":
    main()
