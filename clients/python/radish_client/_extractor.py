"""Extractor: the client of radish-extractor (mesh in, Descriptor out)."""
from __future__ import annotations

import os
from typing import (Any, Dict, Iterable, Iterator, List, Literal, Optional, Tuple, Union,
                    overload)

from radish_client._channel import _Client
from radish_client._errors import ItemError, in_input_order
from radish_client._proto.radish.v1 import extractor_pb2, extractor_pb2_grpc
from radish_client._types import Descriptor, ParamsLike, params_proto

# What describe_many and describe_batch take: a path, a file's bytes (the
# format then comes from the content), or (filename, bytes) (the format from
# the filename's extension).
MeshInput = Union[str, "os.PathLike[str]", bytes, Tuple[str, bytes]]


def _mesh(item: MeshInput) -> extractor_pb2.MeshData:
    if isinstance(item, bytes):
        return extractor_pb2.MeshData(data=item)
    if isinstance(item, tuple):
        name, data = item
        return extractor_pb2.MeshData(data=data, filename=name)
    path = os.fspath(item)
    with open(path, "rb") as f:
        return extractor_pb2.MeshData(data=f.read(), filename=os.path.basename(path))


class Extractor(_Client):
    """Blocking client of radish-extractor with a deadline on every unary
    call (timeout_s) and the context-manager protocol.

    security: root_certificates, private_key, certificate_chain (PEM bytes)
    for TLS, server_name, and token (default $RADISH_TOKEN), as for Index.

        with Extractor("127.0.0.1:50051") as ex:
            d = ex.describe("chair.obj")
            print(d.version, d.global_part.shape, d.local.shape)
    """

    def __init__(self, address: str = "127.0.0.1:50051", timeout_s: float = 60.0,
                 **security: Any) -> None:
        super().__init__(address, timeout_s, extractor_pb2_grpc.ExtractorStub, **security)

    def describe(self, path: Union[None, str, "os.PathLike[str]"] = None,
                 data: Optional[bytes] = None, filename: Optional[str] = None,
                 params: Optional[ParamsLike] = None,
                 descriptor_kind: str = "") -> Descriptor:
        """The Descriptor of a mesh file, or of its bytes (data, with
        filename for its extension).

        params: Params (e.g. Index.describe_params()); fields left None take
        the extractor's defaults (the radish profile). descriptor_kind:
        "hybrid" (or empty) or a baseline's name ("d2", ...). Raises
        grpc.RpcError (INVALID_ARGUMENT for a mesh it cannot read).

            d = ex.describe("chair.obj", params=ix.describe_params())
            d = ex.describe(data=open("chair.obj", "rb").read(), filename="chair.obj")
        """
        if data is not None:
            mesh = extractor_pb2.MeshData(data=data, filename=filename or "")
        elif path is not None:
            mesh = _mesh(path)
            if filename is not None:
                mesh.filename = filename
        else:
            raise ValueError("describe takes a path or data")
        request = extractor_pb2.DescribeRequest(
            mesh=mesh, params=params_proto(params), descriptor_kind=descriptor_kind)
        return Descriptor.from_proto(self._stub.Describe(request, timeout=self._timeout).record)

    def _stream(self, inputs: Iterable[MeshInput], params: Optional[ParamsLike],
                descriptor_kind: str, timeout_s: Optional[float]
                ) -> Iterator[Tuple[int, MeshInput, Optional[Descriptor], Optional[ItemError]]]:
        """(position, input, descriptor, error) over one DescribeStream, in
        completion order; inputs are read as the stream takes them."""
        # Only the inputs in flight are kept: each goes once it is answered.
        in_flight: Dict[int, MeshInput] = {}
        request_params = params_proto(params)

        def requests() -> Iterator[extractor_pb2.DescribeStreamRequest]:
            for position, item in enumerate(inputs):
                in_flight[position] = item
                yield extractor_pb2.DescribeStreamRequest(
                    tag=str(position), mesh=_mesh(item), params=request_params,
                    descriptor_kind=descriptor_kind)
        for r in self._stub.DescribeStream(requests(), timeout=timeout_s):
            position = int(r.tag)
            item = in_flight.pop(position)
            if r.HasField("error"):
                yield position, item, None, ItemError.from_proto(r.error, item, position)
            else:
                yield position, item, Descriptor.from_proto(r.record), None

    def describe_many(self, inputs: Iterable[MeshInput],
                      params: Optional[ParamsLike] = None, descriptor_kind: str = "",
                      timeout_s: Optional[float] = None
                      ) -> Iterator[Tuple[MeshInput, Optional[Descriptor], Optional[ItemError]]]:
        """Describes many meshes over one stream; yields (input, Descriptor
        or None, ItemError or None) as the extractor answers, in completion
        order (not the input's: describe_batch keeps it).

        inputs: paths, bytes, or (filename, bytes); a generator is read as
        the stream goes, never all at once, and the first answers arrive
        while it is still being read. A bad mesh is an ItemError and the
        stream goes on. No deadline unless timeout_s is given (a stream
        lasts as long as its input).

            for path, d, err in ex.describe_many(p for p in glob("*.obj")):
                print(path, err.message if err else d.global_part.shape)
        """
        for _, item, descriptor, error in self._stream(inputs, params, descriptor_kind,
                                                       timeout_s):
            yield item, descriptor, error

    @overload
    def describe_batch(self, inputs: Iterable[MeshInput], params: Optional[ParamsLike] = ...,
                       descriptor_kind: str = ..., errors: Literal["raise"] = ...,
                       timeout_s: Optional[float] = ...) -> List[Descriptor]: ...

    @overload
    def describe_batch(self, inputs: Iterable[MeshInput], params: Optional[ParamsLike] = ...,
                       descriptor_kind: str = ..., *, errors: Literal["return"],
                       timeout_s: Optional[float] = ...
                       ) -> List[Union[Descriptor, ItemError]]: ...

    def describe_batch(self, inputs: Iterable[MeshInput], params: Optional[ParamsLike] = None,
                       descriptor_kind: str = "", errors: str = "raise",
                       timeout_s: Optional[float] = None) -> List[Any]:
        """The Descriptors of many meshes, in the inputs' order, over one
        stream (describe_many's, so the extractor's workers share them).

        errors="raise" (the default): once every answer is in, a failed
        mesh raises its ItemError, the first in input order (its item and
        position name it); errors="return": the list holds that mesh's
        ItemError in its place instead and nothing is raised.

            ds = ex.describe_batch(["a.obj", "b.obj"])          # [Descriptor, Descriptor]
            out = ex.describe_batch(paths, errors="return")
            bad = [e.item for e in out if isinstance(e, ItemError)]
        """
        return in_input_order(
            ((position, descriptor, error) for position, _, descriptor, error
             in self._stream(inputs, params, descriptor_kind, timeout_s)), errors)
