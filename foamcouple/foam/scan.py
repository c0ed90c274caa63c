"""Find the entries of a case that make OpenFOAM run code foamcouple did not write (issue 32).

An OpenFOAM case is a program: its dictionaries can compile and run C++ (``#codeStream``, ``#calc``, the
``coded`` function object, ``codedFixedValue``/``codedMixed`` boundary conditions, ``scalarCodedSource`` and
the other coded fvOptions, all of which take ``code…`` entries), run shell commands (the ``systemCall``
function object) and load any shared library (``libs``, wherever it stands). :func:`executable_entries`
reads every dictionary OpenFOAM may read before or during a run and names each such entry, and each file it
could not check; :func:`warn_executable_entries` turns the list into one warning (a warning, not a refusal:
the user decides whether a case is trusted).

What is read: every regular file under ``system/``, ``constant/``, ``0/`` and the latest time directory (what
``startFrom latestTime`` reads), at any depth and of any size (``.gz`` files decompressed), and every file a
directive reaches from them: ``#include``, ``#includeIfPresent``/``#sinclude`` (relative to the including
file; ``$FOAM_CASE``, ``$FOAM_CASENAME``, the environment, the dictionary's own variables and the ``<case>``,
``<system>``, ``<constant>``, ``<etc>`` tags expanded, as OpenFOAM's ``stringOps::inplaceExpand`` does),
``#includeEtc``/``#sincludeEtc`` (``$WM_PROJECT_DIR/etc``) and ``#includeFunc`` (``system/<name>`` first, as
``functionObjectList::findDict`` does, then the installation's ``caseDicts/postProcessing``). Files of the
OpenFOAM installation's ``etc`` are trusted and not read: the directives they hold name only other ``etc``
files or files under the case's ``system/``, which is read anyway, and an ``#includeFunc`` that lands in
``etc`` is still checked for the named arguments (``libs=``, ``type=``, ``code…=``) it passes. A file that
does not parse is reported as "could not be checked" when OpenFOAM may read it as a dictionary (it starts
with a ``FoamFile`` header, or a directive names it); other files (surfaces, raw tables) are not dictionaries
to OpenFOAM. An include that names no existing file is left out: OpenFOAM stops on a missing ``#include``
and reads nothing from it.

The parser is foamlib's (:meth:`foamlib.FoamFile.loads`), not PyFoam's ``ParsedParameterFile``, which
:mod:`foamcouple.foam.dictionary` uses for editing. Measured on the cases this scan must read: foamlib parses
entry-level ``#calc``, keeps ``#{ ... #}`` blocks with their markers (so a code block is told from a
string), keeps every directive in order (a multi-mapping), keeps regular-expression keywords, keeps
``$macro``, ``$:scoped.path`` and ``$..`` references as written, and reads ``constant/polyMesh`` in ASCII and
binary format quickly (a 4000-cell riser's whole case in ~0.1 s); PyFoam fails on entry-level ``#calc`` and on
``polyMesh`` files, drops regular-expression keywords from its mapping and takes ~1.4 s for the same case.
Neither parses ``#codeStream`` (the file is then reported as "could not be checked", with the line), and both
keep only the last of two entries with the same keyword: foamlib warns, and the scan reports that as "could
not be checked" beside what it found, since the first entry (a ``#calc`` in it, say) went unread.
"""

from __future__ import annotations

import gzip
import os
import re
import warnings
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from foamlib import FoamFile

from foamcouple.case import Case
from foamcouple.errors import one_line, warn

#: What foamcouple's own dictionaries load: the particleSources fvOption (controlDict) and the pressure
#: function objects' library (system/functions).
OWN_LIBRARIES = frozenset({"libparticleSources.so", "libfieldFunctionObjects.so"})

