"""Whole collections: ingest a folder, export an index, the named profiles."""
from __future__ import annotations

import collections
import json
import os
from typing import Callable, Deque, Dict, Iterable, Iterator, List, Optional, Tuple, Union

import numpy as np

from radish_client._errors import ItemError
from radish_client._extractor import Extractor
from radish_client._index import Index
from radish_client._types import Descriptor, Params, ParamsLike

# The extensions `radish ingest` takes from a folder (clients/radish/ingest_command.cc).
MESH_EXTENSIONS = (".off", ".obj", ".ply", ".stl", ".glb", ".gltf", ".dae", ".3mf", ".fbx",
                   ".3ds", ".x", ".dxf")

PathLike = Union[str, "os.PathLike[str]"]


def mesh_files(folder: PathLike) -> List[str]:
    """The mesh files under a folder, recursively, sorted: those of the
    extensions `radish ingest` takes (MESH_EXTENSIONS, any case).

        ingest(ex, ix, mesh_files("models/"))
    """
    found = []
    for root, _, names in os.walk(os.fspath(folder)):
        for name in names:
            if os.path.splitext(name)[1].lower() in MESH_EXTENSIONS:
                found.append(os.path.join(root, name))
    return sorted(found)


def _stem(path: str) -> str:
    return os.path.splitext(os.path.basename(path))[0]


def profile(name: str = "radish") -> Tuple[Params, Dict[str, float]]:
    """(Params, search knobs) of the CLI's --profile NAME.

    Only for filling a new index with a profile other than its default
    (an index then keeps it, and ingest / describe_params / search use it
    without being told). radish: the measured default (docs/retrieval.md):
    align cpca, 26 views, a cube-map G (3 x 3 cells a face) with harmonic
    shell energies (16 x 16, scale 4), compared by the minimum over the 48
    cube poses, square-rooted values, grid 2, gray offset 0.25; searches
    with weight_local 0.6 and context_k 20. paper: spec's paper-exact
    record and distance, every field set:

        params, knobs = profile("paper")
        ingest(ex, ix, paths, params=params)     # a new index: paper's
        ix.search(record=ex.describe("q.obj", params=ix.describe_params()), k=5)
    """
    if name == "radish":
        return (Params(align="cpca", values="sqrt", grid=2, gray_offset=0.25, views=26,
                       cube_cells=3, harmonic_shells=16, harmonic_bands=16,
                       harmonic_scale=4, pose_group=48),
                {"weight_local": 0.6, "context_k": 20})
    if name == "paper":
        return (Params(bin_degrees=30, grid=3, gray_offset=0, image_size=256, align="none",
                       views=13, values="raw", cube_cells=0, harmonic_shells=0,
                       pose_group=1),
                {"weight_local": 0.5, "context_k": 0})
    raise ValueError("profile must be radish or paper, not %r" % (name,))


def ingest(extractor: Extractor, index: Index, paths: Union[PathLike, Iterable[PathLike]],
           id_of: Callable[[str], str] = _stem, upsert: bool = False,
           params: Optional[ParamsLike] = None,
           tags: Union[None, Dict[str, str], Callable[[str], Dict[str, str]]] = None
           ) -> Dict[str, Optional[ItemError]]:
    """Describes mesh files over one DescribeStream and inserts each
    descriptor as it arrives over one Insert stream.

    paths: a folder (its mesh_files), or an iterable of files (a generator
    is read as the streams go). Ids are id_of(path) (the file name without
    its extension by default). params go to the extractor; None: the
    index's profile's (describe_params), or the extractor's defaults for a
    new index. tags: a dict stored with every item, or a function path ->
    dict; search filters on them. Each item also stores its path.
    Returns {path: ItemError or None}: the extractor's error for a mesh it
    could not describe, else the index's answer for its id.

        outcome = ingest(ex, ix, "models/", tags=lambda p: {"cls": p.split("/")[-2]})
        failed = {p: e.message for p, e in outcome.items() if e is not None}
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = mesh_files(paths)
    kind = ""
    if params is None:
        p = index.profile()
        if p is not None:
            params, kind = p.params, p.descriptor_kind
    kind = "" if kind == "hybrid" else kind
    outcome: Dict[str, Optional[ItemError]] = {}
    # Insert answers in request order: each is the oldest inserted path's.
    inserted: Deque[str] = collections.deque()

    def files() -> Iterator[str]:
        for path in paths:  # type: ignore[union-attr]
            yield os.fspath(path)

    def described() -> Iterator[Tuple[str, Descriptor, Dict[str, str]]]:
        for path, record, error in extractor.describe_many(files(), params=params,
                                                           descriptor_kind=kind):
            assert isinstance(path, str)
            if error is not None or record is None:
                outcome[path] = error
                continue
            meta = dict(tags(path) if callable(tags) else (tags or {}))
            meta["path"] = path
            inserted.append(path)
            yield id_of(path), record, meta
    for _, error in index.insert_stream(described(), upsert=upsert):
        outcome[inserted.popleft()] = error
    return outcome


def export(index: Index, out_dir: PathLike) -> int:
    """Writes every stored item to a new folder in `radish export`'s format
    (docs/operations.md "Export format": manifest.json, items.jsonl, g.npy,
    l.npy), which `radish import` loads. Returns the count.

        n = export(ix, "backup")
        g = numpy.load("backup/g.npy", mmap_mode="r")
    """
    from google.protobuf import json_format
    out_dir = os.fspath(out_dir)
    if os.path.exists(out_dir) and os.listdir(out_dir):
        raise ValueError("%s exists and is not empty" % out_dir)
    os.makedirs(out_dir, exist_ok=True)
    stats = index.stats()
    ids: List[str] = []
    g_rows: List[np.ndarray] = []
    l_rows: List[np.ndarray] = []
    template = None
    with open(os.path.join(out_dir, "items.jsonl"), "w") as items:
        for item in index.list(with_descriptors=True):
            d = item.descriptor
            if template is None:
                # The record's fields without its values: what every item shares.
                template = d.to_proto()
                template.ClearField("global")
                template.ClearField("local")
                template.ClearField("facts")
            f = d.facts
            items.write(json.dumps({
                "id": item.id,
                "metadata": dict(sorted(item.metadata.items())),
                "facts": {"vertices": f.vertices, "triangles": f.triangles,
                          "total_area": f.total_area,
                          "bounding_ball": list(f.center) + [f.radius]}}) + "\n")
            ids.append(item.id)
            g_rows.append(d.global_part)
            l_rows.append(d.local)
    g_size = len(g_rows[0]) if g_rows else 0
    l_size = len(l_rows[0]) if l_rows else 0
    np.save(os.path.join(out_dir, "g.npy"),
            np.stack(g_rows) if g_rows else np.zeros((0, 0), np.float32))
    np.save(os.path.join(out_dir, "l.npy"),
            np.stack(l_rows) if l_rows else np.zeros((0, 0), np.float32))
    manifest: Dict[str, object] = {
        "format": "radish-export/1", "count": len(ids), "g_size": g_size, "l_size": l_size,
        "record": json_format.MessageToDict(template, preserving_proto_field_name=True)
        if template is not None else {}}
    if stats.profile is not None:
        manifest["profile"] = {"name": stats.profile.name,
                               "weight_local": stats.profile.weight_local,
                               "context_k": stats.profile.context_k}
    with open(os.path.join(out_dir, "manifest.json"), "w") as out:
        json.dump(manifest, out, indent=2)
    return len(ids)
