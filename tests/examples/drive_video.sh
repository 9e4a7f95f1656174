#!/usr/bin/env bash
# The racing simulator filmed from above (examples/torcs/film.hpp):
#   1. drive --video FILE.mp4 --frames DIR: the scripted driver's 60 steps on the oval give 61 pictures (the start
#      and every step) of 640x480, and an H.264 video of as many frames at 1/control_period = 25 per second; in a
#      picture, the red car lies at the centre;
#   2. train --env torcs --video-every N films evaluation episodes without changing the run (its episodes.csv and
#      eval.csv are those of the same run without it);
#   3. refused with status 2: --video over SCR (the car's position is the server's), an empty --video.
# Usage: drive_video.sh DRIVE_PROGRAM TRAIN_PROGRAM SCRATCH_DIR
set -euo pipefail
drive=$1
train=$2
dir=$3
rm -rf "$dir" && mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }

"$drive" --track oval --episode-steps 60 --out "$dir/drive" --video "$dir/oval.mp4" --frames "$dir/frames" \
  > "$dir/drive.log" 2>&1 || { cat "$dir/drive.log"; fail "drive --video failed"; }
[ "$(ls "$dir/frames" | wc -l)" = 61 ] || fail "$(ls "$dir/frames" | wc -l) frames, not 61"
probe=$(ffprobe -v error -count_frames -select_streams v:0 \
  -show_entries stream=codec_name,width,height,r_frame_rate,nb_read_frames -of csv=p=0 "$dir/oval.mp4")
[ "$probe" = "h264,640,480,25/1,61" ] || fail "ffprobe says '$probe', not h264,640,480,25/1,61"
/usr/bin/python3 - "$dir/frames/frame-00061.png" <<'PY'
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
at, idat = 8, b""
while at < len(data):
    length, kind = struct.unpack(">I4s", data[at:at + 8])
    body = data[at + 8:at + 8 + length]
    if kind == b"IHDR":
        width, height = struct.unpack(">II", body[:8])
    elif kind == b"IDAT":
        idat += body
    at += 12 + length
assert (width, height) == (640, 480), (width, height)
raw = zlib.decompress(idat)
stride = width * 3 + 1
xs, ys = [], []
for y in range(100, 380):  # below the caption, above the map
    row = raw[y * stride + 1:(y + 1) * stride]
    for x in range(0, 460):
        if tuple(row[3 * x:3 * x + 3]) == (220, 30, 30):
            xs.append(x)
            ys.append(y)
assert len(xs) > 50, f"too few car pixels: {len(xs)}"
cx, cy = sum(xs) / len(xs), sum(ys) / len(ys)
print(f"{len(xs)} car pixels around ({cx:.0f}, {cy:.0f})")
assert abs(cx - 320) < 6 and abs(cy - 240) < 6, "the car is not at the centre"
PY

run=(--env torcs:oval --algo ddpg --steps 1200 --evaluation.episodes 2 --evaluation.max_episode_steps 100
  --quiet --no-plot)
"$train" "${run[@]}" --out "$dir/plain" > "$dir/plain.log" 2>&1 || { cat "$dir/plain.log"; fail "train failed"; }
"$train" "${run[@]}" --video-every 600 --out "$dir/filmed" > "$dir/filmed.log" 2>&1 ||
  { cat "$dir/filmed.log"; fail "train --video-every failed"; }
for f in episodes.csv eval.csv; do
  cmp -s "$dir/plain/$f" "$dir/filmed/$f" || fail "--video-every changed $f"
done
videos=("$dir"/filmed/videos/step-*.mp4)
[ "${#videos[@]}" -ge 2 ] || fail "${#videos[@]} videos, not one after 600 steps and one at the end"
[ -e "$dir/filmed/videos/step-1200.mp4" ] || fail "no video at the end (step-1200.mp4)"
for video in "${videos[@]}"; do
  probe=$(ffprobe -v error -select_streams v:0 -show_entries stream=codec_name,width,height,r_frame_rate \
    -of csv=p=0 "$video")
  [ "$probe" = "h264,640,480,25/1" ] || fail "$video: ffprobe says '$probe'"
done

status=0
"$drive" --scr 127.0.0.1:3001 --video "$dir/scr.mp4" > "$dir/scr.log" 2>&1 || status=$?
[ "$status" = 2 ] && grep -q "over SCR the car's position is the server's" "$dir/scr.log" ||
  { cat "$dir/scr.log"; fail "--video over SCR was not refused"; }
status=0
"$drive" --track oval --video "" > "$dir/empty.log" 2>&1 || status=$?
[ "$status" = 2 ] && grep -q -- "--video" "$dir/empty.log" ||
  { cat "$dir/empty.log"; fail "an empty --video was not refused"; }
echo "drive --video and --frames, train --video-every on the racing simulator: OK"
