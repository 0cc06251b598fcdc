"""A neutral Mitsuba scene tree, and its two writers: the XML text and the `mitsuba.load_dict` dict.

The exporter builds one tree of plain Python values (`Node` dicts with a "type", `Rgb`, `Point`,
`Matrix`, numbers, strings, file paths); both outputs are printed from it, so the XML file and the
dict can never describe different scenes. Only `to_load_dict` imports Mitsuba.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np
from numpy.typing import NDArray

Node = dict[str, Any]
"""{"type": plugin name, property: value, ...}; nested plugins are Nodes themselves."""

XML_VERSION = "3.0.0"

# The XML tag of every plugin the exporter emits (Mitsuba's plugin families). The integrators are the
# ones Mitsuba builds as plugins that render without nested plugins or parameters (`fddc mitsuba
# --integrator` offers these; INTEGRATORS below).
PLUGIN_TAG: dict[str, str] = {
    "scene": "scene",
    **{name: "integrator" for name in ("direct", "path", "volpath", "volpathmis", "ptracer", "depth")},
    "perspective": "sensor",
    "hdrfilm": "film",
    "box": "rfilter", "gaussian": "rfilter",
    "independent": "sampler",
    "sphere": "shape", "cylinder": "shape", "disk": "shape", "rectangle": "shape",
    "linearcurve": "shape", "bsplinecurve": "shape", "ply": "shape",
    "diffuse": "bsdf", "blendbsdf": "bsdf", "roughconductor": "bsdf", "twosided": "bsdf",
    "bitmap": "texture",
    "area": "emitter", "point": "emitter", "constant": "emitter",
}

#: Integrator plugins an export may name.
INTEGRATORS = tuple(name for name, tag in PLUGIN_TAG.items() if tag == "integrator")


@dataclass(frozen=True)
class Rgb:
    value: tuple[float, float, float]


@dataclass(frozen=True)
class Point:
    value: tuple[float, float, float]


@dataclass(frozen=True)
class Matrix:
    """A 4x4 to_world transform (row-major as Mitsuba prints it)."""

    value: NDArray[np.float64]

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Matrix) and np.array_equal(self.value, other.value)

    def __hash__(self) -> int:
        return hash(self.value.tobytes())


@dataclass(frozen=True)
class File:
    """A resource file: stored as an absolute path, written into XML relative to the XML's folder."""

    path: str


def rgb(v: Any) -> Rgb:
    a = np.asarray(v, dtype=np.float64).reshape(3)
    return Rgb((float(a[0]), float(a[1]), float(a[2])))


def point(v: Any) -> Point:
    a = np.asarray(v, dtype=np.float64).reshape(3)
    return Point((float(a[0]), float(a[1]), float(a[2])))


def matrix(m: Any) -> Matrix:
    a = np.array(m, dtype=np.float64).reshape(4, 4)
    a.setflags(write=False)
    return Matrix(a)


# --------------------------------------------------------------------------- XML


def _num(x: float) -> str:
    return repr(float(x))


def _xml_value(name: str, v: Any, base_dir: str | None, indent: str) -> str:
    n = quoteattr(name)
    if isinstance(v, bool):
        return f'{indent}<boolean name={n} value="{str(v).lower()}"/>\n'
    if isinstance(v, int):
        return f'{indent}<integer name={n} value="{v}"/>\n'
    if isinstance(v, float):
        return f'{indent}<float name={n} value="{_num(v)}"/>\n'
    if isinstance(v, str):
        return f"{indent}<string name={n} value={quoteattr(v)}/>\n"
    if isinstance(v, File):
        path = os.path.relpath(v.path, base_dir) if base_dir else v.path
        return f"{indent}<string name={n} value={quoteattr(path.replace(os.sep, '/'))}/>\n"
    if isinstance(v, Rgb):
        return f'{indent}<rgb name={n} value="{", ".join(_num(c) for c in v.value)}"/>\n'
    if isinstance(v, Point):
        x, y, z = (_num(c) for c in v.value)
        return f'{indent}<point name={n} x="{x}" y="{y}" z="{z}"/>\n'
    if isinstance(v, Matrix):
        flat = " ".join(_num(c) for c in v.value.reshape(-1))
        return f'{indent}<transform name={n}>\n{indent}  <matrix value="{flat}"/>\n{indent}</transform>\n'
    if isinstance(v, dict):
        return _xml_node(v, base_dir, indent, name=name)
    raise TypeError(f"cannot write property {name!r} of type {type(v).__name__} to Mitsuba XML")


def _xml_node(node: Node, base_dir: str | None, indent: str, *, name: str | None = None,
              ident: str | None = None) -> str:
    kind = node["type"]
    tag = PLUGIN_TAG[kind]
    attrs = f' type="{kind}"'
    if ident is not None:
        attrs += f" id={quoteattr(ident)}"
    if name is not None:
        attrs += f" name={quoteattr(name)}"
    body = "".join(_xml_value(k, v, base_dir, indent + "  ") for k, v in node.items() if k != "type")
    if not body:
        return f"{indent}<{tag}{attrs}/>\n"
    return f"{indent}<{tag}{attrs}>\n{body}{indent}</{tag}>\n"


def to_xml(scene: Node, base_dir: str | None) -> str:
    """The scene as Mitsuba 3 XML; top-level children keep their dict keys as ids."""
    if scene.get("type") != "scene":
        raise ValueError("the root node must be a scene")
    out = [f'<?xml version="1.0" encoding="utf-8"?>\n<scene version="{XML_VERSION}">\n']
    for key, child in scene.items():
        if key == "type":
            continue
        if not isinstance(child, dict):
            raise TypeError(f"scene child {key!r} is not a plugin")
        out.append(_xml_node(child, base_dir, "  ", ident=key))
    out.append("</scene>\n")
    return "".join(out)


# --------------------------------------------------------------------------- load_dict


def to_load_dict(scene: Node) -> dict[str, Any]:
    """The tree with Mitsuba types (`ScalarTransform4f`, rgb dicts) for `mitsuba.load_dict`.

    `ScalarTransform4f` is the same class in every variant, so the dict can be loaded under any."""
    from fdd_engine.export.mitsuba_runtime import import_mitsuba

    mi = import_mitsuba()

    def conv(v: Any) -> Any:
        if isinstance(v, dict):
            return {k: conv(x) for k, x in v.items()}
        if isinstance(v, Rgb):
            return {"type": "rgb", "value": list(v.value)}
        if isinstance(v, Point):
            return mi.ScalarPoint3f(*v.value)
        if isinstance(v, Matrix):
            return mi.ScalarTransform4f(v.value.tolist())
        if isinstance(v, File):
            return v.path
        return v

    return conv(scene)
