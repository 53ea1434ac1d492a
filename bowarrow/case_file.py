"""Reading cases: TOML files, the shipped presets, and command-line overrides.

A case file has one table per group (``[arrow]``, ``[bow]``, ``[grip]``, ``[release]``,
``[model]``, ``[case]``) and an optional ``[provenance]`` table whose quoted dotted keys
(``"arrow.length" = "seed Table 1"``) say where each number comes from. Numbers are SI, or strings
with a unit (``outer_diameter = "6.75 mm"``; see :mod:`bowarrow.units`).

Overrides ``KEY=VALUE`` (the CLI's ``--set``) are read as TOML values, so ``2.09``, ``true``,
``"6 mm"`` and ``'"hinged"'`` all work; a bare word that is not TOML is taken as a string. Setting
one key of an exclusive pair (``arrow.mass``/``arrow.rear_mass``,
``bow.draw_length``/``grip.head_overhang``, ``arrow.bending_stiffness``/``arrow.spine``, ...;
:data:`bowarrow.case.EXCLUSIVE` and :data:`bowarrow.case.ALTERNATIVES`) replaces the other.
"""

from __future__ import annotations

import difflib
import tomllib
from collections.abc import Iterable, Mapping
from importlib import resources
from pathlib import Path

from bowarrow.bow_force import read_force_table
from bowarrow.case import (
    ALTERNATIVES,
    EXCLUSIVE,
    GOVERNED,
    PARAMETERS,
    Case,
    build_case,
)
from bowarrow.errors import CaseError
from bowarrow.units import to_si

PRESET_PACKAGE = "bowarrow.presets"


def preset_names() -> list[str]:
    """Names of the shipped presets, sorted."""
    return sorted(p.name[:-5] for p in resources.files(PRESET_PACKAGE).iterdir()
                  if p.name.endswith(".toml"))


def resolve_case_path(name_or_path: str | Path) -> Path:
    """Path of a preset name or a TOML file.

    Raises
    ------
    CaseError
        If it is neither, naming the presets.
    """
    return resolve_toml(name_or_path, PRESET_PACKAGE, preset_names(), "case", "preset")


def resolve_toml(name_or_path: str | Path, package: str, names: list[str], what: str,
                 shipped: str) -> Path:
    """Path of a TOML file, or of ``<name>.toml`` shipped in ``package``.

    Raises
    ------
    CaseError
        If it is neither, naming the shipped ones (``names``) and the closest match.
    """
    path = Path(name_or_path)
    if path.suffix == ".toml" and path.is_file():
        return path
    candidate = resources.files(package) / f"{name_or_path}.toml"
    if candidate.is_file():
        return Path(str(candidate))
    close = difflib.get_close_matches(str(name_or_path), names, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise CaseError(f"no {what} {str(name_or_path)!r}: not a TOML file, and not a {shipped} "
                    f"({', '.join(names)}){hint}")


def load_case(name_or_path: str | Path, overrides: Iterable[str] | Mapping[str, object] = ()) -> Case:
    """Load, override, convert and validate a case.

    Parameters
    ----------
    name_or_path : str or Path
        A preset name (see :func:`preset_names`) or a TOML file.
    overrides : iterable of "KEY=VALUE" strings, or a mapping KEY -> value
        Values replacing those of the file (units allowed as in the file).

    Raises
    ------
    CaseError
        With a message naming the key, the value and what is allowed.
    """
    return case_loader(name_or_path)(overrides)


def case_loader(name_or_path: str | Path):
    """``load(overrides) -> Case``: :func:`load_case` of one file with any overrides, the file
    (and its bases) read once, here (many cases of one file: a sweep's points).

    Raises
    ------
    CaseError
        For the file now, and for the overrides as :func:`load_case` when ``load`` is called.
    """
    file_raw, file_provenance, file_inherited = _read_with_base(resolve_case_path(name_or_path),
                                                                [])

    def load(overrides: Iterable[str] | Mapping[str, object] = ()) -> Case:
        raw, provenance, inherited = dict(file_raw), dict(file_provenance), set(file_inherited)
        items = list(overrides.items() if isinstance(overrides, Mapping)
                     else map(split_override, overrides))
        keys = [key for key, _ in items]
        for key in keys:
            _check_known(key)
            if key == "case.base":
                raise CaseError("--set case.base: a base is chosen in a case file, not on the "
                                "command line")
        for first, second in EXCLUSIVE + ALTERNATIVES:
            if first in keys and second in keys:
                raise CaseError(f"--set {first} and --set {second}: they say the same thing, "
                                "give one")
        for key, value in items:
            _assign(raw, provenance, key, _convert(key, value, Path.cwd()), "command line (--set)")
            inherited.discard(key)
            # keys of the file that only the old value of an overridden choice used are dropped
            for governed in GOVERNED.get(key, {}).values():
                inherited.update(k for k in governed if k in raw and k not in keys)
        return build_case(raw, provenance, frozenset(inherited))

    return load


def _read_with_base(path: Path, seen: list[Path]) -> tuple[dict, dict, set]:
    """Values (SI), provenance and the set of inherited keys of a case file and its bases."""
    if path.resolve() in seen:
        raise CaseError(f"case.base: {path} is its own base ({' -> '.join(map(str, seen))})")
    try:
        document = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"{path}: not valid TOML: {err}") from None
    except (OSError, UnicodeDecodeError) as err:
        raise CaseError(f"{path}: cannot be read as UTF-8 text: {err}") from None
    own_provenance = document.pop("provenance", {})
    if not isinstance(own_provenance, Mapping):
        raise CaseError(f"{path}: provenance must be a table of \"key\" = \"source\" lines")
    own = {key: _convert(key, value, path.parent) for key, value in _flatten(document).items()}
    for key, source in own_provenance.items():
        if key not in PARAMETERS:
            raise CaseError(f"{path}: [provenance] names unknown key {key!r}{_suggest(key)}")
        if key not in own:
            raise CaseError(f"{path}: [provenance] names {key!r}, which this file does not set")
        if not isinstance(source, str):
            raise CaseError(f"{path}: [provenance] {key!r} = {source!r}: a source is a string")
    own.setdefault("case.name", path.stem)
    for first, second in EXCLUSIVE + ALTERNATIVES:
        if first in own and second in own:
            raise CaseError(f"{path.name}: {first} and {second} both given; they say the same "
                            "thing, give one")
    raw, provenance, inherited = {}, {}, set()
    if "case.base" in own:
        base = own["case.base"]
        if not isinstance(base, str):
            raise CaseError(f"{path.name}: case.base = {base!r}: expected a preset name or a "
                            "TOML path (relative to this file)")
        sibling = path.parent / base
        raw, provenance, _ = _read_with_base(
            sibling if sibling.suffix == ".toml" and sibling.is_file() else resolve_case_path(base),
            seen + [path.resolve()])
        inherited = set(raw)
    for key, value in own.items():
        source = own_provenance.get(key, f"case file {path.name}")
        if key == "bow.force_table" and isinstance(document.get("bow", {}).get("force_table"), str):
            source += f" (table read from {document['bow']['force_table']})"
        _assign(raw, provenance, key, value, source)
        inherited.discard(key)
    return raw, provenance, inherited


