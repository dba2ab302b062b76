#!/usr/bin/env python3
"""Decodes a recording's viewer channels with Foxglove's own protobuf schemas (as the
file carries them; `mcap-protobuf-support` from PyPI) and draws a contact sheet: for a
few moments of the run, the colour, depth and instance images with the object boxes
and labels of /camera/objects, and a plot of each pair's c and of the joint states.

    viewer_sheet.py FILE.mcap OUT.png
"""
import json
import sys

import numpy as np
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from PIL import Image, ImageDraw


def main():
    path, out = sys.argv[1], sys.argv[2]
    reader = make_reader(open(path, "rb"), decoder_factories=[DecoderFactory()])
    images, boxes, c, joints = {}, {}, {}, []
    for schema, channel, message, decoded in reader.iter_decoded_messages(
        topics=["/camera/rgb", "/camera/depth", "/camera/instance", "/camera/objects", "/joints/state"]
    ):
        t = message.log_time
        if channel.topic == "/camera/objects":
            boxes[t] = decoded
        elif channel.topic == "/joints/state":
            joints.append((t, [j.position for j in decoded.joints]))
        else:
            images.setdefault(t, {})[channel.topic] = decoded
    for schema, channel, message in reader.iter_messages():
        if channel.topic.startswith("/explain/c/"):
            c.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)["c"]))
    times = sorted(t for t, v in images.items() if len(v) == 3)
    picks = [times[int(k * (len(times) - 1) / 5)] for k in range(6)]
    scale, side = 3, images[picks[0]]["/camera/rgb"].width
    sheet = Image.new("RGB", (6 * side * scale, 3 * side * scale + 240), "white")
    for col, t in enumerate(picks):
        im = images[t]
        rgb = np.frombuffer(im["/camera/rgb"].data, np.uint8).reshape(side, side, 3)
        depth = np.frombuffer(im["/camera/depth"].data, "<f4").reshape(side, side)
        d = np.clip((depth - depth[depth > 0].min()) / max(np.ptp(depth[depth > 0]), 1e-6), 0, 1) if (depth > 0).any() else depth
        mask = np.frombuffer(im["/camera/instance"].data, np.uint8).reshape(side, side)
        tiles = [Image.fromarray(rgb), Image.fromarray((255 * (1 - d)).astype(np.uint8)).convert("RGB"),
                 Image.fromarray(mask).convert("RGB")]
        for row, tile in enumerate(tiles):
            tile = tile.resize((side * scale, side * scale), Image.NEAREST)
            draw = ImageDraw.Draw(tile)
            if t in boxes:
                for p in boxes[t].points:
                    xy = [(q.x * scale, q.y * scale) for q in p.points]
                    draw.polygon(xy, outline=(255, 230, 30))
                for tx in boxes[t].texts:
                    draw.text((tx.position.x * scale + 2, tx.position.y * scale + 2), tx.text, fill=(255, 230, 30))
            if row == 0:
                draw.text((2, side * scale - 12), f"t = {t / 1e9:.2f} s", fill=(255, 255, 255))
            sheet.paste(tile, (col * side * scale, row * side * scale))
    # c per pair and the joint positions over the run.
    draw = ImageDraw.Draw(sheet)
    top, h, w = 3 * side * scale + 10, 100, sheet.width - 20
    t0 = min(joints[0][0], *(v[0][0] for v in c.values()))
    t1 = max(joints[-1][0], *(v[-1][0] for v in c.values()))
    x = lambda t: 10 + (t - t0) / max(t1 - t0, 1) * w
    colours = [(200, 40, 40), (40, 120, 200), (40, 160, 60), (160, 60, 160), (200, 130, 0), (0, 0, 0)]
    for k, (topic, series) in enumerate(sorted(c.items())):
        vals = np.array([v for _, v in series])
        lo, hi = vals.min(), vals.max()
        for g in range(vals.shape[1]):
            pts = [(x(t), top + h - (v[g] - lo) / max(hi - lo, 1e-6) * h) for t, v in series]
            draw.line(pts, fill=colours[(k * vals.shape[1] + g) % len(colours)], width=1)
        draw.text((12, top + 12 * k), f"{topic} (c per group)", fill=colours[(k * vals.shape[1]) % len(colours)])
    top2 = top + h + 20
    q = np.array([p for _, p in joints])
    lo, hi = q.min(), q.max()
    for j in range(q.shape[1]):
        pts = [(x(t), top2 + h - (p[j] - lo) / max(hi - lo, 1e-6) * h) for t, p in joints[::20]]
        draw.line(pts, fill=colours[j % len(colours)], width=1)
    draw.text((12, top2), "/joints/state: position per joint", fill=(0, 0, 0))
    sheet.save(out)
    print(f"{out}: {len(times)} frames, {len(c)} pairs, {len(joints)} joint states")


if __name__ == "__main__":
    main()
