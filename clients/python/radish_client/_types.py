"""The typed values of radish_client: what its calls take and return.

Each wraps one radish.v1 message (to_proto / from_proto convert), so callers
never handle a protobuf: enums are lower-case strings, optional fields None,
descriptors numpy float32 arrays.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np

from radish_client._proto.radish.v1 import descriptor_pb2, index_pb2

# Enum values as the names callers write; the proto's UNSPECIFIED is None.
_ALIGN = {descriptor_pb2.ALIGNMENT_NONE: "none", descriptor_pb2.ALIGNMENT_PCA: "pca",
          descriptor_pb2.ALIGNMENT_CPCA: "cpca"}
_VALUES = {descriptor_pb2.VALUES_RAW: "raw", descriptor_pb2.VALUES_SQRT: "sqrt"}
_NORMALISATION = {index_pb2.NORMALISATION_GLOBAL: "global",
                  index_pb2.NORMALISATION_PER_QUERY: "per_query"}
_COMPONENT = {index_pb2.COMPONENT_HYBRID: "hybrid", index_pb2.COMPONENT_GLOBAL: "global",
              index_pb2.COMPONENT_LOCAL: "local"}


def _enum_value(names: Dict[int, str], name: Union[None, str, int], what: str) -> int:
    """The proto enum value of `name` (None: UNSPECIFIED, 0); a proto enum
    value (int) is taken as it is."""
    if name is None:
        return 0
    if isinstance(name, int) and (name == 0 or name in names):
        return name
    for value, known in names.items():
        if known == name:
            return value
    raise ValueError("%s must be one of %s, not %r" % (what, ", ".join(names.values()), name))


# DescriptorParams' `optional` scalars, in field order.
_OPTIONAL_SCALARS = ("bin_degrees", "grid", "gray_offset", "image_size", "views",
                     "cube_cells", "harmonic_shells", "harmonic_bands", "harmonic_scale",
                     "pose_group")


@dataclass(frozen=True)
class Params:
    """The descriptor's parameters (radish.v1.DescriptorParams).

    In a request a field left None takes the extractor's default (the
    radish profile); a field set, even to 0, is that value. In a
    Descriptor the server sets every field but frames (empty: one frame).
    align: "none", "pca" or "cpca"; values: "raw" or "sqrt"; frames: the
    alignments of a multi-frame record.

        Params(align="pca")                      # the rest: the defaults
        ex.describe("chair.obj", params=Params(views=13, pose_group=1))
    """
    bin_degrees: Optional[float] = None
    grid: Optional[int] = None
    gray_offset: Optional[float] = None
    image_size: Optional[int] = None
    align: Optional[str] = None
    views: Optional[int] = None
    frames: Tuple[str, ...] = ()
    values: Optional[str] = None
    cube_cells: Optional[int] = None
    harmonic_shells: Optional[int] = None
    harmonic_bands: Optional[int] = None
    harmonic_scale: Optional[float] = None
    pose_group: Optional[int] = None

    def to_proto(self) -> descriptor_pb2.DescriptorParams:
        """The radish.v1.DescriptorParams, for code that calls the stubs.

            Params(views=13).to_proto().views   # 13
        """
        p = descriptor_pb2.DescriptorParams(
            align=_enum_value(_ALIGN, self.align, "align"),
            values=_enum_value(_VALUES, self.values, "values"),
            frames=[_enum_value(_ALIGN, f, "frames") for f in self.frames])
        for name in _OPTIONAL_SCALARS:
            value = getattr(self, name)
            if value is not None:
                setattr(p, name, value)
        return p

    @staticmethod
    def from_proto(p: descriptor_pb2.DescriptorParams) -> "Params":
        """Params of a radish.v1.DescriptorParams (unset fields None).

            Params.from_proto(descriptor_pb2.DescriptorParams(grid=2)).grid  # 2
        """
        scalars = {name: getattr(p, name) if p.HasField(name) else None
                   for name in _OPTIONAL_SCALARS}
        return Params(align=_ALIGN.get(p.align), values=_VALUES.get(p.values),
                      frames=tuple(_ALIGN.get(f, str(f)) for f in p.frames), **scalars)


ParamsLike = Union[Params, descriptor_pb2.DescriptorParams]


def params_proto(params: Optional[ParamsLike]) -> descriptor_pb2.DescriptorParams:
    """A request's DescriptorParams from Params, a proto, or None (defaults)."""
    if params is None:
        return descriptor_pb2.DescriptorParams()
    if isinstance(params, Params):
        return params.to_proto()
    return params


