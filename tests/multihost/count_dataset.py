#!/usr/bin/env python3
"""Counts what a learner's dataset.log holds, per actor, and the tuples stored more than once.

Usage: count_dataset.py DATASET_LOG

Reads the version 2 record file of docs/SERVICE.md ("Dataset log format"): a 20-byte header
(`MIMICREC`, u32 version 2, u32 content, u32 crc32 of those 16 bytes), then frames of u32 sync
marker 0x9e37c5d1, u32 payload length, u32 crc32 of the payload, u32 crc32 of the previous 12
bytes, the payload: one DatasetRecord (proto/mimic.proto), a commit marker when it has no
transition. Every frame must be intact and follow the one before (a learner that stopped cleanly
leaves no torn tail); anything else exits 1 naming the offset.

Prints one line per actor id, then a total:
  actor=ID tuples=N batches=B duplicate_tuples=D
  total tuples=N markers=M duplicate_tuples=D
A tuple is (actor id, trial id, step); duplicate_tuples counts the records beyond the first of
each. No protobuf package is needed: the few fields read are decoded from the wire format.
"""
import struct
import sys
import zlib
from collections import defaultdict

SYNC = 0x9E37C5D1


def varint(b, i):
    result = shift = 0
    while True:
        if i >= len(b):
            raise ValueError("truncated varint")
        c = b[i]
        i += 1
        result |= (c & 0x7F) << shift
        shift += 7
        if c < 0x80:
            return result, i


def fields(b):
    """(field number, value) of a message: ints for varints, bytes for the rest."""
    i = 0
    while i < len(b):
        key, i = varint(b, i)
        number, wire = key >> 3, key & 7
        if wire == 0:
            value, i = varint(b, i)
        elif wire == 1:
            value, i = b[i:i + 8], i + 8
        elif wire == 2:
            n, i = varint(b, i)
            value, i = b[i:i + n], i + n
        elif wire == 5:
            value, i = b[i:i + 4], i + 4
        else:
            raise ValueError("wire type %d" % wire)
        if i > len(b):
            raise ValueError("truncated field %d" % number)
        yield number, value


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    path = sys.argv[1]
    data = open(path, "rb").read()
    if len(data) < 20 or data[:8] != b"MIMICREC":
        sys.exit("%s: not a record file" % path)
    version, = struct.unpack_from("<I", data, 8)
    if version != 2 or zlib.crc32(data[:16]) != struct.unpack_from("<I", data, 16)[0]:
        sys.exit("%s: header: version %d or its checksum is not what a version 2 file has" %
                 (path, version))
    tuples = defaultdict(int)
    batches = defaultdict(set)
    seen = defaultdict(int)
    markers = 0
    off = 20
    while off < len(data):
        if off + 16 > len(data):
            sys.exit("%s: %d bytes of a frame header at offset %d" % (path, len(data) - off, off))
        sync, length, crc, header_crc = struct.unpack_from("<IIII", data, off)
        if sync != SYNC or zlib.crc32(data[off:off + 12]) != header_crc:
            sys.exit("%s: no intact frame header at offset %d" % (path, off))
        payload = data[off + 16:off + 16 + length]
        if len(payload) != length or zlib.crc32(payload) != crc:
            sys.exit("%s: frame at offset %d: payload torn or its checksum wrong" % (path, off))
        off += 16 + length
        transition = sequence = None
        for number, value in fields(payload):
            if number == 2:
                transition = value
            elif number == 3:
                sequence = value
        if transition is None:
            markers += 1
            continue
        actor = trial = step = 0
        for number, value in fields(transition):
            if number == 6:
                actor = value
            elif number == 7:
                trial = value
            elif number == 8:
                step = value
        tuples[actor] += 1
        batches[actor].add(sequence)
        seen[(actor, trial, step)] += 1
    duplicates = defaultdict(int)
    for (actor, _, _), n in seen.items():
        duplicates[actor] += n - 1
    for actor in sorted(tuples):
        print("actor=%d tuples=%d batches=%d duplicate_tuples=%d" %
              (actor, tuples[actor], len(batches[actor]), duplicates[actor]))
    print("total tuples=%d markers=%d duplicate_tuples=%d" %
          (sum(tuples.values()), markers, sum(duplicates.values())))


if __name__ == "__main__":
    main()
