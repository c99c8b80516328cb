"""Byte-identical outputs: the one date a build writes, and canonical STEP, 3MF and DXF bytes.

Two builds of the same design with the same library versions give the same bytes. Where a file
format wants a date (the STEP header, the 3MF zip entries, the DXF header, the PDF info) it is
:func:`build_date`: ``SOURCE_DATE_EPOCH`` when set (the reproducible-builds convention), else
the fixed date :data:`DEFAULT_DATE` (a design file carries no date; the clock is never read).

What the libraries leave to chance, and what is done about it:

* OpenCascade's STEP writer emits the colour (presentation) entities of an assembly in the
  order of a hash map keyed by shape addresses. :func:`canonical_step` re-emits that tail of
  the DATA section in an order computed from the entities' content and renumbers it; the
  geometry before it is already written in assembly order. It also names each PRODUCT after
  its BOM item (OCCT names a shared product after its last instance).
* ezdxf writes the clock into ``$TDCREATE``/``$TDUPDATE``, random GUIDs, a time-stamped
  marker, and the CLASSES section in the order of a Python ``set`` (string hashing is salted
  per process). :func:`new_dxf` and :func:`dxf_text` write with ezdxf's fixed-metadata option, puts our date into
  the header and sorts the CLASS entries.
* ``zipfile`` stamps each entry with the clock; :func:`zip_bytes` gives every entry the date.

Knows nothing of designs. Imports the standard library only (ezdxf lazily, for DXF).
"""
from __future__ import annotations

import io
import os
import re
import zipfile
from datetime import datetime, timezone

__all__ = ["DEFAULT_DATE", "build_date", "canonical_step", "date_tag", "dxf_text", "new_dxf",
           "step_timestamp", "zip_bytes"]

#: the date written into files when SOURCE_DATE_EPOCH is not set
DEFAULT_DATE = datetime(2000, 1, 1, tzinfo=timezone.utc)


def build_date() -> datetime:
    """``SOURCE_DATE_EPOCH`` (seconds since 1970, UTC) when set and valid, else :data:`DEFAULT_DATE`."""
    raw = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    if raw:
        try:
            return datetime.fromtimestamp(int(raw), tz=timezone.utc)
        except (ValueError, OverflowError, OSError):
            from ..errors import DesignError
            raise DesignError("SOURCE_DATE_EPOCH", f"{raw!r} is not a whole number of seconds "
                              "since 1970-01-01 UTC") from None
    return DEFAULT_DATE


def date_tag() -> str:
    """'' for the default date, else '-<epoch>': part of the cache names of dated files."""
    d = build_date()
    return "" if d == DEFAULT_DATE else f"-{int(d.timestamp())}"


def step_timestamp() -> str:
    """The STEP header's time stamp (ISO 8601, seconds, no zone: what OCCT writes)."""
    return build_date().strftime("%Y-%m-%dT%H:%M:%S")


def zip_bytes(entries: list[tuple[str, str | bytes]], *, level: int = 1) -> bytes:
    """A deflated zip of ``entries`` [(name, data)] in the given order, every entry dated
    :func:`build_date` (zip dates start in 1980: earlier dates are written as 1980-01-01)."""
    d = build_date()
    dt = (max(d.year, 1980), d.month, d.day, d.hour, d.minute, d.second) if d.year >= 1980 else \
        (1980, 1, 1, 0, 0, 0)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED, compresslevel=level) as z:
        for name, data in entries:
            info = zipfile.ZipInfo(name, date_time=dt)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            info.create_system = 3
            z.writestr(info, data, compresslevel=level)
    return buf.getvalue()


# ----------------------------------------------------------------------------- DXF
def _julian(d: datetime) -> float:
    """AutoCAD's date: Julian day number plus the fraction of the day."""
    return d.timestamp() / 86400.0 + 2440587.5


def new_dxf(**kw):
    """``ezdxf.new(**kw)`` with ezdxf's fixed metadata (its 'created by' marker carries no
    clock time)."""
    import ezdxf
    old = ezdxf.options.write_fixed_meta_data_for_testing
    ezdxf.options.write_fixed_meta_data_for_testing = True
    try:
        return ezdxf.new(**kw)
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = old


def dxf_text(doc) -> str:
    """The DXF text of an ezdxf document, the same for the same entities: fixed GUIDs and
    marker, :func:`build_date` in the header, CLASS entries sorted."""
    import ezdxf
    for t in sorted(doc.entitydb.dxf_types_in_use()):
        doc.classes.add_class(t)
    old = ezdxf.options.write_fixed_meta_data_for_testing
    ezdxf.options.write_fixed_meta_data_for_testing = True
    try:
        buf = io.StringIO()
        doc.write(buf)
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = old
    text = buf.getvalue()
    jd = f"{_julian(build_date()):.10f}".rstrip("0").rstrip(".")
    for var in ("$TDCREATE", "$TDUCREATE", "$TDUPDATE", "$TDUUPDATE"):
        text = re.sub(rf"(\n{re.escape(var)}\n 40\n)[^\n]*", lambda m: m.group(1) + jd, text, count=1)
    return _sort_classes(text)