@dataclass(frozen=True)
class MeshFacts:
    """Facts about a described mesh as read, in the file's units: referenced
    vertices, triangles after triangulation, total area, and the minimum
    enclosing ball (centre, radius).

        d = ex.describe("chair.obj")
        print(d.facts.triangles, d.facts.radius)
    """
    vertices: int = 0
    triangles: int = 0
    total_area: float = 0.0
    center: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 0.0

    @staticmethod
    def from_proto(f: descriptor_pb2.MeshFacts) -> "MeshFacts":
        """MeshFacts of a radish.v1.MeshFacts."""
        b = f.bounding_ball
        return MeshFacts(f.vertices, f.triangles, f.total_area,
                         (b.center_x, b.center_y, b.center_z), b.radius)

    def to_proto(self) -> descriptor_pb2.MeshFacts:
        """The radish.v1.MeshFacts."""
        x, y, z = self.center
        return descriptor_pb2.MeshFacts(
            vertices=self.vertices, triangles=self.triangles, total_area=self.total_area,
            bounding_ball=descriptor_pb2.Ball(center_x=x, center_y=y, center_z=z,
                                              radius=self.radius))


def _vector(values: Any, name: str) -> np.ndarray:
    a = np.ascontiguousarray(values, dtype=np.float32)
    if a.ndim != 1:
        raise ValueError("%s must be one-dimensional, not of shape %s" % (name, a.shape))
    return a


@dataclass(frozen=True, eq=False, repr=False)
class Descriptor:
    """A descriptor record (radish.v1.Descriptor): G and L as float32 numpy
    arrays, with what identifies them.

    global_part: G (`global` is a Python keyword); local: L, empty for a
    baseline's record. version: "radish-rd/1" for the hybrid, e.g.
    "radish-d2/1" for a baseline, whose identity is params_key (empty for
    the hybrid, whose identity is its params). metric: "mean_l1" or "l2".
    Arrays are taken as given (converted to float32 once); two Descriptors
    are equal when every field and every value is.

    Build one from arrays to insert it; its params must be the index's:

        d = Descriptor(g, l, params=ix.describe_params())
        ix.insert([("mine", d)])
        assert ix.get("mine").descriptor == d
    """
    global_part: np.ndarray
    local: np.ndarray
    version: str = "radish-rd/1"
    params: Params = field(default_factory=Params)
    facts: MeshFacts = field(default_factory=MeshFacts)
    params_key: str = ""
    metric: str = "mean_l1"

    def __post_init__(self) -> None:
        # Frozen: the conversion goes around the dataclass's __setattr__.
        object.__setattr__(self, "global_part", _vector(self.global_part, "global_part"))
        object.__setattr__(self, "local", _vector(self.local, "local"))
        if self.metric not in ("mean_l1", "l2"):
            raise ValueError("metric must be mean_l1 or l2, not %r" % (self.metric,))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Descriptor):
            return NotImplemented
        for f in fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if isinstance(a, np.ndarray):
                if a.shape != b.shape or not np.array_equal(a, b):
                    return False
            elif a != b:
                return False
        return True

    __hash__ = None  # type: ignore[assignment]  # mutable arrays inside

    def __repr__(self) -> str:
        return ("Descriptor(version=%r, global_part=<%d floats>, local=<%d floats>, "
                "params_key=%r, metric=%r, params=%r, facts=%r)" % (
                    self.version, self.global_part.size, self.local.size,
                    self.params_key, self.metric, self.params, self.facts))

    @staticmethod
    def from_proto(d: descriptor_pb2.Descriptor) -> "Descriptor":
        """The Descriptor of a radish.v1.Descriptor (values copied once).

            Descriptor.from_proto(stub.Describe(request).record)
        """
        g = getattr(d, "global")
        return Descriptor(
            global_part=np.fromiter(g, dtype=np.float32, count=len(g)),
            local=np.fromiter(d.local, dtype=np.float32, count=len(d.local)),
            version=d.version, params=Params.from_proto(d.params),
            facts=MeshFacts.from_proto(d.facts), params_key=d.params_key,
            metric="l2" if d.metric == descriptor_pb2.METRIC_L2 else "mean_l1")

    def to_proto(self) -> descriptor_pb2.Descriptor:
        """The radish.v1.Descriptor, for code that calls the stubs.

            request = index_pb2.InsertRequest(id="a", record=d.to_proto())
        """
        p = descriptor_pb2.Descriptor(
            version=self.version, params=self.params.to_proto(),
            facts=self.facts.to_proto(), params_key=self.params_key,
            # Mean L1 stays unset, as the services write it.
            metric=descriptor_pb2.METRIC_L2 if self.metric == "l2" else 0)
        getattr(p, "global").extend(self.global_part.tolist())
        p.local.extend(self.local.tolist())
        return p


