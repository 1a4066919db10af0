#!/usr/bin/python3
"""PyTorch reference for the discriminator, for privflock's comparison tests.

Builds the reference network (proroklab/private_flocking model.py: Conv2d 3x3,
BatchNorm2d, ReLU, MaxPool2d 3x3 s1 p1, Dropout, Linear, ReLU, Linear) with
torch.nn, loads weights from a privflock weights file or a PyTorch state_dict
(.pt), and either

  forward --weights W --windows X.npy --out-logits L.npy [--train-mode]
      writes the logits (S x N) in eval mode (or training mode, dropout off),
  train --weights W --windows X.npy --labels Y.npy --out-weights OUT
        [--epochs E] [--batch B] [--lr] [--momentum] [--weight-decay] [--grad-clip]
        [--out-logits L.npy]
      trains E epochs with the reference loop (no shuffling, dropout off:
      logits -> CrossEntropyLoss -> backward -> clip_grad_norm_ -> SGD step),
      prints one JSON line per epoch, writes the weights in privflock's format
      and optionally the eval-mode logits after training.

Needs Debian's python3-torch (hence /usr/bin/python3). Single-threaded.
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import weights_format  # noqa: E402


def build(header):
    import torch.nn as nn
    n, c, ch, hidden = header

    class Network(nn.Module):
        def __init__(self):
            super().__init__()
            self.feature = nn.Sequential(
                nn.Conv2d(c, ch, kernel_size=3, stride=1, padding=1),
                nn.BatchNorm2d(ch),
                nn.ReLU(inplace=True),
                nn.MaxPool2d(kernel_size=3, stride=1, padding=1))
            self.classifier = nn.Sequential(
                nn.Dropout(p=0.0), nn.Linear(n * 3 * ch, hidden), nn.ReLU(), nn.Linear(hidden, n))

        def forward(self, x):
            x = self.feature(x)
            return self.classifier(x.view(x.size(0), -1))

    return Network()


def load(path):
    import torch
    if path.endswith(".pt"):
        sd = torch.load(path, map_location="cpu")
        header, tensors = weights_format.from_state_dict(sd)
    else:
        header, tensors = weights_format.read_weights(path)
    net = build(header)
    net.load_state_dict(weights_format.to_state_dict(tensors), strict=True)
    return header, net


def export(net):
    sd = net.state_dict()
    out = {}
    for ours, theirs in weights_format.TORCH_NAMES.items():
        a = sd[theirs].detach().cpu().numpy()
        out[ours] = a.astype(np.int64 if ours == "bn.num_batches_tracked" else np.float32)
    return out


def main():
    import torch
    torch.set_num_threads(1)
    p = argparse.ArgumentParser()
    p.add_argument("command", choices=["forward", "train"])
    p.add_argument("--weights", required=True)
    p.add_argument("--windows", required=True)
    p.add_argument("--labels")
    p.add_argument("--out-logits")
    p.add_argument("--out-weights")
    p.add_argument("--train-mode", action="store_true")
    p.add_argument("--epochs", type=int, default=1)
    p.add_argument("--batch", type=int, default=64)
    p.add_argument("--lr", type=float, default=0.025)
    p.add_argument("--momentum", type=float, default=0.9)
    p.add_argument("--weight-decay", type=float, default=3e-4)
    p.add_argument("--grad-clip", type=float, default=5.0)
    a = p.parse_args()

    header, net = load(a.weights)
    x = torch.from_numpy(np.load(a.windows).astype(np.float32))
    if a.command == "forward":
        net.train(a.train_mode)
        with torch.no_grad():
            z = net(x)
        np.save(a.out_logits, z.numpy().astype(np.float32))
        return 0

    y = torch.from_numpy(np.load(a.labels).astype(np.int64))
    criterion = torch.nn.CrossEntropyLoss()
    opt = torch.optim.SGD(net.parameters(), lr=a.lr, momentum=a.momentum, weight_decay=a.weight_decay)
    for epoch in range(a.epochs):
        net.train()
        total, correct = 0.0, 0
        for start in range(0, x.shape[0], a.batch):
            xb, yb = x[start:start + a.batch], y[start:start + a.batch]
            logits = net(xb)
            loss = criterion(logits, yb)
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(net.parameters(), a.grad_clip)
            opt.step()
            total += loss.item() * xb.shape[0]
            correct += int((logits.argmax(1) == yb).sum())
        print(json.dumps({"epoch": epoch, "loss": total / x.shape[0], "accuracy": correct / x.shape[0]}))
    weights_format.write_weights(a.out_weights, header, export(net))
    if a.out_logits:
        net.eval()
        with torch.no_grad():
            np.save(a.out_logits, net(x).numpy().astype(np.float32))
    return 0


if __name__ == "__main__":
    sys.exit(main())
