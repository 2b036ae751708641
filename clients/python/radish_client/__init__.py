"""A minimal Python client for radish-extractor and radish-index.

Install it with `pip install ./clients/python` (a virtual environment made
with --system-site-packages uses Debian's python3-grpcio and
python3-protobuf). The gRPC stubs are generated from radish's .proto files
when the package is built (setup.py, with protoc and grpc_python_plugin from
Debian's protobuf-compiler-grpc), never at import, and nothing generated is
committed.

    from radish_client import Extractor, Index, ingest
    with Extractor("127.0.0.1:50051") as ex, Index("127.0.0.1:50052") as ix:
        ingest(ex, ix, ["chair.obj", "table.obj"])   # ids "chair", "table"
        d = ex.describe("chair.obj", params=ix.describe_params())
        print(d.version, len(getattr(d, "global")), len(d.local))
        for r in ix.search(record=d, k=5):
            print(r.rank, r.id, r.distance)

An index owns its profile (Index.profile(): the records it takes and its
default ranking): ingest() describes with it, describe_params() gives it
for Extractor.describe, and a search leaves the ranking to the index unless
weight_local or context_k are passed. A new index takes its first records'
profile; the servers' default is the `radish` profile, as the CLI's.

Over TLS and with a bearer token (the token defaults to $RADISH_TOKEN):

    ca = open("ca.pem", "rb").read()
    ix = Index("db.example:50052", root_certificates=ca, token="...")
    # mutual TLS: also private_key=..., certificate_chain=... (PEM bytes)
"""
import os
from dataclasses import dataclass, field
from typing import (Callable, Dict, Iterable, Iterator, List, Optional, Tuple,
                    Union)

from radish_client._proto.radish.v1 import (  # noqa: E402  generated at build
    descriptor_pb2, error_reason_pb2, extractor_pb2, extractor_pb2_grpc,
    index_pb2, index_pb2_grpc)
import grpc  # noqa: E402  Debian: python3-grpcio

MAX_MESSAGE = 512 << 20

Descriptor = descriptor_pb2.Descriptor
DescriptorParams = descriptor_pb2.DescriptorParams


@dataclass(frozen=True)
class Hit:
    """One search result, in rank order: distance is the ranked component's
    (normalised; contextual when the index ranks contextually), d_global and
    d_local spec's raw distances, metadata the item's payload when asked
    for (with_payload=True)."""
    rank: int
    id: str
    distance: float
    d_global: float
    d_local: float
    metadata: Dict[str, str] = field(default_factory=dict)

    @staticmethod
    def from_proto(r) -> "Hit":
        return Hit(r.rank, r.id, r.distance, r.d_global, r.d_local,
                   dict(r.metadata))


def as_arrays(descriptor: Descriptor):
    """(G, L) of a descriptor as float32 numpy arrays (needs numpy).

        g, l = as_arrays(ex.describe("chair.obj"))
    """
    import numpy as np
    return (np.array(getattr(descriptor, "global"), dtype=np.float32),
            np.array(descriptor.local, dtype=np.float32))

Descriptor = descriptor_pb2.Descriptor
DescriptorParams = descriptor_pb2.DescriptorParams


TOKEN_ENV = "RADISH_TOKEN"


class _CallDetails(grpc.ClientCallDetails):
    def __init__(self, details, metadata):
        self.method = details.method
        self.timeout = details.timeout
        self.metadata = metadata
        self.credentials = details.credentials
        self.wait_for_ready = getattr(details, "wait_for_ready", None)
        self.compression = getattr(details, "compression", None)


class _BearerToken(grpc.UnaryUnaryClientInterceptor,
                   grpc.UnaryStreamClientInterceptor,
                   grpc.StreamUnaryClientInterceptor,
                   grpc.StreamStreamClientInterceptor):
    """Adds `authorization: Bearer <token>` to every call. An interceptor, not
    call credentials: gRPC sends those only over TLS, and radish's loopback
    default is plaintext."""

    def __init__(self, token):
        self._header = ("authorization", "Bearer " + token)

    def _with_token(self, details):
        return _CallDetails(details, list(details.metadata or []) + [self._header])

    def intercept_unary_unary(self, continuation, details, request):
        return continuation(self._with_token(details), request)

    def intercept_unary_stream(self, continuation, details, request):
        return continuation(self._with_token(details), request)

    def intercept_stream_unary(self, continuation, details, requests):
        return continuation(self._with_token(details), requests)

    def intercept_stream_stream(self, continuation, details, requests):
        return continuation(self._with_token(details), requests)