DescriptorLike = Union[Descriptor, descriptor_pb2.Descriptor]


def descriptor_proto(d: DescriptorLike) -> descriptor_pb2.Descriptor:
    """A request's radish.v1.Descriptor from a Descriptor or a proto."""
    return d.to_proto() if isinstance(d, Descriptor) else d


def as_arrays(descriptor: DescriptorLike) -> Tuple[np.ndarray, np.ndarray]:
    """(G, L) of a descriptor as float32 numpy arrays: a Descriptor's
    global_part and local (kept from the untyped API; a radish.v1.Descriptor
    works too).

        g, l = as_arrays(ex.describe("chair.obj"))
    """
    if not isinstance(descriptor, Descriptor):
        descriptor = Descriptor.from_proto(descriptor)
    return descriptor.global_part, descriptor.local


@dataclass(frozen=True)
class Item:
    """A stored item, as Index.get and Index.list return it: its id, its
    descriptor and its payload (the metadata it was inserted with: path,
    tags). From a list without with_descriptors the descriptor's arrays are
    empty (its version, params and facts are there).

        item = ix.get("chair")
        print(item.id, item.metadata["path"], item.descriptor.global_part.shape)
    """
    id: str
    descriptor: Descriptor
    metadata: Dict[str, str] = field(default_factory=dict)

    @staticmethod
    def from_proto(r: index_pb2.GetResponse) -> "Item":
        """The Item of a radish.v1.GetResponse."""
        return Item(r.id, Descriptor.from_proto(r.record), dict(r.metadata))


@dataclass(frozen=True)
class Profile:
    """What an index is for (radish.v1.IndexProfile), kept for its life:
    the records it takes and how a search ranks by default.

    name: "radish", "paper" or "custom"; descriptor_version and params_key
    the records' identity; descriptor_kind the extractor's name for them
    ("hybrid", "d2", ...); params: what describes such records;
    weight_local and context_k: the default ranking (context_k 0: plain).

        p = ix.profile()
        if p is not None:
            print(p.name, p.weight_local, p.context_k)
    """
    name: str
    descriptor_version: str
    params_key: str
    descriptor_kind: str
    params: Params
    weight_local: float
    context_k: int

    @staticmethod
    def from_proto(p: index_pb2.IndexProfile) -> "Profile":
        """The Profile of a radish.v1.IndexProfile."""
        return Profile(p.name, p.descriptor_version, p.params_key, p.descriptor_kind,
                       Params.from_proto(p.params), p.weight_local, p.context_k)