def _assign(raw: dict, provenance: dict, key: str, value: object, source: str) -> None:
    """Set a value with its source; setting one key of an exclusive pair removes the other."""
    for pair in EXCLUSIVE + ALTERNATIVES:
        if key in pair:
            for other in pair:
                raw.pop(other, None)
                provenance.pop(other, None)
    raw[key] = value
    provenance[key] = source


def case_from_values(values: Mapping[str, object], provenance: Mapping[str, str] | None = None) -> Case:
    """Rebuild a case from its resolved ``values`` (e.g. read back from a ``summary.json``)."""
    for key in values:
        _check_known(key)
    return build_case(dict(values), provenance)


def split_override(text: str, flag: str = "--set") -> tuple[str, object]:
    """Parse 'KEY=VALUE' with VALUE read as a TOML value (a bare word stays a string; true and
    false in any letter case are booleans, as a shell user writes them)."""
    if "=" not in text:
        raise CaseError(f"{flag} {text!r}: expected KEY=VALUE, e.g. arrow.bending_stiffness=2.09")
    key, value = (part.strip() for part in text.split("=", 1))
    if value.lower() in ("true", "false"):
        return key, value.lower() == "true"
    try:
        return key, tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError:
        return key, value


def _suggest(key: str) -> str:
    close = difflib.get_close_matches(key, list(PARAMETERS), n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def _check_known(key: str) -> None:
    if key not in PARAMETERS:
        raise CaseError(f"unknown key {key!r}{_suggest(key)} (valid keys: `paradox keys`)")


def _flatten(document: Mapping, prefix: str = "") -> dict[str, object]:
    """Nested TOML tables -> dotted keys; a table that is itself a parameter stays whole."""
    flat = {}
    for name, value in document.items():
        key = f"{prefix}{name}"
        if isinstance(value, Mapping) and key not in PARAMETERS:
            if not any(p.startswith(key + ".") for p in PARAMETERS):
                _check_known(key)
            flat.update(_flatten(value, key + "."))
        else:
            _check_known(key)
            flat[key] = value
    return flat


def _convert(key: str, value: object, base: Path) -> object:
    """Unit conversion to SI, and the force table's CSV read relative to the case file."""
    unit = PARAMETERS[key].unit
    if unit is not None:
        try:
            return to_si(key, value, unit)
        except ValueError as err:
            raise CaseError(str(err)) from None
    if key == "bow.force_table" and isinstance(value, str):
        csv_path = (base / value) if not Path(value).is_absolute() else Path(value)
        try:
            d, f = read_force_table(csv_path)
        except (OSError, ValueError) as err:
            raise CaseError(f"bow.force_table = {value!r}: {err}") from None
        return {"draw_length": list(d), "force": list(f)}
    return value