def _sort_classes(text: str) -> str:
    m = re.search(r"  0\nSECTION\n  2\nCLASSES\n(.*?)(  0\nENDSEC\n)", text, re.S)
    if m is None:
        return text
    body = m.group(1)
    blocks = ["  0\nCLASS\n" + b for b in body.split("  0\nCLASS\n") if b]
    if "".join(blocks) != body:   # not the layout we know: leave it
        return text
    return text[:m.start(1)] + "".join(sorted(blocks)) + text[m.end(1):]


# ----------------------------------------------------------------------------- STEP
_ENTITY = re.compile(r"#(\d+)\s*=\s*((?:[^;']|'(?:[^']|'')*')*);", re.S)
_REF = re.compile(r"#(\d+)")
_STRING = re.compile(r"'(?:[^']|'')*'")
_PRODUCT = re.compile(r"^PRODUCT\('((?:[^']|'')*)','((?:[^']|'')*)'")


def _refs(body: str) -> list[int]:
    """Entity references of an entity's text, in order, ignoring text inside strings."""
    return [int(x) for x in _REF.findall(_STRING.sub("''", body))]


def canonical_step(text: str, product_names: dict[str, str] | None = None) -> str:
    """STEP text with the presentation tail in a content order and renumbered, and PRODUCT
    names replaced by ``product_names`` {name OCCT wrote: name wanted}.

    The tail is everything from the first MECHANICAL_DESIGN_GEOMETRIC_PRESENTATION_REPRESENTATION
    on; nothing before it may reference it (else the text is returned with the names only)."""
    head, sep, rest = text.partition("\nDATA;\n")
    data, sep2, foot = rest.partition("\nENDSEC;\n")
    if not sep or not sep2:
        return text
    ents = [(int(m.group(1)), m.group(2).strip()) for m in _ENTITY.finditer(data)]
    if product_names:
        def rename(body):
            m = _PRODUCT.match(body)
            if m and m.group(1) in product_names:
                new = product_names[m.group(1)].replace("'", "''")
                return f"PRODUCT('{new}','{new}'" + body[m.end():]
            return body
        ents = [(i, rename(b)) for i, b in ents]
    first = next((i for i, b in ents if b.startswith("MECHANICAL_DESIGN_GEOMETRIC_PRESENTATION_"
                                                      "REPRESENTATION")), None)
    if first is not None:
        tail = {i: b for i, b in ents if i >= first}
        head_ents = [(i, b) for i, b in ents if i < first]
        if all(r < first for _, b in head_ents for r in _refs(b)):
            ents = head_ents + _renumber_tail(tail, first)
    out = [f"#{i} = {b};" for i, b in ents]
    return head + sep + "\n".join(out) + sep2 + foot


_MDGPR = "MECHANICAL_DESIGN_GEOMETRIC_PRESENTATION_REPRESENTATION"
_SET = re.compile(r"(" + _MDGPR + r"\('(?:[^']|'')*',\()([^)]*)(\).*)", re.S)


def _renumber_tail(tail: dict[int, str], first: int) -> list[tuple[int, str]]:
    """The tail's entities in an order fixed by their content, renumbered from ``first``.

    An entity's signature is its text with every reference into the tail replaced by the
    referenced entity's signature (references before the tail stay: they are stable). A
    MDGPR's item set (a SET: its order carries no meaning in STEP) is sorted by signature.
    The roots (MDGPRs) are visited in signature order, depth first."""
    sig: dict[int, str] = {}
    bodies = dict(tail)

    def sub(text: str) -> str:
        return _REF.sub(lambda m: ("(" + signature(int(m.group(1))) + ")")
                        if int(m.group(1)) in tail else m.group(0), text)

    def signature(i: int) -> str:
        if i not in sig:
            sig[i] = "?"   # a cycle (none expected) reads as '?'
            b = tail[i]
            m = _SET.match(b)
            if m:
                items = sorted((int(x) for x in _REF.findall(m.group(2))),
                               key=lambda r: (sub(f"#{r}"), r))
                bodies[i] = m.group(1) + ",".join(f"#{r}" for r in items) + m.group(3)
            sig[i] = sub(bodies[i])
        return sig[i]

    for i in tail:
        signature(i)
    roots = sorted((i for i in tail if tail[i].startswith(_MDGPR)), key=lambda i: (sig[i], i))
    order: list[int] = []
    seen: set[int] = set()

    def visit(i: int) -> None:
        stack = [i]
        while stack:
            j = stack.pop()
            if j in seen or j not in tail:
                continue
            seen.add(j)
            order.append(j)
            stack.extend(reversed([r for r in _refs(bodies[j]) if r in tail]))

    for r in roots:
        visit(r)
    for i in sorted(tail, key=lambda i: (sig[i], i)):   # anything not reached from a root
        visit(i)
    new = {old: first + k for k, old in enumerate(order)}
    return [(new[o], _REF.sub(lambda m: f"#{new.get(int(m.group(1)), int(m.group(1)))}", bodies[o]))
            for o in order]