class _Client:
    """A channel with radish's message limits, a deadline for every call, and
    the context-manager protocol.

    TLS when root_certificates (the server's CA, PEM bytes) is given, with a
    client certificate when private_key and certificate_chain are too;
    server_name overrides the name checked against the server's certificate.
    token (default: $RADISH_TOKEN) goes with every call as a bearer token.
    """

    def __init__(self, address, timeout_s, stub_class, root_certificates=None,
                 private_key=None, certificate_chain=None, server_name=None,
                 token=None):
        options = [("grpc.max_send_message_length", MAX_MESSAGE),
                   ("grpc.max_receive_message_length", MAX_MESSAGE)]
        if (private_key is None) != (certificate_chain is None):
            raise ValueError("private_key and certificate_chain go together")
        if root_certificates is None:
            if private_key is not None or server_name is not None:
                raise ValueError("a client certificate and server_name need "
                                 "root_certificates (TLS)")
            self._channel = grpc.insecure_channel(address, options=options)
        else:
            if server_name is not None:
                options.append(("grpc.ssl_target_name_override", server_name))
            credentials = grpc.ssl_channel_credentials(
                root_certificates=root_certificates, private_key=private_key,
                certificate_chain=certificate_chain)
            self._channel = grpc.secure_channel(address, credentials, options=options)
        if token is None:
            token = os.environ.get(TOKEN_ENV, "").strip() or None
        channel = self._channel
        if token:
            channel = grpc.intercept_channel(channel, _BearerToken(token))
        self._stub = stub_class(channel)
        self._timeout = timeout_s

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self._channel.close()


class Extractor(_Client):
    """Blocking client of radish.v1.Extractor with a deadline on every call."""

    def __init__(self, address="127.0.0.1:50051", timeout_s=60.0, **security):
        """security: root_certificates, private_key, certificate_chain,
        server_name, token (see _Client)."""
        super().__init__(address, timeout_s, extractor_pb2_grpc.ExtractorStub,
                         **security)

    @staticmethod
    def _mesh(path=None, data=None, filename=None):
        if data is None:
            with open(path, "rb") as f:
                data = f.read()
        return extractor_pb2.MeshData(
            data=data, filename=filename or os.path.basename(path or ""))

    def describe(self, path: Optional[str] = None, data: Optional[bytes] = None,
                 filename: Optional[str] = None,
                 params: Optional[DescriptorParams] = None,
                 descriptor_kind: str = "") -> Descriptor:
        """The radish.v1.Descriptor of a mesh file (or of its bytes).

        params: DescriptorParams (e.g. Index.describe_params()); fields left
        unset take the server's defaults (the radish profile)."""
        request = extractor_pb2.DescribeRequest(
            mesh=self._mesh(path, data, filename),
            params=params or descriptor_pb2.DescriptorParams(),
            descriptor_kind=descriptor_kind or "")
        return self._stub.Describe(request, timeout=self._timeout).record

    def describe_many(self, paths: Iterable[str],
                      params: Optional[DescriptorParams] = None,
                      descriptor_kind: str = "",
                      timeout_s: Optional[float] = None
                      ) -> Iterator[Tuple[str, Optional[Descriptor], object]]:
        """Yields (path, descriptor or None, ItemError or None) over one
        stream, as the extractor answers. `paths` may be a generator: it is
        read as the stream goes, never all at once. No deadline unless
        timeout_s is given (a stream lasts as long as its input).

            for path, d, err in ex.describe_many(p for p in glob("*.obj")):
                ...
        """
        def requests():
            for p in paths:
                yield extractor_pb2.DescribeStreamRequest(
                    tag=p, mesh=self._mesh(p),
                    params=params or descriptor_pb2.DescriptorParams(),
                    descriptor_kind=descriptor_kind or "")
        for r in self._stub.DescribeStream(requests(), timeout=timeout_s):
            if r.HasField("error"):
                yield r.tag, None, r.error
            else:
                yield r.tag, r.record, None


