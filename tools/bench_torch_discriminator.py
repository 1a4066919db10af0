#!/usr/bin/python3
"""PyTorch side of tests/bench/bench_discriminator.cpp: the reference network
(tools/torch_reference.py), one thread, one training epoch over 2,400 random
windows (N = 9, C = 11, batch 64, shuffled, dropout 0.5, SGD + clip as the
reference loop) and eval-mode inference on 24 windows. Prints JSON.
"""
import json
import os
import sys
import time

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import torch_reference  # noqa: E402


def main():
    torch.set_num_threads(1)
    torch.manual_seed(1)
    net = torch_reference.build([9, 11, 16, 512])
    net.classifier[0].p = 0.5
    x = torch.from_numpy(np.random.default_rng(1).normal(0, 3, (2400, 11, 9, 3)).astype(np.float32))
    y = torch.from_numpy(np.random.default_rng(2).integers(0, 9, 2400))
    opt = torch.optim.SGD(net.parameters(), lr=0.025, momentum=0.9, weight_decay=3e-4)
    ce = torch.nn.CrossEntropyLoss()

    def epoch():
        net.train()
        perm = torch.randperm(2400)
        for s in range(0, 2400, 64):
            idx = perm[s:s + 64]
            loss = ce(net(x[idx]), y[idx])
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(net.parameters(), 5.0)
            opt.step()

    epoch()
    times = []
    for _ in range(5):
        t = time.perf_counter()
        epoch()
        times.append(time.perf_counter() - t)
    net.eval()
    x24 = x[:24]
    with torch.no_grad():
        net(x24)
        t = time.perf_counter()
        reps = 200
        for _ in range(reps):
            net(x24)
        infer = (time.perf_counter() - t) / reps
    print(json.dumps({"torch": torch.__version__, "threads": torch.get_num_threads(),
                      "epoch_ms_median": 1e3 * sorted(times)[len(times) // 2],
                      "epoch_ms_min": 1e3 * min(times), "infer24_us": 1e6 * infer}))


if __name__ == "__main__":
    main()
