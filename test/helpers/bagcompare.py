"""Comparing the payloads of two bags (``from helpers.bagcompare import payloads, unpadded``).

Samples that crossed a process boundary arrive padded to a multiple of 4 bytes (Fast DDS's
transport; docs/decisions/runtime-wire-transport-padding.md): :func:`unpadded` cuts only that
padding off before a comparison with a bag recorded in one process.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

from rosbags.highlevel import AnyReader

MULTI_PUBLISHER = ('/diagnostics',)  # several nodes publish it: reports of one stamp interleave either way


def unpadded(samples: list[tuple[int, bytes]], like: list[tuple[int, bytes]]) -> list[tuple[int, bytes]]:
    """``samples`` cut to the lengths of ``like`` where only zero padding (< 4 bytes) is cut off."""
    out = []
    for (t, raw), (_, ref) in zip(samples, like, strict=False):
        extra = raw[len(ref):]
        out.append((t, raw[:len(ref)] if len(extra) < 4 and not any(extra) else raw))
    return out + samples[len(like):]


def payloads(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    """topic -> [(log time, CDR bytes)] in bag order (sorted for the multi-publisher topics)."""
    out: dict[str, list[tuple[int, bytes]]] = defaultdict(list)
    with AnyReader([bag]) as reader:
        for conn, t_ns, raw in reader.messages():
            out[conn.topic].append((t_ns, bytes(raw)))
    return {t: sorted(v) if t in MULTI_PUBLISHER else v for t, v in out.items()}


def same_payloads(got: Path, want: Path, *, processes: bool) -> list[str]:
    """The topics whose messages differ between the bags ``got`` and ``want`` (``processes``:
    ``got``'s crossed process boundaries), '(topics)' if the topic sets differ; [] if equal."""
    a, b = payloads(got), payloads(want)
    if sorted(a) != sorted(b):
        return [f'(topics {sorted(set(a) ^ set(b))})']
    return [t for t in b if (unpadded(a[t], b[t]) if processes else a[t]) != b[t]]