#: Directives that include a file: name -> how the name is found (relative to the including file, in the
#: installation's etc, or as a function object's dictionary). ``#includeEntry`` and ``#includeFuncEtc`` are not
#: OpenFOAM 1912's (it stops on them); they are followed in case another release reads them.
_INCLUDES = {"include": "file", "includeIfPresent": "file", "sinclude": "file", "includeEntry": "file",
             "includeEtc": "etc", "sincludeEtc": "etc", "includeFunc": "func", "includeFuncEtc": "func-etc"}
#: Directives that compile and run code (``#calcEntry``: not OpenFOAM 1912's name for ``#calc``, flagged alike).
_CODE_DIRECTIVES = frozenset({"codeStream", "calc", "calcEntry"})
#: Directives that only change how the dictionary is read (OpenFOAM 1912's functionEntries).
_READ_DIRECTIVES = frozenset({"inputMode", "default", "merge", "overwrite", "warn", "error", "remove", "eval"})
#: A keyword holding C++ that a coded entry compiles (``code``, ``codeExecute``, ``codeInclude``, ``localCode``, ...).
_CODE_KEY = re.compile(r"code|code[A-Z]\w*|localCode")
#: The directories always read (``0/``: the initial conditions); the latest time directory is read besides.
_SCANNED_DIRS = ("system", "constant", "0")
#: How deep a ``$macro`` chain is followed before the value counts as unknown.
_MACRO_DEPTH = 16


@dataclass
class _Parsed:
    """One file read: what it holds that runs code, the files its directives name, or why it was not read."""

    findings: list[str] = field(default_factory=list)
    targets: list[Path] = field(default_factory=list)
    failure: str | None = None
    header: bool = False


def _skip_comments(data: bytes) -> bytes:
    """``data`` from its first token on (blanks and C/C++ comments skipped)."""
    position = 0
    while position < len(data):
        if data[position:position + 1].isspace():
            position += 1
        elif data.startswith(b"//", position):
            end = data.find(b"\n", position)
            position = len(data) if end < 0 else end + 1
        elif data.startswith(b"/*", position):
            end = data.find(b"*/", position + 2)
            position = len(data) if end < 0 else end + 2
        else:
            break
    return data[position:]


def _has_header(data: bytes) -> bool:
    """The first token is ``FoamFile``: OpenFOAM reads the file as a dictionary by name (IOobject::readHeader)."""
    head = _skip_comments(data)
    return head.startswith(b"FoamFile") and not head[8:9].isalnum()


def _unquote(token: str) -> str:
    return token[1:-1] if len(token) >= 2 and token[0] == token[-1] == '"' else token


def _describe(value: Any) -> str:
    """A short one-line text of a parsed value for a finding."""
    if isinstance(value, str):
        text = value
    else:
        try:
            text = FoamFile.dumps(value, ensure_header=False).decode(errors="replace")
        except Exception:  # noqa: BLE001 - a value foamlib cannot write back: its Python text will do
            text = str(value)
    return one_line(" ".join(text.split()))[:80]


