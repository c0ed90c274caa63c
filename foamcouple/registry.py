"""One small registry per model family: the names a scene key may take, and what each name stands for.

A family (drag law, dispersion model, eddy lifetime rule, gas interpolation, wall model, g0 closure, collision
scheme) keeps one :class:`Registry` next to its physics (``foamcouple/physics/*.py``); the scene kinds keep theirs
in :mod:`foamcouple.scene_kinds`. The scene takes the key's valid
choices from it (``choices=DRAG_LAWS``: the registry itself, so a law registered later is valid at once);
callers get the model with :meth:`Registry.pick`, whose error names the scene key and the valid names;
a Numba kernel reads the integer ``code`` of its entries as named module constants
(``DRAG_STOKES = DRAG_LAWS.pick("Stokes").code``), so the kernel's branches and the names cannot drift
apart. An entry with ``code`` None has no kernel branch (collision scheme ``off``: nothing to run). A code,
once given, stays: Numba freezes the constant when it compiles (its on-disk cache is keyed on a digest of the
registries too, :mod:`foamcouple.backends.numba.cache`, so an edit here compiles afresh).

Adding a model = one ``register`` call next to its formula, its kernel function (and its branch on the
code, where a kernel runs it) and its test.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from foamcouple.errors import FoamcoupleError


@dataclass(frozen=True)
class Entry:
    """A plain registry entry: its name, the kernel's integer code (None: no kernel branch), a meaning."""

    name: str
    code: int | None = None
    doc: str = ""


class Registry:
    """Names of one model family, in the order they are registered (the order the README lists them).

    ``family`` names the family in errors ("drag law"), ``key`` the scene key that picks it
    ("particles.drag"); ``order``, if given, sorts the names by ``order(entry)`` before the registration order
    (the scene kinds: built-in ones first, whatever order their modules are imported in). Iterating, ``in`` and
    ``len`` see the names, so a registry serves as a scene key's ``choices``."""

    def __init__(self, family: str, key: str, order: Callable[[Any], Any] | None = None) -> None:
        self.family = family
        self.key = key
        self._order = order
        self._entries: dict[str, Any] = {}

    def register(self, name: str, entry: Any = None, **fields: Any) -> Any:
        """Add ``entry`` under ``name`` (or an :class:`Entry` built from ``fields``) and return it.

        A name registered twice, or a kernel code another entry already has, is an error."""
        if entry is None:
            entry = Entry(name, **fields)
        elif fields:
            raise TypeError("register: give an entry or its fields, not both")
        if name in self._entries:
            raise FoamcoupleError(f"{self.family} '{name}' ({self.key}) is already registered")
        code = getattr(entry, "code", None)
        if code is not None and any(getattr(e, "code", None) == code for e in self._entries.values()):
            raise FoamcoupleError(f"{self.family} '{name}' ({self.key}): kernel code {code} is taken")
        self._entries[name] = entry
        if self._order is not None:  # a stable sort: entries of one order keep their registration order
            self._entries = dict(sorted(self._entries.items(), key=lambda item: self._order(item[1])))
        return entry

    def unregister(self, name: str) -> None:
        """Remove ``name`` (a test's toy model, once the test is done)."""
        self.pick(name)
        del self._entries[name]

    def pick(self, name: str) -> Any:
        """The entry of that name; an unknown name is a one-line error naming the key and the valid names."""
        try:
            return self._entries[name]
        except (KeyError, TypeError):
            raise FoamcoupleError(
                f"unknown {self.family} {name!r} ({self.key}): valid are {', '.join(self._entries)}") from None

    def names(self) -> tuple[str, ...]:
        return tuple(self._entries)

    def entries(self) -> tuple[Any, ...]:
        return tuple(self._entries.values())

    def codes(self) -> dict[str, int]:
        """name -> kernel code of the entries that have a kernel branch."""
        return {n: e.code for n, e in self._entries.items() if getattr(e, "code", None) is not None}

    def column(self, attribute: str) -> Mapping[str, Any]:
        """A live read-only mapping name -> ``getattr(entry, attribute)``."""
        return _Column(self, attribute)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(tuple(self._entries))

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f"Registry({self.family!r}, {self.key!r}: {', '.join(self._entries)})"


class _Column(Mapping):
    def __init__(self, registry: Registry, attribute: str) -> None:
        self._registry, self._attribute = registry, attribute

    def __getitem__(self, name: str) -> Any:
        if name not in self._registry:
            raise KeyError(name)
        return getattr(self._registry.pick(name), self._attribute)

    def __iter__(self) -> Iterator[str]:
        return iter(self._registry)

    def __len__(self) -> int:
        return len(self._registry)