@dataclass(frozen=True)
class Stats:
    """An index's figures (radish.v1.StatsResponse).

    count: items stored. descriptor_version, params, params_key: the
    identity the index is locked to (empty, None, empty while it is empty).
    max_global, max_local: the normalisers M_g, M_l (an approximation above
    the exact limit when normalisers_approximate; stale after deletes until
    recomputed when normalisers_stale). prefilter: e.g.
    "flann-kdtree:trees=4,checks=128", over prefilter_items points, with
    pending_items written since and scanned exactly. memory_bytes (an
    estimate), data_dir, log_bytes (the write-ahead log), snapshot_bytes,
    max_k (the largest k a search takes), recovery (what opening the data
    found), context_radii (items with a cached contextual radius) and how far
    those lag the stored set: context_pending_writes (writes not reflected
    yet), context_recomputing (a whole recomputation queued or running),
    context_normalisers_differ (measured under older normalisers),
    context_recomputations and context_last_recompute_seconds; profile
    (None while the index has none).

        s = ix.stats()
        print(s.count, s.profile.name if s.profile else "no profile yet")
    """
    count: int
    descriptor_version: str
    params: Optional[Params]
    params_key: str
    max_global: float
    max_local: float
    normalisers_approximate: bool
    normalisers_stale: bool
    prefilter: str
    prefilter_items: int
    pending_items: int
    memory_bytes: int
    data_dir: str
    log_bytes: int
    snapshot_bytes: int
    max_k: int
    recovery: str
    context_radii: int
    context_pending_writes: int
    context_recomputing: bool
    context_normalisers_differ: bool
    context_recomputations: int
    context_last_recompute_seconds: float
    profile: Optional[Profile]

    @staticmethod
    def from_proto(s: index_pb2.StatsResponse) -> "Stats":
        """The Stats of a radish.v1.StatsResponse."""
        return Stats(
            count=s.count, descriptor_version=s.descriptor_version,
            params=Params.from_proto(s.params) if s.HasField("params") else None,
            params_key=s.params_key, max_global=s.max_global, max_local=s.max_local,
            normalisers_approximate=s.normalisers_approximate,
            normalisers_stale=s.normalisers_stale, prefilter=s.prefilter,
            prefilter_items=s.prefilter_items, pending_items=s.pending_items,
            memory_bytes=s.memory_bytes, data_dir=s.data_dir, log_bytes=s.log_bytes,
            snapshot_bytes=s.snapshot_bytes, max_k=s.max_k, recovery=s.recovery,
            context_radii=s.context_radii,
            context_pending_writes=s.context_pending_writes,
            context_recomputing=s.context_recomputing,
            context_normalisers_differ=s.context_normalisers_differ,
            context_recomputations=s.context_recomputations,
            context_last_recompute_seconds=s.context_last_recompute_seconds,
            profile=Profile.from_proto(s.profile) if s.HasField("profile") else None)


@dataclass(frozen=True)
class Hit:
    """One search result, in rank order (1-based rank): distance is the
    ranked component's (normalised; contextual when the index ranks
    contextually), d_global and d_local the raw distances, metadata the
    item's payload when the search asked for it (with_payload=True).

        for hit in ix.search(id="chair", k=5, with_payload=True):
            print(hit.rank, hit.id, hit.distance, hit.metadata.get("path"))
    """
    rank: int
    id: str
    distance: float
    d_global: float
    d_local: float
    metadata: Dict[str, str] = field(default_factory=dict)

    @staticmethod
    def from_proto(r: index_pb2.SearchResult) -> "Hit":
        """The Hit of a radish.v1.SearchResult."""
        return Hit(r.rank, r.id, r.distance, r.d_global, r.d_local, dict(r.metadata))
