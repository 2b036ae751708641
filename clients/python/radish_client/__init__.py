"""A minimal Python client for radish-extractor and radish-index.

It uses only Debian's python3-grpcio and python3-protobuf, and radish's
.proto files: the stubs are generated from proto/ (with protoc and
grpc_python_plugin, Debian's protobuf-compiler-grpc, which the C++ build
needs too) into a cache folder the first time they are needed, so nothing
generated is committed and no radish code is shared with the C++ side.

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
import sys
import tempfile

_PROTO_ROOT = os.path.join(os.path.dirname(__file__), "..", "..", "..", "proto")
_PROTOS = ["radish/v1/descriptor.proto", "radish/v1/error_reason.proto",
           "radish/v1/item_error.proto", "radish/v1/extractor.proto",
           "radish/v1/index.proto"]


def _generated_dir():
    """Generates the Python stubs once per proto content; returns the folder."""
    import hashlib
    import shutil
    import subprocess
    root = os.path.abspath(_PROTO_ROOT)
    digest = hashlib.sha256()
    for p in _PROTOS:
        with open(os.path.join(root, p), "rb") as f:
            digest.update(f.read())
    # A folder per proto content, so stubs made from older protos are never
    # reused (RADISH_PY_GEN_DIR only moves where the folders go).
    out = os.path.join(os.environ.get("RADISH_PY_GEN_DIR") or tempfile.gettempdir(),
                       "radish-py-" + digest.hexdigest()[:16])
    if not os.path.exists(os.path.join(out, "radish", "v1", "extractor_pb2_grpc.py")):
        # Debian's python3-grpc-tools bundles a protoc too old for proto3
        # `optional`; the system's protoc (3.21) is not.
        protoc = shutil.which("protoc")
        plugin = shutil.which("grpc_python_plugin")
        if protoc is None or plugin is None:
            raise RuntimeError(
                "radish_client needs protoc and grpc_python_plugin to generate "
                "its stubs: apt-get install protobuf-compiler-grpc")
        os.makedirs(out, exist_ok=True)
        args = [protoc, "-I" + root, "--python_out=" + out,
                "--grpc_python_out=" + out,
                "--plugin=protoc-gen-grpc_python=" + plugin]
        done = subprocess.run(args + [os.path.join(root, p) for p in _PROTOS],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        if done.returncode != 0:
            raise RuntimeError("protoc failed on %s:\n%s" % (root, done.stdout.decode()))
        for pkg in ("radish", os.path.join("radish", "v1")):
            open(os.path.join(out, pkg, "__init__.py"), "a").close()
    return out


sys.path.insert(0, _generated_dir())
from radish.v1 import descriptor_pb2, extractor_pb2, extractor_pb2_grpc  # noqa: E402
from radish.v1 import error_reason_pb2  # noqa: E402
from radish.v1 import index_pb2, index_pb2_grpc  # noqa: E402
import grpc  # noqa: E402  Debian: python3-grpcio

MAX_MESSAGE = 512 << 20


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

    def describe(self, path=None, data=None, filename=None, params=None,
                 descriptor_kind=""):
        """The radish.v1.Descriptor of a mesh file (or of its bytes).

        params: DescriptorParams (e.g. Index.describe_params()); fields left
        unset take the server's defaults (the radish profile)."""
        request = extractor_pb2.DescribeRequest(
            mesh=self._mesh(path, data, filename),
            params=params or descriptor_pb2.DescriptorParams(),
            descriptor_kind=descriptor_kind or "")
        return self._stub.Describe(request, timeout=self._timeout).record

    def describe_many(self, paths, params=None, descriptor_kind=""):
        """Yields (tag, descriptor or None, error or None) over one stream."""
        def requests():
            for p in paths:
                yield extractor_pb2.DescribeStreamRequest(
                    tag=p, mesh=self._mesh(p),
                    params=params or descriptor_pb2.DescriptorParams(),
                    descriptor_kind=descriptor_kind or "")
        for r in self._stub.DescribeStream(requests(), timeout=self._timeout * len(paths)):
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

    def insert(self, items, upsert=False):
        """Inserts (id, descriptor[, metadata dict]) items over one Insert stream.

        Returns [(id, ItemError or None)], one per item in the order the index
        answered (each once that item is durable).
        """
        requests = []
        for item in items:
            item_id, record = item[0], item[1]
            metadata = item[2] if len(item) > 2 else None
            requests.append(index_pb2.InsertRequest(
                id=item_id, record=record, metadata=metadata or {}, upsert=upsert))
        answers = []
        timeout = self._timeout * max(1, len(requests))
        for r in self._stub.Insert(iter(requests), timeout=timeout):
            answers.append((r.id, r.error if r.HasField("error") else None))
        return answers

    def get(self, item_id):
        """The radish.v1.GetResponse (id, record, metadata) of a stored id."""
        return self._stub.Get(index_pb2.GetRequest(id=item_id), timeout=self._timeout)

    def list(self, after="", limit=None, with_descriptors=False, page=1000):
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

    def search(self, record=None, id=None, k=10, exact=False, **knobs):
        """Yields radish.v1.SearchResult in rank order as they stream.

        Give exactly one of record (a Descriptor) or id (a stored model);
        knobs are further SearchRequest fields (normalisation, component,
        candidate_factor, checks, weight_local, context_k); weight_local and
        context_k left out take the index's profile's.
        """
        request = _search_request(record=record, id=id, k=k, exact=exact, **knobs)
        for response in self._stub.Search(request, timeout=self._timeout):
            for result in response.results:
                yield result

    def search_many(self, queries, k=10, timeout_s=None, **knobs):
        """Many queries in one SearchStream call; yields (query, results, error).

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
                yield query, list(r.results), None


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


def export(index, out_dir):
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


def ingest(extractor, index, paths, id_of=_stem, upsert=False, params=None,
           tags=None):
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
    items = []
    kind = ""
    if params is None:
        stats = index.stats()
        if stats.HasField("profile"):
            params = stats.profile.params
            kind = stats.profile.descriptor_kind
    kind = "" if kind == "hybrid" else kind
    for path, record, error in extractor.describe_many(
            paths, params=params, descriptor_kind=kind):
        if error is not None:
            outcome[path] = error
        else:
            meta = dict(tags(path) if callable(tags) else (tags or {}))
            meta["path"] = path
            items.append((ids[path], record, meta))
    answers = dict(index.insert(items, upsert=upsert)) if items else {}
    for path in paths:
        if path not in outcome:
            outcome[path] = answers.get(ids[path])
    return outcome
