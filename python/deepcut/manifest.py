"""The object manifests of a deep file: OpenEXR's ``idManifest`` and the ``objectID`` string
vector, read from a part's header."""

from __future__ import annotations

import ctypes
import os
from dataclasses import dataclass
from typing import List, Optional, Tuple, Union

from ._capi import DeepcutManifestGroup, check, lib
from .images import PathLike, _Handle, _out, _part_selector

__all__ = ["Manifest", "ManifestEntry", "ManifestGroup"]


@dataclass(frozen=True)
class ManifestEntry:
    """One object: its ``id`` and its ``names`` (one per component, such as model and
    material), joined by ``,``."""

    id: int
    names: str


@dataclass(frozen=True)
class ManifestGroup:
    """One group of entries: the ``channels`` holding its ids and the ``components`` its names
    are (each joined by ``,``), how ids were made from names (``hash_scheme``:
    ``MurmurHash3_32``, …, ``none``), ``encoding_scheme`` (``id``, ``id2``, …, or ``objectID``
    for the string vector, whose group lists no channel), ``lifetime`` (0 frame, 1 shot,
    2 stable), and its ``entries``."""

    channels: str
    components: str
    hash_scheme: str
    encoding_scheme: str
    lifetime: int
    entries: Tuple[ManifestEntry, ...]


def _text(b: Optional[bytes]) -> str:
    return (b or b"").decode("utf-8", "replace")


class Manifest(_Handle):
    """The manifests of one part (``DeepcutManifest``): each ``idManifest`` group, then the
    ``objectID`` entries as one more group. ``Manifest.read(path, part=None)``; a part
    without any gives no groups."""

    _free_name = "deepcut_manifest_free"
    _kind = "manifest"

    @classmethod
    def read(cls, path: PathLike, part: Union[None, int, str] = None) -> "Manifest":
        """The manifests of the part named ``part``, at index ``part``, or (``None``) of the
        first deep part of the file at ``path``."""
        name, index = _part_selector(part)
        out = _out()
        check(lib.deepcut_manifest_read(os.fsencode(path), name, index, ctypes.byref(out)))
        return cls._wrap(out.value)

    def __len__(self) -> int:
        n = ctypes.c_size_t()
        check(lib.deepcut_manifest_group_count(self._live, ctypes.byref(n)))
        return n.value

    def group(self, index: int) -> ManifestGroup:
        g = DeepcutManifestGroup()
        check(lib.deepcut_manifest_group(self._live, index, ctypes.byref(g)))
        entries = []
        for k in range(g.entry_count):
            id_ = ctypes.c_uint64()
            names = ctypes.c_char_p()
            check(lib.deepcut_manifest_entry(self._live, index, k, ctypes.byref(id_), ctypes.byref(names)))
            entries.append(ManifestEntry(id_.value, _text(names.value)))
        return ManifestGroup(
            _text(g.channels), _text(g.components), _text(g.hash_scheme), _text(g.encoding_scheme), g.lifetime, tuple(entries)
        )

    @property
    def groups(self) -> List[ManifestGroup]:
        """Every group, with its entries."""
        return [self.group(i) for i in range(len(self))]

    @property
    def entries(self) -> List[ManifestEntry]:
        """The entries of every group, group after group."""
        return [e for g in self.groups for e in g.entries]

    def lookup(self, pattern: str, channel: Optional[str] = None) -> List[int]:
        """The ids of the entries whose names (joined by ``,``, or any one of them) match
        ``pattern`` (``*`` any run of characters), over the groups listing ``channel``
        (``None``: every group), in the manifest's order."""
        c_pattern = pattern.encode("utf-8")
        c_channel = None if channel is None else channel.encode("utf-8")
        n = ctypes.c_size_t()
        check(lib.deepcut_manifest_lookup(self._live, c_channel, c_pattern, None, 0, ctypes.byref(n)))
        ids = (ctypes.c_uint64 * max(1, n.value))()
        if n.value:
            check(lib.deepcut_manifest_lookup(self._live, c_channel, c_pattern, ids, n.value, ctypes.byref(n)))
        return list(ids[: n.value])

    def __repr__(self) -> str:
        if self._ptr is None:
            return "<deepcut.Manifest (freed)>"
        return f"<deepcut.Manifest groups={len(self)}>"
