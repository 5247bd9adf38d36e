"""Run names: a run's bag directory is named after what was asked, and the name reads back.

A robot's run name (its ``RunSpec.run_name``) has fixed parts (e.g. the curve, the surface and
the duration of an octopod walk; a diamond's set and direction), the fields that differ from
their default as ``<name><token>`` (:func:`extras_text`, sorted by name), and closing words
(the mode, the loop). Values become tokens (:func:`name_token`): numbers in ``%.12g``, short
plain words as they are, anything else (expressions, paths, lists) as an 8-hex-digit
:func:`digest`. :func:`parse_extras` and :func:`parse_token` read them back: numbers to 12
significant digits, words exactly, free text as a :class:`Digest` (the value is not in the name,
but a candidate can be checked against it).
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from closed_chain_sim.core.errors import ParameterError

from .param import ParamSpec, ParamValue

__all__ = ['Digest', 'digest', 'extras_text', 'name_token', 'parse_extras', 'parse_token']

_PLAIN = re.compile(r'[A-Za-z0-9.+-]{1,24}')
_HEX8 = re.compile(r'[0-9a-f]{8}')


def digest(text: str) -> str:
    """A short stable hash of free text (an expression, a path): 8 hex digits of its SHA-256."""
    return hashlib.sha256(text.encode()).hexdigest()[:8]


def _text(value: object) -> str:
    """The text a value's digest is taken of: a string itself, anything else as JSON (lists)."""
    return value if isinstance(value, str) else json.dumps(list(value) if isinstance(value, tuple) else value)


@dataclass(frozen=True)
class Digest:
    """A value that a run name gives only as its :func:`digest` (free text, a list)."""

    hex: str

    def matches(self, value: object) -> bool:
        """True if ``value`` has this digest (of the value itself: a string, or a list as JSON)."""
        return digest(_text(value)) == self.hex


def name_token(value: object) -> str:
    """A value as a short, stable, file-name-safe piece of a run name: numbers in ``%.12g``,
    booleans as ``true``/``false``, short plain words as they are, anything else (expressions,
    paths, lists, a word that looks like a digest) as a :func:`digest`."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, (int, float)):
        return f'{float(value):.12g}'
    text = _text(value)
    return text if _PLAIN.fullmatch(text) and not _HEX8.fullmatch(text) else digest(text)


def parse_token(token: str, spec: ParamSpec[ParamValue]) -> object:
    """The value of a :func:`name_token` for the parameter ``spec``: a number, a flag, a word,
    or a :class:`Digest`.

    Raises:
        ParameterError: the token cannot be a value of ``spec``.
    """
    kind = spec.kind
    try:
        if kind == 'bool':
            return {'true': True, 'false': False}[token]
        if kind == 'float':
            return float(token)
        if kind == 'int':
            number = float(token)
            if number.is_integer():
                return int(number)
        elif kind == 'str' and not _HEX8.fullmatch(token):
            return token
        elif _HEX8.fullmatch(token):  # lists, and free text
            return Digest(token)
    except (KeyError, ValueError):
        pass
    msg = f'run name: {token!r} is not a value of {spec.name} ({kind})'
    raise ParameterError(msg)


def extras_text(values: Mapping[str, object]) -> list[str]:
    """``<name><token>`` for each of ``values``, sorted by name (the order of the run name)."""
    return [f'{k}{name_token(v)}' for k, v in sorted(values.items())]


def parse_extras(text: str, specs: Iterable[ParamSpec[ParamValue]]) -> dict[str, object]:
    """The values of a run name's ``<name><token>_<name><token>...`` part, by name.

    Names may hold ``_``, tokens never do: at each place the longest name of ``specs`` that is
    followed by a token of its kind is taken.

    Raises:
        ParameterError: a part no name of ``specs`` begins, or a token that is not a value of it.
    """
    by_name = sorted(((s.name, s) for s in specs), key=lambda item: -len(item[0]))
    out: dict[str, object] = {}
    rest = text
    while rest:
        for name, spec in by_name:
            if rest.startswith(name):
                token, _, tail = rest[len(name):].partition('_')
                if not token:
                    continue
                try:
                    out[name] = parse_token(token, spec)
                except ParameterError:
                    continue
                rest = tail
                break
        else:
            msg = f'run name: cannot read {rest!r} (expected <option><value>, options {sorted(n for n, _ in by_name)})'
            raise ParameterError(msg)
    return out
