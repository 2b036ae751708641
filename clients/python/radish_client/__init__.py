"""A minimal Python client for radish-extractor (and, next, radish-index).

It uses only Debian's python3-grpcio and python3-grpc-tools and radish's
.proto files: the stubs are generated from proto/ into a cache folder the
first time they are needed, so nothing generated is committed and no radish
code is shared with the C++ side.

    from radish_client import Extractor
    with Extractor("127.0.0.1:50051") as ex:
        d = ex.describe("chair.obj")
        print(d.version, len(d.global_), len(d.local))
"""
import os
import sys
import tempfile

_PROTO_ROOT = os.path.join(os.path.dirname(__file__), "..", "..", "..", "proto")
_PROTOS = ["radish/v1/descriptor.proto", "radish/v1/item_error.proto",
           "radish/v1/extractor.proto", "radish/v1/index.proto"]


def _generated_dir():
    """Generates the Python stubs once per proto content; returns the folder."""
    from grpc_tools import protoc  # Debian: python3-grpc-tools
    import hashlib
    root = os.path.abspath(_PROTO_ROOT)
    digest = hashlib.sha256()
    for p in _PROTOS:
        with open(os.path.join(root, p), "rb") as f:
            digest.update(f.read())
    out = os.environ.get("RADISH_PY_GEN_DIR") or os.path.join(
        tempfile.gettempdir(), "radish-py-" + digest.hexdigest()[:16])
    if not os.path.exists(os.path.join(out, "radish", "v1", "extractor_pb2_grpc.py")):
        os.makedirs(out, exist_ok=True)
        import grpc_tools
        well_known = os.path.join(os.path.dirname(grpc_tools.__file__), "_proto")
        args = ["protoc", "-I" + root, "--python_out=" + out, "--grpc_python_out=" + out]
        if os.path.isdir(well_known):
            args.append("-I" + well_known)
        if protoc.main(args + [os.path.join(root, p) for p in _PROTOS]) != 0:
            raise RuntimeError("protoc failed on " + root)
        for pkg in ("radish", os.path.join("radish", "v1")):
            open(os.path.join(out, pkg, "__init__.py"), "a").close()
    return out


sys.path.insert(0, _generated_dir())
from radish.v1 import descriptor_pb2, extractor_pb2, extractor_pb2_grpc  # noqa: E402
import grpc  # noqa: E402  Debian: python3-grpcio

MAX_MESSAGE = 512 << 20


class Extractor:
    """Blocking client of radish.v1.Extractor with a deadline on every call."""

    def __init__(self, address="127.0.0.1:50051", timeout_s=60.0):
        self._channel = grpc.insecure_channel(address, options=[
            ("grpc.max_send_message_length", MAX_MESSAGE),
            ("grpc.max_receive_message_length", MAX_MESSAGE)])
        self._stub = extractor_pb2_grpc.ExtractorStub(self._channel)
        self._timeout = timeout_s

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self._channel.close()

    @staticmethod
    def _mesh(path=None, data=None, filename=None):
        if data is None:
            with open(path, "rb") as f:
                data = f.read()
        return extractor_pb2.MeshData(
            data=data, filename=filename or os.path.basename(path or ""))

    def describe(self, path=None, data=None, filename=None, params=None):
        """The radish.v1.Descriptor of a mesh file (or of its bytes)."""
        request = extractor_pb2.DescribeRequest(
            mesh=self._mesh(path, data, filename),
            params=params or descriptor_pb2.DescriptorParams())
        return self._stub.Describe(request, timeout=self._timeout).record

    def describe_many(self, paths):
        """Yields (tag, descriptor or None, error or None) over one stream."""
        def requests():
            for p in paths:
                yield extractor_pb2.DescribeStreamRequest(tag=p, mesh=self._mesh(p))
        for r in self._stub.DescribeStream(requests(), timeout=self._timeout * len(paths)):
            if r.HasField("error"):
                yield r.tag, None, r.error
            else:
                yield r.tag, r.record, None
