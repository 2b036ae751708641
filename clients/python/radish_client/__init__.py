"""The Python client of radish-extractor and radish-index: find 3D models by shape.

Install it with `pip install ./clients/python` (a virtual environment made
with --system-site-packages uses Debian's python3-grpcio, python3-protobuf
and python3-numpy). The gRPC stubs are generated from radish's .proto files
when the package is built (setup.py, with protoc and grpc_python_plugin
from Debian's protobuf-compiler-grpc), never at import.

Every call takes and returns typed values, never a protobuf: Descriptor (G
and L as float32 numpy arrays), Params, Item, Hit, Stats, Profile,
ItemError. Connect, ingest a folder, search, filter:

    import os
    import radish_client as rc
    with rc.Extractor("127.0.0.1:50051") as ex, rc.Index("127.0.0.1:50052") as ix:
        # Every mesh under models/, id = file stem, tagged by its folder.
        outcome = rc.ingest(ex, ix, "models/",
                            tags=lambda p: {"cls": os.path.basename(os.path.dirname(p))})
        print({p: e.message for p, e in outcome.items() if e is not None})
        print(ix.stats().count, ix.profile().name)

        query = ex.describe("query.obj", params=ix.describe_params())
        print(query.global_part.shape, query.local.shape)     # numpy float32
        for hit in ix.search(record=query, k=5):                # the index's ranking
            print(hit.rank, hit.id, hit.distance)
        chairs = list(ix.search(record=query, k=5, with_payload=True,
                                filters=rc.filters(cls=["chair", "sofa"])))

        # Many at once, in order, over one stream each:
        descriptors = ex.describe_batch(["a.obj", "b.obj"], params=ix.describe_params())
        top = ix.search_batch(descriptors + ["chair"], k=3)   # list of lists of Hits

An index owns its profile (Index.profile(): the records it takes and its
default ranking): ingest() describes with it, describe_params() gives it
for Extractor.describe, and a search leaves the ranking to the index unless
weight_local or context_k are passed. A new index takes its first records'
profile; the servers' default is the `radish` profile, as the CLI's.

Streams go both ways: describe_many, insert_stream and search_many take
generators (read as the stream goes) and yield answers as they arrive;
describe_batch and search_batch return lists in the inputs' order.

Over TLS and with a bearer token (the token defaults to $RADISH_TOKEN):

    ca = open("ca.pem", "rb").read()
    ix = rc.Index("db.example:50052", root_certificates=ca, token="...")
    # mutual TLS: also private_key=..., certificate_chain=... (PEM bytes)
"""
from radish_client._proto.radish.v1 import (  # generated at build
    descriptor_pb2, error_reason_pb2, extractor_pb2, index_pb2, item_error_pb2)
from radish_client._channel import MAX_MESSAGE, TOKEN_ENV
from radish_client._errors import ItemError, error_reason
from radish_client._types import (Descriptor, Hit, Item, MeshFacts, Params, Profile, Stats,
                                  as_arrays)
from radish_client._extractor import Extractor, MeshInput
from radish_client._index import Filters, Index, InsertItem, Query, filters
from radish_client._collection import (MESH_EXTENSIONS, export, ingest, mesh_files,
                                       profile)

__all__ = [
    "Descriptor", "Extractor", "Filters", "Hit", "Index", "InsertItem", "Item", "ItemError",
    "MAX_MESSAGE", "MESH_EXTENSIONS", "MeshFacts", "MeshInput", "Params", "Profile", "Query",
    "Stats", "TOKEN_ENV", "as_arrays", "descriptor_pb2", "error_reason", "error_reason_pb2",
    "export", "extractor_pb2", "filters", "index_pb2", "ingest", "item_error_pb2",
    "mesh_files", "profile",
]
