#!/usr/bin/python3
"""Convert a PyTorch state_dict of the reference discriminator
(proroklab/private_flocking model.py) into a privflock weights file.

    tools/import_torch_weights.py STATE_DICT.pt OUT.weights
    flock-import-torch-weights STATE_DICT.pt OUT.weights     (installed)

Needs Debian's python3-torch (hence /usr/bin/python3). Prints the shapes.
"""
import os
import sys

# weights_format.py is beside this file in the source tree; installed as
# PREFIX/bin/flock-import-torch-weights, it is in PREFIX/share/privflock/python.
_here = os.path.dirname(os.path.realpath(__file__))
for _d in (_here, os.path.join(_here, os.pardir, "share", "privflock", "python")):
    if os.path.isfile(os.path.join(_d, "weights_format.py")):
        sys.path.insert(0, os.path.normpath(_d))
        break
import weights_format  # noqa: E402


def main(argv):
    if len(argv) != 3:
        sys.stderr.write("usage: import_torch_weights.py STATE_DICT.pt OUT\n")
        return 2
    import torch
    sd = torch.load(argv[1], map_location="cpu")
    if hasattr(sd, "state_dict"):
        sd = sd.state_dict()
    header, tensors = weights_format.from_state_dict(sd)
    weights_format.write_weights(argv[2], header, tensors)
    n, c, ch, hidden = header
    print("wrote %s: N=%d C=%d channels=%d hidden=%d" % (argv[2], n, c, ch, hidden))
    for k in weights_format.ORDER:
        print("  %-24s %s" % (k, list(tensors[k].shape)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
