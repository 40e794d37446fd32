#!/usr/bin/env python3
"""Writes the binary seed inputs of tests/fuzz/corpus (the text ones are plain files there).

Usage: tests/fuzz/make_seeds.py   (from anywhere; deterministic)

- dataset/: small dataset files in obspace's container format (labelled, unlabelled, paper),
  each prefixed with the fuzz target's mode byte (1: the target re-checksums the file).
- model/: the shipped sensor family model, prefixed likewise (and once raw).
- generators/: point sets for every generator index (fuzz_generators.cpp's input layout).
"""
import json
import math
import pathlib
import random
import struct

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
CORPUS = HERE / "corpus"


def fnv1a(data: bytes) -> int:
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def container(magic: bytes, header: dict, sections: list) -> bytes:
    text = json.dumps(header).encode()
    out = magic + struct.pack("<I", 1) + struct.pack("<Q", len(text)) + text
    out += struct.pack("<Q", len(sections))
    for s in sections:
        out += struct.pack("<Q", len(s)) + s
    return out + struct.pack("<Q", fnv1a(out))


def points(rng, n, sx=1.0, sy=0.5):
    return b"".join(struct.pack("<dd", rng.gauss(0, sx), rng.gauss(0, sy)) for _ in range(n))


def dataset(rng, labelled: bool, protocol: str) -> bytes:
    alphas = [0.8, 0.9]
    header = {"family": "sensor", "protocol": protocol, "seed": 1, "alphas": alphas,
              "command": "tests/fuzz/make_seeds.py", "train": [], "validation": []}
    sections = []
    for key, count in (("train", 2), ("validation", 1)):
        for _ in range(count):
            labels = [1, 1] if labelled and key == "train" else []
            header[key].append({"pool": 40, "truth": 30, "labels": labels, "description": key})
            sections += [points(rng, 40), points(rng, 30),
                         b"".join(struct.pack("<8d", -1, -1, 1, -1, 1, 1, -1, 1) for _ in labels)]
    return container(b"OBSPDSET", header, sections)


def generator_seed(method: int, alpha: float, scale: int, offset: int, raw: bool, pts) -> bytes:
    a = int(alpha * 65536) & 0xFFFF
    out = bytes([method, a & 0xFF, a >> 8, scale, offset, 1 if raw else 0])
    for x, y in pts:
        out += struct.pack("<dd", x, y) if raw else struct.pack("<hh", x, y)
    return out


def main():
    rng = random.Random(1)
    for name, data in (("labelled", dataset(rng, True, "family")),
                       ("unlabelled", dataset(rng, False, "family")),
                       ("paper", dataset(rng, True, "paper"))):
        (CORPUS / "dataset" / f"{name}.bin").write_bytes(b"\x01" + data)
    (CORPUS / "dataset" / "raw_labelled.bin").write_bytes(b"\x00" + dataset(rng, True, "family"))
    model = (ROOT / "scenarios" / "models" / "sensor_family.obsnn").read_bytes()
    (CORPUS / "model" / "sensor_family.bin").write_bytes(b"\x01" + model)
    (CORPUS / "model" / "sensor_family_raw.bin").write_bytes(b"\x00" + model)
    for m in range(10):
        lattice = [(int(rng.gauss(0, 300)), int(rng.gauss(0, 100))) for _ in range(100)]
        (CORPUS / "generators" / f"lattice_{m}.bin").write_bytes(
            generator_seed(m, 0.9, 10, 0, False, lattice))
        ring = [(int(1000 * math.cos(k)), int(1000 * math.sin(k))) for k in range(60)]
        (CORPUS / "generators" / f"ring_offset_{m}.bin").write_bytes(
            generator_seed(m, 0.95, 9, 200, False, ring * 2))
        dup = [(0, 0)] * 30 + [(1, 0), (0, 1), (1, 1)] * 20
        (CORPUS / "generators" / f"duplicates_{m}.bin").write_bytes(
            generator_seed(m, 0.5, 12, 0, False, dup))
        raw = [(rng.gauss(1e6, 1e-3), rng.gauss(-1e6, 1e-6)) for _ in range(80)]
        (CORPUS / "generators" / f"raw_{m}.bin").write_bytes(
            generator_seed(m, 0.999, 0, 0, True, raw))


if __name__ == "__main__":
    main()