class Index(_Client):
    """Blocking client of radish.v1.Index with a deadline on every call."""

    def __init__(self, address="127.0.0.1:50052", timeout_s=60.0, **security):
        """security: root_certificates, private_key, certificate_chain,
        server_name, token (see _Client)."""
        super().__init__(address, timeout_s, index_pb2_grpc.IndexStub, **security)

    def insert_stream(self, items: Iterable[tuple], upsert: bool = False,
                      timeout_s: Optional[float] = None
                      ) -> Iterator[Tuple[str, object]]:
        """Inserts (id, descriptor[, metadata dict]) items over one Insert
        stream; yields (id, ItemError or None) as each becomes durable (or is
        refused), in order. `items` may be a generator, read as the stream
        goes. No deadline unless timeout_s is given.
        """
        def requests():
            for item in items:
                metadata = item[2] if len(item) > 2 else None
                yield index_pb2.InsertRequest(id=item[0], record=item[1],
                                              metadata=metadata or {},
                                              upsert=upsert)
        for r in self._stub.Insert(requests(), timeout=timeout_s):
            yield r.id, (r.error if r.HasField("error") else None)

    def insert(self, items: Iterable[tuple], upsert: bool = False
               ) -> List[Tuple[str, object]]:
        """insert_stream's answers as a list."""
        return list(self.insert_stream(items, upsert=upsert))

    def get(self, item_id):
        """The radish.v1.GetResponse (id, record, metadata) of a stored id."""
        return self._stub.Get(index_pb2.GetRequest(id=item_id), timeout=self._timeout)

    def list(self, after: str = "", limit: Optional[int] = None,
             with_descriptors: bool = False, page: int = 1000) -> Iterator:
        """Yields the stored items (radish.v1.GetResponse) in id order, a
        List page at a time: every one, or `limit`, after the id `after`.
        With with_descriptors each carries its G and L too.

            for item in ix.list(limit=10):
                print(item.id, dict(item.metadata))
        """
        yielded = 0
        while limit is None or yielded < limit:
            want = page if limit is None else min(page, limit - yielded)
            response = self._stub.List(
                index_pb2.ListRequest(after=after, limit=want,
                                      with_descriptors=with_descriptors),
                timeout=self._timeout)
            for item in response.items:
                yield item
                yielded += 1
            if not response.next_after:
                return
            after = response.next_after

    def delete(self, ids):
        """Deletes every id or none; returns how many were deleted."""
        return self._stub.Delete(index_pb2.DeleteRequest(ids=list(ids)),
                                 timeout=self._timeout).deleted

    def stats(self):
        return self._stub.Stats(index_pb2.StatsRequest(), timeout=self._timeout)

    def profile(self):
        """The index's radish.v1.IndexProfile, or None while it has none."""
        stats = self.stats()
        return stats.profile if stats.HasField("profile") else None

    def describe_params(self):
        """(DescriptorParams) that describe this index's records, for
        Extractor.describe; None for an index without a profile yet (the
        extractor's defaults then make the first records)."""
        p = self.profile()
        return p.params if p is not None else None

    def descriptor_kind(self):
        """DescribeRequest.descriptor_kind of this index's records: "hybrid",
        a baseline's name, or None for an index without a profile yet."""
        p = self.profile()
        return p.descriptor_kind if p is not None else None

    def search(self, record: Optional[Descriptor] = None, id: Optional[str] = None,
               k: int = 10, exact: bool = False, **knobs) -> Iterator[Hit]:
        """Yields Hits in rank order as they stream.

        Give exactly one of record (a Descriptor) or id (a stored model);
        knobs are further SearchRequest fields (normalisation, component,
        candidate_factor, checks, weight_local, context_k); weight_local and
        context_k left out take the index's profile's.
        """
        request = _search_request(record=record, id=id, k=k, exact=exact, **knobs)
        for response in self._stub.Search(request, timeout=self._timeout):
            for result in response.results:
                yield Hit.from_proto(result)

    def search_many(self, queries: Iterable[Union[str, Descriptor]], k: int = 10,
                    timeout_s: Optional[float] = None, **knobs
                    ) -> Iterator[Tuple[Union[str, Descriptor],
                                        Optional[List[Hit]], object]]:
        """Many queries in one SearchStream call; yields (query, hits, error).

        queries: an iterable (a generator is read lazily, as the server takes
        them) of Descriptors or stored ids (str). Answers come in the queries'
        order: results is the query's list of SearchResult, or None with
        error an ItemError when that query was refused; the stream goes on.

            for q, hits, err in ix.search_many(["chair", "table"], k=5):
                print(q, err.message if err else [h.id for h in hits])
        """
        sent = []

        def requests():
            for i, q in enumerate(queries):
                sent.append(q)
                by_id = isinstance(q, str)
                yield index_pb2.SearchStreamRequest(
                    tag=str(i), query=_search_request(
                        record=None if by_id else q, id=q if by_id else None,
                        k=k, **knobs))
        for r in self._stub.SearchStream(requests(), timeout=timeout_s):
            query = sent[int(r.tag)]
            if r.HasField("error"):
                yield query, None, r.error
            else:
                yield query, [Hit.from_proto(h) for h in r.results], None