class _FileScan:
    """The walk over one parsed file: findings and include targets, with the file's tree for ``$macro`` lookups."""

    def __init__(self, scan: _CaseScan, path: Path, tree: Mapping) -> None:
        self.scan, self.path, self.tree = scan, path, tree
        self.parsed = _Parsed(header=True)

    def found(self, where: tuple[str, ...], what: str) -> None:
        self.parsed.findings.append(f"{'.'.join(where) + ' ' if where else ''}{what}")

    # -- $macro lookups ------------------------------------------------------------------------------------------

    def lookup(self, reference: str, scopes: tuple[Mapping, ...]) -> Any:
        """The value ``$reference`` (``$name``, ``${name}``, ``$a.b``, ``$:top.a``, ``$..name``) stands for in
        ``scopes`` (the dictionaries from the file's top to the entry's), or None when this file does not say."""
        name = reference[1:]
        if name.startswith("{") and name.endswith("}"):
            name = name[1:-1]
        if name.startswith(":"):
            chain, parts = (self.tree,), name[1:].split(".")
        elif name.startswith("."):
            dots = len(name) - len(name.lstrip("."))
            chain, parts = scopes[:max(len(scopes) - dots + 1, 1)][-1:], name[dots:].split(".")
        else:
            chain, parts = scopes, name.split(".")
        node = next((scope[parts[0]] for scope in reversed(chain) if _is_dict(scope) and parts[0] in scope), None)
        for part in parts[1:]:
            node = node.get(part) if _is_dict(node) else None
        return node

    def library_names(self, value: Any, scopes: tuple[Mapping, ...], depth: int = 0) -> list[str] | None:
        """The library names a ``libs`` value gives (a list, one word or string, ``$macro``s expanded), or None
        when they cannot be told from this file."""
        if depth > _MACRO_DEPTH:
            return None
        if isinstance(value, str):
            if value.startswith("$"):
                target = self.lookup(value, scopes)
                return None if target is None else self.library_names(target, scopes, depth + 1)
            return None if value.startswith("#") else [_unquote(value)]
        if isinstance(value, (list, tuple)):
            names: list[str] = []
            for item in value:
                more = self.library_names(item, scopes, depth + 1)
                if more is None:
                    return None
                names += more
            return names
        return None

    def expand(self, name: str, scopes: tuple[Mapping, ...]) -> str | None:
        """An include's file name expanded as OpenFOAM does (tags, then ``$VAR``/``${VAR}`` from the dictionary or
        the environment, unknown ones empty); None where a dictionary variable is not a plain string or word."""
        case = self.scan.case
        for tag, where in (("<case>", case.root), ("<system>", case.path("system")),
                           ("<constant>", case.path("constant")),
                           ("<etc>", self.scan.etc_dir)):
            if name.startswith(tag) and where is not None:
                name = str(where) + name[len(tag):]
        if name.startswith("~"):
            name = os.path.expanduser(name)
        unknown = False

        def variable(match: re.Match) -> str:
            nonlocal unknown
            key = match.group(1) or match.group(2)
            value = self.lookup("$" + key, scopes)
            if value is None:
                return self.scan.environ.get(key, "")
            if isinstance(value, str):
                return _unquote(value)
            unknown = True
            return ""

        expanded = re.sub(r"\$\{([^}]*)\}|\$([A-Za-z_][\w.:]*)", variable, name)
        return None if unknown else expanded

    # -- directives ----------------------------------------------------------------------------------------------

    def directive(self, where: tuple[str, ...], name: str, argument: Any, scopes: tuple[Mapping, ...]) -> None:
        if name in _CODE_DIRECTIVES:
            self.found(where, f"#{name} {_describe(argument)}")
        elif name in _INCLUDES:
            self.include(where, name, _unquote(argument) if isinstance(argument, str) else None, scopes)
        elif name not in _READ_DIRECTIVES:
            self.found(where, f"#{name}: a directive the scan does not know (could not be checked)")

    def include(self, where: tuple[str, ...], directive: str, argument: str | None,
                scopes: tuple[Mapping, ...]) -> None:
        """Follow one include directive to the file OpenFOAM would read (none: left out)."""
        kind = _INCLUDES[directive]
        if argument is None:
            self.found(where, f"#{directive} of a name that is not a word or string (could not be checked)")
            return
        if kind.startswith("func"):
            self.include_function(where, directive, argument, etc_only=kind == "func-etc")
            return
        name = self.expand(argument, scopes)
        if name is None:
            self.found(where, f"#{directive} {argument}: a name the scan cannot expand (could not be checked)")
            return
        path = Path(name)
        if not path.is_absolute():
            if kind == "etc":
                if self.scan.etc_dir is None:
                    self.found(where, f"#{directive} {argument}: WM_PROJECT_DIR is not set (could not be checked)")
                    return
                path = self.scan.etc_dir / path
            else:
                path = self.path.parent / path
        if path.is_file():
            self.parsed.targets.append(path)

    def include_function(self, where: tuple[str, ...], directive: str, argument: str, *, etc_only: bool) -> None:
        """``#includeFunc name(arguments)``: the case's ``system/name`` (unless ``etc_only``) or the installation's,
        and the named arguments that would set ``libs``, ``type`` or a ``code…`` entry of the function object."""
        function, _, arguments = argument.partition("(")
        for named in re.findall(r"(?:^|,)\s*([\w.:]+)\s*=\s*([^,]*)", arguments.rstrip(")")):
            key, value = named
            if key in ("libs", "type") or _CODE_KEY.fullmatch(key):
                self.found(where, f"#{directive} {function}: argument {key}={_describe(value)}")
        local = self.scan.case.path("system") / function.strip()
        if not etc_only and local.is_file():
            self.parsed.targets.append(local)

    # -- entries -------------------------------------------------------------------------------------------------

    def walk(self, node: Mapping, where: tuple[str, ...] = (), scopes: tuple[Mapping, ...] = ()) -> None:
        scopes = (*scopes, node)
        for key, value in node.items():
            if key is None:
                self.tokens(where, value, scopes)
            elif key.startswith("#"):
                self.directive(where, key[1:], value, scopes)
            else:
                self.entry((*where, key), key, value, scopes)

    def entry(self, where: tuple[str, ...], key: str, value: Any, scopes: tuple[Mapping, ...]) -> None:
        if key.startswith("$"):
            return  # a whole-entry substitution: the entries it copies are read where they are written
        if _CODE_KEY.fullmatch(key):
            self.found(where, f"a code entry ({_describe(value)})")
            return
        if key == "libs" or (key.startswith('"') and isinstance(value, (str, list, tuple))
                             and _pattern_matches(key, "libs")):
            names = self.library_names(value, scopes)
            if names is None or not set(names) <= OWN_LIBRARIES:
                shown = _describe(value) if names is None else " ".join(names)
                self.found(where, f"loads {shown}" + (" (not resolved)" if names is None else ""))
        if _is_dict(value):
            self.walk(value, where, scopes)
        else:
            self.tokens(where, value, scopes)

    def tokens(self, where: tuple[str, ...], value: Any, scopes: tuple[Mapping, ...]) -> None:
        """The words, strings, lists and dictionaries of one value: code blocks, code directives and coded or
        systemCall type names."""
        items = list(value) if isinstance(value, (list, tuple)) else [value]
        for index, item in enumerate(items):
            if _is_dict(item):
                self.walk(item, where, scopes)
            elif isinstance(item, (list, tuple)):
                self.tokens(where, item, scopes)
            elif isinstance(item, str):
                if item.startswith("#{"):
                    self.found(where, f"a #{{ #}} code block ({_describe(item)})")
                elif item.startswith("#"):
                    argument = items[index + 1] if index + 1 < len(items) else None
                    self.directive(where, item[1:], argument, scopes)
                elif "coded" in _unquote(item).lower() or _unquote(item) == "systemCall":
                    self.found(where, _unquote(item))


