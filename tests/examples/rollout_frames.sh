#!/usr/bin/env bash
# rollout --frames DIR draws every step headless (examples/mujoco/offscreen_renderer.hpp: MuJoCo's renderer on
# Mesa's EGL, no display): Hopper standing in its reference pose (zero actions, 5 steps) gives 5 PNGs of 640x480,
# not uniform, whose body pixels (neither the black sky nor the grey floor) lie around the picture's centre
# column, the camera tracking the torso; --video FILE.mp4 gives the same steps as an H.264 video (ffprobe: codec,
# size, 1/dt frames per second, frame count).
# train --video-every N films evaluation episodes while it trains (one after every N steps, one at the end) without
# changing the run: its episodes.csv and eval.csv are those of the same run without it.
# Usage: rollout_frames.sh ROLLOUT_PROGRAM SCRATCH_DIR TRAIN_PROGRAM
set -euo pipefail
rollout=$1
dir=$2
train=$3
rm -rf "$dir" && mkdir -p "$dir"
"$rollout" --env hopper --policy zero --episodes 1 --env.max_episode_steps 5 --env.reset_noise_scale 0 \
  --frames "$dir/frames" --out "$dir/rollout.csv" > "$dir/log.txt" 2>&1 || { cat "$dir/log.txt"; exit 1; }
/usr/bin/python3 - "$dir/frames" <<'PY'
import os, struct, sys, zlib
frames = sorted(os.listdir(sys.argv[1]))
assert frames == [f"frame-{i:05d}.png" for i in range(1, 6)], frames
def read_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    at, idat = 8, b""
    while at < len(data):
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        body = data[at + 8:at + 8 + length]
        assert zlib.crc32(kind + body) == struct.unpack(">I", data[at + 8 + length:at + 12 + length])[0], "bad CRC"
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert (depth, colour) == (8, 2), "not 8-bit RGB"
        elif kind == b"IDAT":
            idat += body
        at += 12 + length
    raw = zlib.decompress(idat)
    stride = width * 3 + 1
    return width, height, [raw[y * stride + 1:(y + 1) * stride] for y in range(height)]
width, height, rows = read_png(os.path.join(sys.argv[1], frames[-1]))
assert (width, height) == (640, 480), (width, height)
values = {v for row in rows[::16] for v in row[::48]}
assert len(values) > 10, f"a uniform picture ({len(values)} values)"
xs, ys = [], []
for y in range(40, height):  # below the text overlay
    row = rows[y]
    for x in range(0, width, 2):
        r, g, b = row[3 * x:3 * x + 3]
        if 30 < (r + g + b) / 3 < 100:
            xs.append(x)
            ys.append(y)
assert len(xs) > 2000, f"too few body pixels: {len(xs)}"
cx, cy = sum(xs) / len(xs), sum(ys) / len(ys)
print(f"{len(xs)} body pixels around ({cx:.0f}, {cy:.0f})")
assert abs(cx - width / 2) < 80, f"the body is not near the centre column: x = {cx:.0f}"
assert height * 0.15 < cy < height * 0.85, f"the body is not in the picture's middle: y = {cy:.0f}"
PY
# The same steps as an H.264 video through ffmpeg: 5 frames of 640x480 at 1/dt = 125 frames per second.
"$rollout" --env hopper --policy zero --episodes 1 --env.max_episode_steps 5 --env.reset_noise_scale 0 \
  --video "$dir/hopper.mp4" --out "$dir/video.csv" > "$dir/video.log" 2>&1 || { cat "$dir/video.log"; exit 1; }
probe=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=codec_name,width,height,r_frame_rate,nb_read_frames \
  -of csv=p=0 "$dir/hopper.mp4")
[ "$probe" = "h264,640,480,125/1,5" ] || { echo "FAIL: ffprobe says '$probe', not h264,640,480,125/1,5"; exit 1; }
# train --video-every: 3000 steps filmed every 1000.
run=(--env hopper --algo ddpg --steps 3000 --evaluation.episodes 2 --quiet --no-plot)
"$train" "${run[@]}" --out "$dir/plain" > "$dir/plain.log" 2>&1 || { cat "$dir/plain.log"; exit 1; }
"$train" "${run[@]}" --video-every 1000 --out "$dir/filmed" > "$dir/filmed.log" 2>&1 ||
  { cat "$dir/filmed.log"; exit 1; }
for f in episodes.csv eval.csv; do
  cmp -s "$dir/plain/$f" "$dir/filmed/$f" || { echo "FAIL: --video-every changed $f"; exit 1; }
done
videos=("$dir"/filmed/videos/step-*.mp4)
[ "${#videos[@]}" -ge 3 ] || { echo "FAIL: ${#videos[@]} videos, not one per 1000 steps and one at the end"; exit 1; }
[ -e "$dir/filmed/videos/step-3000.mp4" ] || { echo "FAIL: no video at the end (step-3000.mp4)"; exit 1; }
for video in "${videos[@]}"; do
  probe=$(ffprobe -v error -select_streams v:0 -show_entries stream=codec_name,width,height,r_frame_rate -of csv=p=0 "$video")
  [ "$probe" = "h264,640,480,125/1" ] || { echo "FAIL: $video: ffprobe says '$probe'"; exit 1; }
done
echo "rollout --frames and --video, train --video-every: OK"