def _search_request(record=None, id=None, k=10, exact=False, **knobs):
    if (record is None) == (id is None):
        raise ValueError("a query takes exactly one of record or id")
    if record is not None:
        return index_pb2.SearchRequest(record=record, k=k, exact=exact, **knobs)
    return index_pb2.SearchRequest(id=id, k=k, exact=exact, **knobs)


def error_reason(error):
    """The radish.v1.ErrorReason of a failed call or of an item's error.

    error: a grpc.RpcError (the reason is in its grpc-status-details-bin
    trailer, a RpcStatus holding an ErrorDetail) or an ItemError. Returns
    error_reason_pb2.REASON_UNSPECIFIED when it has none. Act on the reason
    (e.g. IDENTITY_MISMATCH: the index holds descriptors of other
    parameters), never on the message:

        if error_reason(e) == error_reason_pb2.IDENTITY_MISMATCH: ...
    """
    if not isinstance(error, grpc.RpcError):
        return error.reason
    for key, value in error.trailing_metadata() or ():
        if key != "grpc-status-details-bin":
            continue
        for packed in error_reason_pb2.RpcStatus.FromString(value).details:
            detail = error_reason_pb2.ErrorDetail()
            if packed.Unpack(detail):
                return detail.reason
    return error_reason_pb2.REASON_UNSPECIFIED


def _stem(path):
    return os.path.splitext(os.path.basename(path))[0]