def _is_dict(value: Any) -> bool:
    return isinstance(value, Mapping)


def _pattern_matches(keyword: str, name: str) -> bool:
    """A regular-expression keyword (``"(U|k)"``) stands for ``name`` where a lookup of ``name`` finds it (an
    unreadable pattern counts as matching)."""
    try:
        return re.fullmatch(_unquote(keyword), name) is not None
    except re.error:
        return True


class _CaseScan:
    """The files of one case read once each (a file that includes itself is read once)."""

    def __init__(self, case: Case, environ: Mapping[str, str]) -> None:
        self.case = Case(case.root.resolve())
        self.environ = {**environ, "FOAM_CASE": str(self.case), "FOAM_CASENAME": self.case.name}
        project = environ.get("WM_PROJECT_DIR")
        self.etc_dir = Path(project).resolve() / "etc" if project else None
        self.parsed: dict[Path, _Parsed] = {}
        self.reached: set[Path] = set()

    def trusted(self, path: Path) -> bool:
        return self.etc_dir is not None and path.is_relative_to(self.etc_dir)

    def read(self, path: Path) -> _Parsed:
        try:
            data = path.read_bytes()
            if path.suffix == ".gz":
                data = gzip.decompress(data)
        except (OSError, EOFError, gzip.BadGzipFile) as exc:
            return _Parsed(failure=f"cannot read it: {one_line(str(exc))[:100]}", header=True)
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                tree = FoamFile.loads(data, include_header=True)
        except Exception as exc:  # noqa: BLE001 - foamlib's decode errors, and plain ones on odd input
            lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
            return _Parsed(failure=one_line(" ".join(lines[:2]))[:160], header=_has_header(data))
        walk = _FileScan(self, path, tree if _is_dict(tree) else {None: tree})
        walk.walk(walk.tree)
        for warning in caught:  # foamlib keeps only the last of two entries with one keyword
            walk.parsed.findings.append(f"could not be checked ({one_line(str(warning.message))[:160]})")
        return walk.parsed

    def run(self, roots: list[Path]) -> list[str]:
        """Read ``roots`` and every file their directives reach; the findings in reading order."""
        queue = list(roots)
        order: list[tuple[Path, Path]] = []
        while queue:
            path = queue.pop(0)  # as OpenFOAM opens it: its includes are relative to this name
            real = path.resolve()
            if real in self.parsed or self.trusted(real):
                continue
            self.parsed[real] = parsed = self.read(path)
            order.append((path, real))
            for target in parsed.targets:
                self.reached.add(target.resolve())
                queue.append(target)
        found = []
        for path, real in order:
            parsed, label = self.parsed[real], self.label(path)
            found += [f"{label}: {finding}" for finding in parsed.findings]
            if parsed.failure is not None and (parsed.header or real in self.reached):
                found.append(f"{label}: could not be checked ({parsed.failure})")
        return found

    def label(self, path: Path) -> str:
        """``path`` relative to the case where it is inside (by name, or once its links are resolved)."""
        for candidate in (Path(os.path.abspath(path)), path.resolve()):
            if candidate.is_relative_to(self.case.root):
                return str(candidate.relative_to(self.case.root))
        return str(path.resolve())


