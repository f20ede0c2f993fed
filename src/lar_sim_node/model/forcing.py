"""Prescribed leash-force series w(t) (section 4.2.1, Figure 6.5): reading and checks.

A series file (``leash_force.series_file``, path relative to the scenario file) is one of

* a **CSV** text file (``.csv``, UTF-8): ``#`` comment lines and blank lines anywhere; the
  first other line is the header naming the four columns ``t_s, wx_N, wy_N, wz_N``
  (``t, wx, wy, wz`` is accepted too); then one row of four numbers per sample: time [s]
  and the force on the platform or top leash node in the world frame [N];
* an **NPZ** archive (``.npz``, no pickles) with arrays ``t`` (n,) and ``w`` (n, 3).

At least one sample; every value finite; times strictly increasing. The scenario loader
reads the file with :func:`read_force_series` when the scenario is loaded, so a bad file
is refused before anything runs. Error messages name the file, the row and the column,
never the file's content (the path may point at any file of the machine).
"""

from __future__ import annotations

import csv
import hashlib
import io
import math
import warnings
from pathlib import Path

import numpy as np

from lar_sim_node.errors import LarConfigError
from lar_sim_node.model.scenario import Scenario

__all__ = ["MAX_SERIES_BYTES", "SERIES_COLUMNS", "load_force_series", "read_force_series",
           "resolve_series_path"]

#: The CSV header of a series file, and the short names also accepted
SERIES_COLUMNS = ("t_s", "wx_N", "wy_N", "wz_N")
_SHORT_COLUMNS = ("t", "wx", "wy", "wz")

#: Largest series file read [bytes] (an hour at 1 kHz is about 150 MB of CSV)
MAX_SERIES_BYTES = 512 << 20


def resolve_series_path(sc: Scenario) -> Path:
    """Absolute path of the scenario's leash-force series file."""
    name = sc.leash_force.series_file
    if not name:
        raise LarConfigError("leash_force.series_file: no series file in this scenario")
    p = Path(name)
    if not p.is_absolute() and sc.source_path:
        p = Path(sc.source_path).resolve().parent / p
    return p


