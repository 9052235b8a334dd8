"""Every public callable has a numpydoc docstring whose Parameters match its signature.

The public API is every name in the ``__all__`` of every module under ``solderpaste`` (audited
in the module that defines it) and the public methods of the public classes. A model class
(:class:`~solderpaste.core.model.Model`) takes its declared ``parameters`` as keywords, so its
class docstring is checked against those, not against ``__init__(**params)``.

Three rules (STYLE.md: "Docstrings are the documentation"):

(a) a public callable has a docstring;
(b) a name documented under Parameters (or Other Parameters) is in the signature: a stale
    entry, or a paragraph left inside the section that numpydoc renders as a parameter, fails;
(c) where a docstring has a Parameters section, every parameter of the signature is in it.

A docstring without a Parameters section (a one-line summary of a one-argument function, or
"Parameters as for :meth:`relative_viscosity`") is not checked by (b) and (c).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
import warnings

import pytest

import solderpaste
from solderpaste.core.model import Model

#: Justified exceptions: ``(qualified name, parameter)`` -> why. Each entry must still be
#: needed (see ``test_allow_list_entries_are_still_needed``). None is needed at present:
#: callables that forward ``*args``/``**kwargs`` (``SerialExecutor.submit``,
#: ``hydrodynamics.X11A``) have no Parameters section, so (c) does not apply to them.
ALLOWED: dict[tuple[str, str], str] = {}

_SECTION = re.compile(r"^(?P<title>[A-Z][A-Za-z ]+)\n-{3,}$", re.M)
_PARAMETER_SECTIONS = ("Parameters", "Other Parameters")


def _modules():
    yield solderpaste
    for info in pkgutil.walk_packages(solderpaste.__path__, "solderpaste."):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield importlib.import_module(info.name)


def public_callables():
    """``(qualified name, object, kind)`` of every public function, class and method."""
    seen = set()
    for module in _modules():
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name, None)
            if obj is None or id(obj) in seen:
                continue
            if module is not solderpaste and getattr(obj, "__module__", None) != module.__name__:
                continue  # a re-export: audited where it is defined
            qualname = f"{module.__name__}.{name}"
            if inspect.isclass(obj):
                seen.add(id(obj))
                yield qualname, obj, "class"
                for attr, member in vars(obj).items():
                    if attr.startswith("_"):
                        continue
                    if isinstance(member, (staticmethod, classmethod)):
                        member = member.__func__
                    if inspect.isfunction(member):
                        yield f"{qualname}.{attr}", member, "method"
            elif inspect.isfunction(obj):
                seen.add(id(obj))
                yield qualname, obj, "function"


def signature_names(obj, kind: str) -> list[str] | None:
    """The parameter names a caller gives (``*args``/``**kwargs`` with their stars)."""
    if kind == "class" and issubclass(obj, Model):
        return [p.name for p in obj.parameters]
    try:
        signature = inspect.signature(obj)
    except (TypeError, ValueError):
        return None
    names = []
    for p in signature.parameters.values():
        if kind == "method" and p.name in ("self", "cls"):
            continue
        star = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "")
        names.append(star + p.name)
    return names


def documented_names(doc: str) -> list[str] | None:
    """The names documented under Parameters and Other Parameters, or None without either.

    An entry is a line at the section's own indentation, ``name : type`` or ``name``; several
    names may share an entry (``low, high : float``). Any other unindented line inside the
    section (a paragraph that should stand before it) counts as an entry too, as numpydoc
    renders it, so that (b) catches it.
    """
    doc = inspect.cleandoc(doc)
    headers = list(_SECTION.finditer(doc))
    found = None
    for i, header in enumerate(headers):
        if header.group("title") not in _PARAMETER_SECTIONS:
            continue
        end = headers[i + 1].start() if i + 1 < len(headers) else len(doc)
        found = found or []
        for line in doc[header.end():end].splitlines():
            if line.strip() and not line[0].isspace():
                head = line.split(" : ", 1)[0].strip()
                found += [n.strip() for n in head.split(",") if n.strip()]
    return found


def docstring_gaps(qualname: str, obj, kind: str) -> list[str]:
    """The rule violations of one callable, as readable lines."""
    doc = obj.__doc__ if kind == "class" else inspect.getdoc(obj)
    if not doc or not doc.strip():
        return [f"{qualname}: no docstring (a)"]
    params = signature_names(obj, kind)
    documented = documented_names(doc)
    if params is None or documented is None:
        return []
    given = {p.lstrip("*") for p in params}
    doc_names = {d.lstrip("*") for d in documented}
    gaps = [f"{qualname}: documents {d!r}, which is not a parameter (b)"
            for d in documented if d.lstrip("*") not in given
            and (qualname, d) not in ALLOWED]
    gaps += [f"{qualname}: parameter {p!r} is not under Parameters (c)"
             for p in params if p.lstrip("*") not in doc_names
             and (qualname, p) not in ALLOWED]
    return gaps


@pytest.fixture(scope="module")
def api():
    return list(public_callables())


def test_the_public_api_is_found(api):
    names = {q for q, _, _ in api}
    # A sample across the layers: if these are missing the enumeration itself is broken.
    for expected in ("solderpaste.run", "solderpaste.load",
                     "solderpaste.core.viscosity.ViscosityModel.relative_viscosity",
                     "solderpaste.core.distribution.SizeDistribution",
                     "solderpaste.core.resistance.PairResistance.squeeze",
                     "solderpaste.io.archive.save"):
        assert expected in names
    assert len(api) > 500


def test_every_public_callable_has_a_docstring(api):
    missing = [g for q, o, k in api for g in docstring_gaps(q, o, k) if g.endswith("(a)")]
    assert missing == []


def test_documented_parameters_are_in_the_signature(api):
    stale = [g for q, o, k in api for g in docstring_gaps(q, o, k) if g.endswith("(b)")]
    assert stale == []


def test_a_parameters_section_documents_every_parameter(api):
    undocumented = [g for q, o, k in api for g in docstring_gaps(q, o, k) if g.endswith("(c)")]
    assert undocumented == []


def test_allow_list_entries_are_still_needed(api):
    by_name = {q: (o, k) for q, o, k in api}
    for (qualname, param), why in ALLOWED.items():
        assert why, f"say why {qualname}: {param} is allowed"
        obj, kind = by_name[qualname]
        doc = obj.__doc__ if kind == "class" else inspect.getdoc(obj)
        documented = {d.lstrip("*") for d in documented_names(doc) or ()}
        in_signature = param.lstrip("*") in {p.lstrip("*")
                                              for p in signature_names(obj, kind) or ()}
        assert in_signature != (param.lstrip("*") in documented), (qualname, param)


def test_the_check_catches_a_stale_entry_and_a_stray_paragraph():
    def area(width, height):
        """Area [m2].

        Parameters
        ----------
        width : float [m]
        depth : float [m]

        A paragraph that belongs above the section.
        """

    gaps = docstring_gaps("area", area, "function")
    assert "area: documents 'depth', which is not a parameter (b)" in gaps
    assert any("A paragraph" in g and g.endswith("(b)") for g in gaps)
    assert "area: parameter 'height' is not under Parameters (c)" in gaps