def _files(directory: Path) -> Iterator[Path]:
    """The regular files under ``directory`` at any depth, through symbolic links, each directory once."""
    seen: set[Path] = set()
    pending = [directory]
    while pending:
        current = pending.pop()
        real = current.resolve()
        if real in seen or not current.is_dir():
            continue
        seen.add(real)
        for entry in sorted(current.iterdir()):
            if entry.is_dir():
                pending.append(entry)
            elif entry.is_file():
                yield entry


def executable_entries(case: Case, environ: Mapping[str, str] | None = None) -> list[str]:
    """``relative/file: what`` for every entry of the case that makes OpenFOAM run code foamcouple did not write
    (the module docstring says which), and ``relative/file: could not be checked (why)`` for each dictionary the
    parser cannot read. ``environ``: the environment OpenFOAM runs with (default :data:`os.environ`), whose
    ``WM_PROJECT_DIR`` locates the installation's etc and whose variables ``#include`` names may use."""
    directories = [case.path(name) for name in _SCANNED_DIRS]
    times = case.times
    if times and times[-1].name != "0":
        directories.append(times[-1])
    roots = [path for directory in directories for path in _files(directory)]
    return _CaseScan(case, os.environ if environ is None else environ).run(roots)


def warn_executable_entries(case: Case, environ: Mapping[str, str] | None = None) -> None:
    """A case is code, like any OpenFOAM case: say so when its dictionaries may run more than foamcouple wrote."""
    found = executable_entries(case, environ)
    if found:
        more = f"; and {len(found) - 4} more" if len(found) > 4 else ""
        warn(f"{case}: the dictionaries may run code foamcouple did not write ({'; '.join(found[:4])}{more}): "
             "run only cases you trust", stacklevel=2)
