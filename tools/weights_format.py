"""Reader/writer for privflock's discriminator weights file (docs/weights-format.md).

Plain Python + NumPy, shared by import_torch_weights.py and torch_reference.py.
Tensors are returned and taken as a dict name -> numpy array, in file order.
"""
import struct
import zlib

import numpy as np

WEIGHTS_MAGIC = b"PFLKDISC"  # the CNN
SET_WEIGHTS_MAGIC = b"PFLKDSET"  # the set network: decode(data, magic=SET_WEIGHTS_MAGIC)
WEIGHTS_VERSION = 1
_DTYPES = {1: np.dtype("<f4"), 2: np.dtype("<i4"), 3: np.dtype("<i8")}
_CODES = {np.dtype("<f4"): 1, np.dtype("<i4"): 2, np.dtype("<i8"): 3}

# Our tensor name -> PyTorch state_dict key of the reference network
# (proroklab/private_flocking model.py: feature = Conv, BN, ReLU, MaxPool;
# classifier = Dropout, Linear, ReLU, Linear).
TORCH_NAMES = {
    "conv.weight": "feature.0.weight",
    "conv.bias": "feature.0.bias",
    "bn.weight": "feature.1.weight",
    "bn.bias": "feature.1.bias",
    "bn.running_mean": "feature.1.running_mean",
    "bn.running_var": "feature.1.running_var",
    "bn.num_batches_tracked": "feature.1.num_batches_tracked",
    "fc1.weight": "classifier.1.weight",
    "fc1.bias": "classifier.1.bias",
    "fc2.weight": "classifier.3.weight",
    "fc2.bias": "classifier.3.bias",
}
ORDER = ["conv.weight", "conv.bias", "bn.weight", "bn.bias", "bn.running_mean", "bn.running_var",
         "bn.num_batches_tracked", "fc1.weight", "fc1.bias", "fc2.weight", "fc2.bias"]


def encode(header, tensors, magic=WEIGHTS_MAGIC, version=WEIGHTS_VERSION):
    out = bytearray(magic)
    out += struct.pack("<II", version, len(header))
    for v in header:
        out += struct.pack("<q", int(v))
    out += struct.pack("<I", len(tensors))
    for name, arr in tensors.items():
        arr = np.array(arr, order="C")  # keeps 0-d arrays 0-d
        dt = arr.dtype.newbyteorder("<")
        if dt not in _CODES:
            raise ValueError("tensor %s has unsupported dtype %s" % (name, arr.dtype))
        arr = arr.astype(dt, copy=False)
        raw = name.encode("ascii")
        out += struct.pack("<H", len(raw)) + raw
        out += struct.pack("<BB", _CODES[dt], arr.ndim)
        for d in arr.shape:
            out += struct.pack("<q", d)
        payload = arr.tobytes()
        out += struct.pack("<Q", len(payload)) + payload
    out += struct.pack("<I", zlib.crc32(bytes(out)) & 0xFFFFFFFF)
    return bytes(out)


def decode(data, magic=WEIGHTS_MAGIC):
    if data[:8] != magic:
        raise ValueError("not a %r file" % magic)
    body, (crc,) = data[:-4], struct.unpack("<I", data[-4:])
    if zlib.crc32(body) & 0xFFFFFFFF != crc:
        raise ValueError("CRC mismatch")
    pos = 8
    version, m = struct.unpack_from("<II", body, pos)
    pos += 8
    header = list(struct.unpack_from("<%dq" % m, body, pos))
    pos += 8 * m
    (count,) = struct.unpack_from("<I", body, pos)
    pos += 4
    tensors = {}
    for _ in range(count):
        (n,) = struct.unpack_from("<H", body, pos)
        pos += 2
        name = body[pos:pos + n].decode("ascii")
        pos += n
        code, rank = struct.unpack_from("<BB", body, pos)
        pos += 2
        shape = struct.unpack_from("<%dq" % rank, body, pos)
        pos += 8 * rank
        (size,) = struct.unpack_from("<Q", body, pos)
        pos += 8
        tensors[name] = np.frombuffer(body[pos:pos + size], dtype=_DTYPES[code]).reshape(shape).copy()
        pos += size
    if pos != len(body):
        raise ValueError("trailing bytes")
    return version, header, tensors


def read_weights(path):
    with open(path, "rb") as f:
        version, header, tensors = decode(f.read())
    if version != WEIGHTS_VERSION:
        raise ValueError("%s: unsupported version %d" % (path, version))
    return header, tensors


def write_weights(path, header, tensors):
    with open(path, "wb") as f:
        f.write(encode(header, {k: tensors[k] for k in ORDER}))


def from_state_dict(sd):
    """(header [N, C, Ch, H], tensors) from a reference-network state_dict of tensors."""
    tensors = {}
    for ours, theirs in TORCH_NAMES.items():
        if theirs in sd:
            a = sd[theirs].detach().cpu().numpy()
            tensors[ours] = a.astype(np.int64 if ours == "bn.num_batches_tracked" else np.float32)
        elif ours == "bn.num_batches_tracked":
            tensors[ours] = np.array(0, dtype=np.int64)  # older PyTorch did not store it
        else:
            raise KeyError("state_dict lacks %s (for %s)" % (theirs, ours))
    extra = set(sd.keys()) - set(TORCH_NAMES.values())
    if extra:
        raise KeyError("state_dict has unexpected keys: %s" % sorted(extra))
    tensors["bn.num_batches_tracked"] = tensors["bn.num_batches_tracked"].reshape(())
    ch, c = tensors["conv.weight"].shape[:2]
    hidden = tensors["fc1.weight"].shape[0]
    n = tensors["fc2.weight"].shape[0]
    if tensors["fc1.weight"].shape[1] != ch * n * 3:
        raise ValueError("fc1.weight %s does not fit %d channels x %d robots x 3"
                         % (tensors["fc1.weight"].shape, ch, n))
    return [n, c, ch, hidden], tensors


def to_state_dict(tensors):
    import torch
    return {TORCH_NAMES[k]: torch.from_numpy(np.array(v)) for k, v in tensors.items()}