def profile(name="radish"):
    """(DescriptorParams, search knobs) of the CLI's --profile NAME.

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
        params = descriptor_pb2.DescriptorParams(
            align=descriptor_pb2.ALIGNMENT_CPCA,
            values=descriptor_pb2.VALUES_SQRT, grid=2, gray_offset=0.25,
            views=26, cube_cells=3, harmonic_shells=16, harmonic_bands=16,
            harmonic_scale=4, pose_group=48)
        return params, {"weight_local": 0.6, "context_k": 20}
    if name == "paper":
        params = descriptor_pb2.DescriptorParams(
            bin_degrees=30, grid=3, gray_offset=0, image_size=256,
            align=descriptor_pb2.ALIGNMENT_NONE, views=13,
            values=descriptor_pb2.VALUES_RAW, cube_cells=0, harmonic_shells=0,
            pose_group=1)
        return params, {"weight_local": 0.5, "context_k": 0}
    raise ValueError("profile must be radish or paper, not %r" % (name,))


def filters(**tags):
    """SearchRequest filters from keyword arguments: a string is "tag
    equals", a list or tuple "tag in the set"; all must match.

        ix.search(record=d, k=5, filters=filters(cls=["chair", "sofa"]),
                  with_payload=True)
    """
    out = []
    for key, value in tags.items():
        values = list(value) if isinstance(value, (list, tuple, set)) else [value]
        out.append(index_pb2.Filter(key=key, values=values))
    return out


def export(index: "Index", out_dir: str) -> int:
    """Writes every stored item to a new folder in `radish export`'s format
    (docs/operations.md "Export format": manifest.json, items.jsonl, g.npy,
    l.npy), which `radish import` loads. Needs numpy. Returns the count.

        n = export(ix, "backup")
        g = numpy.load("backup/g.npy", mmap_mode="r")
    """
    import json
    import numpy as np
    from google.protobuf import json_format
    if os.path.exists(out_dir) and os.listdir(out_dir):
        raise ValueError("%s exists and is not empty" % out_dir)
    os.makedirs(out_dir, exist_ok=True)
    stats = index.stats()
    ids, g_rows, l_rows, template = [], [], [], None
    with open(os.path.join(out_dir, "items.jsonl"), "w") as items:
        for item in index.list(with_descriptors=True):
            record = item.record
            if template is None:
                template = descriptor_pb2.Descriptor()
                template.CopyFrom(record)
                template.ClearField("global")
                template.ClearField("local")
                template.ClearField("facts")
            f, b = record.facts, record.facts.bounding_ball
            items.write(json.dumps({
                "id": item.id,
                "metadata": dict(sorted(item.metadata.items())),
                "facts": {"vertices": f.vertices, "triangles": f.triangles,
                          "total_area": f.total_area,
                          "bounding_ball": [b.center_x, b.center_y, b.center_z,
                                            b.radius]}}) + "\n")
            ids.append(item.id)
            g_rows.append(np.array(getattr(record, "global"), dtype=np.float32))
            l_rows.append(np.array(record.local, dtype=np.float32))
    g_size = len(g_rows[0]) if g_rows else 0
    l_size = len(l_rows[0]) if l_rows else 0
    np.save(os.path.join(out_dir, "g.npy"),
            np.stack(g_rows) if g_rows else np.zeros((0, 0), np.float32))
    np.save(os.path.join(out_dir, "l.npy"),
            np.stack(l_rows) if l_rows else np.zeros((0, 0), np.float32))
    manifest = {"format": "radish-export/1", "count": len(ids),
                "g_size": g_size, "l_size": l_size,
                "record": json_format.MessageToDict(
                    template, preserving_proto_field_name=True) if template else {}}
    if stats.HasField("profile"):
        manifest["profile"] = {"name": stats.profile.name,
                               "weight_local": stats.profile.weight_local,
                               "context_k": stats.profile.context_k}
    with open(os.path.join(out_dir, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=2)
    return len(ids)


def ingest(extractor: Extractor, index: Index, paths: Iterable[str],
           id_of: Callable[[str], str] = _stem, upsert: bool = False,
           params: Optional[DescriptorParams] = None,
           tags: Union[None, Dict[str, str],
                       Callable[[str], Dict[str, str]]] = None) -> Dict[str, object]:
    """Describes paths over one DescribeStream and inserts them over one Insert.

    Ids are id_of(path) (the file name without its extension by default);
    params (a DescriptorParams) go to the extractor; None: the index's
    profile's (describe_params), or the extractor's defaults for a new index.
    tags: a dict stored with every item, or a function path -> dict; search
    filters on them (filters()). Each item also stores its path.
    Returns {path: ItemError or None}: the extractor's error for a mesh it
    could not describe, else the index's answer for its id.
    """
    paths = list(paths)
    ids = {p: id_of(p) for p in paths}
    outcome = {}
    kind = ""
    if params is None:
        stats = index.stats()
        if stats.HasField("profile"):
            params = stats.profile.params
            kind = stats.profile.descriptor_kind
    kind = "" if kind == "hybrid" else kind

    def described():  # streamed: each descriptor goes on as it arrives
        for path, record, error in extractor.describe_many(
                paths, params=params, descriptor_kind=kind):
            if error is not None:
                outcome[path] = error
                continue
            meta = dict(tags(path) if callable(tags) else (tags or {}))
            meta["path"] = path
            yield ids[path], record, meta
    answers = dict(index.insert_stream(described(), upsert=upsert))
    for path in paths:
        if path not in outcome:
            outcome[path] = answers.get(ids[path])
    return outcome
