#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Trains curio's generic feature network and exports it to ONNX.

The paper pairs frozen VGG16 features, learned on ImageNet, with one MLP per attribute
concept. curio has no ImageNet, so its stand-in is learned without labels: a small
convolutional auto-encoder that reconstructs square box crops (`curio-vision crops`) of
a training split that no evaluation uses. Nothing in it is designed around the renderer's
colours, materials or shapes: the only objective is to reproduce the pixels, and every crop
is shown with its colour channels in a random order and at a random brightness, so the code
must describe any colour, not the renderer's palette. The encoder's bottleneck (its width is
the one knob, chosen on validation by experiments/sweeps/cnn_width_val.yaml) is the
feature vector; each dimension is standardised with the training crops' own mean and
spread, folded into the exported network, so curio reads it as it is.

    scripts/vision/train_generic_cnn.py --crops CROPS.bin --width 16 --out experiments/models/cnn_w16.onnx

Writes OUT and OUT.json (the recipe: arguments, data, losses, sha256 of the ONNX file).
Runs on the CPU with one thread, so the same arguments give the same bytes.
"""
import argparse
import hashlib
import json
import os
import sys
import time

import numpy as np
import torch
from torch import nn

MAGIC = b"CURIOCROPS1\n"


def read_crops(path):
    with open(path, "rb") as f:
        data = f.read()
    if not data.startswith(MAGIC):
        sys.exit(f"{path}: not a curio crops file (curio-vision crops writes them)")
    eol = data.index(b"\n", len(MAGIC))
    header = json.loads(data[len(MAGIC):eol])
    n, s = header["count"], header["size"]
    pixels = np.frombuffer(data, dtype=np.uint8, offset=eol + 1)
    if pixels.size != n * s * s * 3:
        sys.exit(f"{path}: holds {pixels.size} bytes of pixels, header says {n} x {s} x {s} x 3")
    crops = pixels.reshape(n, s, s, 3).transpose(0, 3, 1, 2).astype(np.float32) / 255.0
    return header, crops, hashlib.sha256(data).hexdigest()


class Encoder(nn.Module):
    def __init__(self, size, width):
        super().__init__()
        self.body = nn.Sequential(
            nn.Conv2d(3, 16, 4, stride=2, padding=1), nn.ReLU(),    # size / 2
            nn.Conv2d(16, 32, 4, stride=2, padding=1), nn.ReLU(),   # size / 4
            nn.Conv2d(32, 64, 4, stride=2, padding=1), nn.ReLU(),   # size / 8
            nn.Flatten(),
            nn.Linear(64 * (size // 8) ** 2, width))

    def forward(self, x):
        return self.body(x)


class Decoder(nn.Module):
    def __init__(self, size, width):
        super().__init__()
        self.side = size // 8
        self.fc = nn.Sequential(nn.Linear(width, 64 * self.side ** 2), nn.ReLU())
        self.body = nn.Sequential(
            nn.ConvTranspose2d(64, 32, 4, stride=2, padding=1), nn.ReLU(),
            nn.ConvTranspose2d(32, 16, 4, stride=2, padding=1), nn.ReLU(),
            nn.ConvTranspose2d(16, 3, 4, stride=2, padding=1), nn.Sigmoid())

    def forward(self, z):
        return self.body(self.fc(z).view(-1, 64, self.side, self.side))


class Standardised(nn.Module):
    """The encoder followed by a fixed affine map to zero mean and unit spread."""

    def __init__(self, encoder, mean, std):
        super().__init__()
        self.encoder = encoder
        self.register_buffer("mean", torch.from_numpy(mean))
        self.register_buffer("inv_std", torch.from_numpy(1.0 / std))

    def forward(self, x):
        return (self.encoder(x) - self.mean) * self.inv_std


def augment(batch, gen):
    """A random channel order and brightness per crop, and a random left-right flip."""
    n = batch.shape[0]
    perms = torch.stack([torch.randperm(3, generator=gen) for _ in range(n)])
    out = torch.gather(batch, 1, perms[:, :, None, None].expand_as(batch))
    scale = 0.75 + 0.5 * torch.rand(n, 1, 1, 1, generator=gen)
    out = (out * scale).clamp(0.0, 1.0)
    flip = torch.rand(n, generator=gen) < 0.5
    out[flip] = out[flip].flip(3)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--crops", required=True, help="curio-vision crops file (training split)")
    ap.add_argument("--width", type=int, required=True, help="feature width (bottleneck)")
    ap.add_argument("--out", required=True, help="ONNX file to write")
    ap.add_argument("--epochs", type=int, default=30)
    ap.add_argument("--batch", type=int, default=128)
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--seed", type=int, default=2018)
    args = ap.parse_args()
    if not 1 <= args.width <= 1024:
        sys.exit("--width: expected 1..1024")

    torch.set_num_threads(1)
    torch.manual_seed(args.seed)
    torch.use_deterministic_algorithms(True)
    header, crops, crops_sha = read_crops(args.crops)
    size = header["size"]
    if size % 8:
        sys.exit(f"{args.crops}: crop size {size} is not a multiple of 8")
    x = torch.from_numpy(crops)
    enc, dec = Encoder(size, args.width), Decoder(size, args.width)
    opt = torch.optim.Adam(list(enc.parameters()) + list(dec.parameters()), lr=args.lr)
    gen = torch.Generator().manual_seed(args.seed)
    losses = []
    start = time.time()
    for epoch in range(args.epochs):
        order = torch.randperm(len(x), generator=gen)
        total = 0.0
        for i in range(0, len(x), args.batch):
            target = augment(x[order[i:i + args.batch]], gen)
            loss = nn.functional.mse_loss(dec(enc(target)), target)
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += loss.item() * len(target)
        losses.append(total / len(x))
        print(f"epoch {epoch + 1}/{args.epochs}: reconstruction mse {losses[-1]:.5f} "
              f"({time.time() - start:.0f} s)", flush=True)

    enc.eval()
    with torch.no_grad():
        z = torch.cat([enc(x[i:i + 512]) for i in range(0, len(x), 512)]).numpy()
    mean = z.mean(0).astype(np.float32)
    std = np.maximum(z.std(0), 1e-6).astype(np.float32)
    model = Standardised(enc, mean, std).eval()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    tmp = args.out + ".tmp"
    torch.onnx.export(model, torch.zeros(1, 3, size, size), tmp, opset_version=11,
                      input_names=["crops"], output_names=["features"],
                      dynamic_axes={"crops": {0: "n"}, "features": {0: "n"}})
    os.replace(tmp, args.out)
    with open(args.out, "rb") as f:
        sha = hashlib.sha256(f.read()).hexdigest()
    recipe = {
        "what": "curio generic feature network: encoder of a convolutional auto-encoder "
                "trained without labels on square box crops, standardised",
        "command": "scripts/vision/make_generic_cnns.sh " + str(args.width) +
                   " (scripts/vision/train_generic_cnn.py --crops " + os.path.basename(args.crops) +
                   f" --width {args.width} --epochs {args.epochs} --out cnn_w{args.width}.onnx)",
        "width": args.width, "input_size": size, "epochs": args.epochs, "batch": args.batch,
        "lr": args.lr, "seed": args.seed, "augmentation": "channel order, brightness 0.75-1.25, flip",
        "crops": {"file": os.path.basename(args.crops), "sha256": crops_sha, "count": header["count"],
                  "datasets": header["datasets"]},
        "reconstruction_mse": [round(v, 6) for v in losses],
        "torch": torch.__version__, "seconds": round(time.time() - start, 1),
        "onnx_sha256": sha,
    }
    with open(args.out + ".json", "w") as f:
        json.dump(recipe, f, indent=1)
        f.write("\n")
    print(f"wrote {args.out} (sha256 {sha})")


if __name__ == "__main__":
    main()
