"""safetensors written by hand (8-byte header length, JSON header, raw little-endian F32
buffers), for the parity checks: no dependency on the safetensors package."""
import json
import struct


def save_safetensors(path, tensors):
    """The format by hand (8-byte header length, JSON header, raw little-endian buffers)."""
    header, blobs, offset = {}, [], 0
    for name, t in tensors.items():
        data = t.detach().contiguous().numpy().astype("<f4").tobytes()
        header[name] = {"dtype": "F32", "shape": list(t.shape), "data_offsets": [offset, offset + len(data)]}
        blobs.append(data)
        offset += len(data)
    raw = json.dumps(header).encode()
    raw += b" " * ((8 - len(raw) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(raw)))
        f.write(raw)
        for b in blobs:
            f.write(b)