def load_force_series(sc: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """(t [s] (n,), w [N] (n, 3)) of the scenario's series file (:func:`read_force_series`)."""
    return read_force_series(resolve_series_path(sc))


def read_force_series(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read and check a leash-force series file (the module's formats).

    Returns
    -------
    (t, w) : (np.ndarray (n,), np.ndarray (n, 3))
        Times [s] and forces [N], C-contiguous.

    Raises
    ------
    LarConfigError
        ``"<path>: <what is wrong>"``, one line: not a file, not ``.csv``/``.npz``, too
        large, binary or not UTF-8, a missing or wrong header, a row that is not four
        numbers, a non-finite value, times that do not increase.
    """
    p = Path(path)
    try:
        p.is_file()
    except OSError as exc:  # e.g. a name longer than the file system takes
        raise LarConfigError(f"{str(p)[:80]}: not a usable path ({exc.strerror})") from None
    if not p.is_file():
        what = "not a regular file" if p.exists() else "file not found"
        raise LarConfigError(f"{p}: {what}")
    suffix = p.suffix.lower()
    if suffix not in (".csv", ".npz"):
        raise LarConfigError(f"{p}: expected a leash-force series, a .csv file (columns "
                             f"{', '.join(SERIES_COLUMNS)}) or an .npz with arrays t and w")
    size = p.stat().st_size
    if size > MAX_SERIES_BYTES:
        raise LarConfigError(f"{p}: {size} bytes, larger than a series file may be "
                             f"({MAX_SERIES_BYTES} bytes)")
    try:
        digest = hashlib.blake2b(p.read_bytes(), digest_size=16).hexdigest()
    except OSError as exc:
        raise LarConfigError(f"{p}: cannot read ({exc.strerror or type(exc).__name__})"
                             ) from None
    key = (str(p.resolve()), digest)  # by content: a file rewritten at once is read anew
    if key not in _READ:  # the loader checks the file, the plant reads it again: once
        t, w = _read_npz(p) if suffix == ".npz" else _read_csv(p)
        _check_values(p, t, w)
        _READ.clear()
        _READ[key] = (np.ascontiguousarray(t), np.ascontiguousarray(w))
    t, w = _READ[key]
    return t.copy(), w.copy()


#: The last series read and checked, by (path, content digest)
_READ: dict[tuple[str, str], tuple[np.ndarray, np.ndarray]] = {}


def _read_npz(p: Path) -> tuple[np.ndarray, np.ndarray]:
    try:
        with np.load(p, allow_pickle=False) as z:
            missing = [k for k in ("t", "w") if k not in z.files]
            if missing:
                raise LarConfigError(f"{p}: an .npz series needs arrays t (n,) and w (n, 3); "
                                     f"missing {', '.join(missing)}")
            t, w = z["t"], z["w"]
            if not (np.issubdtype(t.dtype, np.number) and np.issubdtype(w.dtype, np.number)):
                raise LarConfigError(f"{p}: arrays t and w must hold numbers")
            t, w = np.asarray(t, float), np.asarray(w, float)
    except LarConfigError:
        raise
    except Exception as exc:  # not a zip, a pickled array, a truncated member
        raise LarConfigError(f"{p}: not a readable .npz archive ({type(exc).__name__})"
                             ) from None
    if t.ndim != 1 or w.shape != (len(t), 3):
        raise LarConfigError(f"{p}: expected t of shape (n,) and w of shape (n, 3), got "
                             f"{t.shape} and {w.shape}")
    return t, w


def _read_csv(p: Path) -> tuple[np.ndarray, np.ndarray]:
    """The rows of a series CSV; the header checked, each row four numbers."""
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise LarConfigError(f"{p}: cannot read ({exc.strerror or type(exc).__name__})"
                             ) from None
    if b"\0" in raw:
        raise LarConfigError(f"{p}: a binary file, not a CSV text file")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise LarConfigError(f"{p}: not UTF-8 text (byte {exc.start}), not a CSV file"
                             ) from None
    data = _fast_rows(text)
    if data is None:  # something is wrong: find the line and say what, without its text
        data = _checked_rows(p, text)
    return data[:, 0], data[:, 1:4]


def _fast_rows(text: str) -> np.ndarray | None:
    """The (n, 4) data of a well-formed series CSV (NumPy's parser), else None."""
    lines = text.splitlines()
    for k, line in enumerate(lines):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        if tuple(c.strip() for c in stripped.split(",")) not in (SERIES_COLUMNS, _SHORT_COLUMNS):
            return None
        try:
            with warnings.catch_warnings():  # "input contained no data": said below
                warnings.simplefilter("ignore")
                data = np.loadtxt(io.StringIO("\n".join(lines[k + 1:])), delimiter=",",
                                  comments="#", ndmin=2, dtype=float)
        except ValueError:
            return None
        ok = data.ndim == 2 and data.shape[0] >= 1 and data.shape[1] == 4
        return data if ok and bool(np.all(np.isfinite(data))) else None
    return None


def _checked_rows(p: Path, text: str) -> np.ndarray:
    """The rows of a series CSV checked one by one; raises naming the first bad line."""
    header_seen = False
    rows: list[list[float]] = []
    for number, fields in _csv_rows(p, text):
        cells = [c.strip() for c in fields]
        if not header_seen:
            if tuple(cells) not in (SERIES_COLUMNS, _SHORT_COLUMNS):
                raise LarConfigError(
                    f"{p}: line {number}: not the header {','.join(SERIES_COLUMNS)} that a "
                    f"series CSV starts with (after any # comment lines)")
            header_seen = True
            continue
        if len(cells) != 4:
            raise LarConfigError(f"{p}: line {number}: expected 4 numbers "
                                 f"({', '.join(SERIES_COLUMNS)}), got {len(cells)} fields")
        row: list[float] = []
        for name, cell in zip(SERIES_COLUMNS, cells, strict=True):
            try:
                value = float(cell)
            except ValueError:
                raise LarConfigError(f"{p}: line {number}, column {name}: not a number"
                                     ) from None
            if not math.isfinite(value):
                raise LarConfigError(f"{p}: line {number}, column {name}: not finite "
                                     "(NaN or infinity)")
            row.append(value)
        rows.append(row)
    if not header_seen:
        raise LarConfigError(f"{p}: empty, expected the header {','.join(SERIES_COLUMNS)} "
                             "and at least one row")
    if not rows:
        raise LarConfigError(f"{p}: no data rows after the header")
    return np.array(rows, dtype=float)


def _csv_rows(p: Path, text: str) -> list[tuple[int, list[str]]]:
    """(line number, fields) of every line that is not blank nor a ``#`` comment."""
    out: list[tuple[int, list[str]]] = []
    reader = csv.reader(io.StringIO(text))
    try:
        for fields in reader:
            if not fields or not "".join(fields).strip() or fields[0].lstrip().startswith("#"):
                continue
            out.append((reader.line_num, fields))
    except csv.Error:
        raise LarConfigError(f"{p}: line {reader.line_num}: not valid CSV") from None
    return out


def _check_values(p: Path, t: np.ndarray, w: np.ndarray) -> None:
    """At least one sample, finite values, strictly increasing times (samples counted
    from 1 in the messages)."""
    if len(t) < 1:
        raise LarConfigError(f"{p}: no samples")
    finite = np.isfinite(t) & np.all(np.isfinite(w), axis=1)
    if not np.all(finite):
        k = int(np.argmax(~finite))
        raise LarConfigError(f"{p}: sample {k + 1}: not finite (NaN or infinity)")
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0)) + 1
        raise LarConfigError(f"{p}: time must increase strictly (sample {k + 1}: "
                             f"t = {t[k]:g} s after {t[k - 1]:g} s)")
