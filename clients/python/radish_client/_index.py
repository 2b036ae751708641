"""Index: the client of radish-index (store, get, list, delete, search)."""
from __future__ import annotations

from typing import (Any, Dict, Iterable, Iterator, List, Literal, Mapping, Optional,
                    Sequence, Tuple, Union, overload)

from radish_client._channel import _Client
from radish_client._errors import ItemError, in_input_order
from radish_client._proto.radish.v1 import index_pb2, index_pb2_grpc
from radish_client._types import (_COMPONENT, _NORMALISATION, DescriptorLike, Hit, Item,
                                  Params, Profile, Stats, _enum_value, descriptor_proto)

# What insert takes: an Item, or (id, descriptor) or (id, descriptor, metadata).
InsertItem = Union[Item, Tuple[str, DescriptorLike], Tuple[str, DescriptorLike,
                                                            Mapping[str, str]]]
# What search_many and search_batch take: a stored id or a descriptor.
Query = Union[str, DescriptorLike]
# Search filters: tag -> a value (equals) or several (in the set).
Filters = Mapping[str, Union[str, Sequence[str]]]


def filters(**tags: Union[str, Sequence[str]]) -> Dict[str, List[str]]:
    """Search filters from keyword arguments: a string is "tag equals", a
    list or tuple "tag in the set"; all must match. A plain dict works as
    well; this only spells it shorter.

        ix.search(record=d, k=5, filters=filters(cls=["chair", "sofa"]),
                  with_payload=True)
    """
    return {key: [value] if isinstance(value, str) else list(value)
            for key, value in tags.items()}


def _search_request(record: Optional[DescriptorLike] = None, id: Optional[str] = None,
                    k: int = 10, exact: bool = False,
                    normalisation: Optional[str] = None, component: Optional[str] = None,
                    candidate_factor: int = 0, checks: int = 0,
                    weight_local: float = 0.0, context_k: Optional[int] = None,
                    filters: Optional[Filters] = None, with_payload: bool = False,
                    poses: Sequence[DescriptorLike] = ()) -> index_pb2.SearchRequest:
    if (record is None) == (id is None):
        raise ValueError("a query takes exactly one of record or id")
    request = index_pb2.SearchRequest(
        k=k, exact=exact,
        normalisation=_enum_value(_NORMALISATION, normalisation,
                                  "normalisation"),
        component=_enum_value(_COMPONENT, component, "component"),
        candidate_factor=candidate_factor, checks=checks, weight_local=weight_local,
        with_payload=with_payload, poses=[descriptor_proto(p) for p in poses])
    if context_k is not None:
        request.context_k = context_k
    for key, value in (filters or {}).items():
        values = [value] if isinstance(value, str) else list(value)
        request.filters.add(key=key, values=values)
    if record is not None:
        request.record.CopyFrom(descriptor_proto(record))
    else:
        request.id = id
    return request


def _insert_request(item: InsertItem, upsert: bool) -> index_pb2.InsertRequest:
    metadata: Mapping[str, str] = {}
    if isinstance(item, Item):
        item_id, record, metadata = item.id, item.descriptor, item.metadata
    else:
        item_id, record = item[0], item[1]
        if len(item) > 2:
            metadata = item[2]  # type: ignore[misc]
    return index_pb2.InsertRequest(id=item_id, record=descriptor_proto(record),
                                   metadata=dict(metadata or {}), upsert=upsert)


class Index(_Client):
    """Blocking client of radish-index with a deadline on every unary call
    (timeout_s) and the context-manager protocol.

    TLS when root_certificates (the server's CA, PEM bytes) is given, with a
    client certificate when private_key and certificate_chain are too;
    server_name overrides the name checked against the server's
    certificate; token (default: $RADISH_TOKEN) goes with every call.

        with Index("127.0.0.1:50052") as ix:
            print(ix.stats().count)
        ix = Index("db.example:50052", root_certificates=open("ca.pem", "rb").read(),
                   token="...")
    """

    def __init__(self, address: str = "127.0.0.1:50052", timeout_s: float = 60.0,
                 **security: Any) -> None:
        super().__init__(address, timeout_s, index_pb2_grpc.IndexStub, **security)

    def insert_stream(self, items: Iterable[InsertItem], upsert: bool = False,
                      timeout_s: Optional[float] = None
                      ) -> Iterator[Tuple[str, Optional[ItemError]]]:
        """Inserts items over one Insert stream; yields (id, ItemError or
        None) as each becomes durable (or is refused), in order.

        items: Items, or (id, Descriptor[, metadata dict]) tuples; a
        generator is read as the stream goes. upsert replaces stored ids
        (else they are refused, ALREADY_EXISTS). No deadline unless
        timeout_s is given.

            d = ex.describe("chair.obj", params=ix.describe_params())
            for item_id, err in ix.insert_stream(iter([("chair", d, {"cls": "chair"})])):
                assert err is None, err
        """
        def requests() -> Iterator[index_pb2.InsertRequest]:
            for item in items:
                yield _insert_request(item, upsert)
        for position, r in enumerate(self._stub.Insert(requests(), timeout=timeout_s)):
            error = None
            if r.HasField("error"):
                error = ItemError.from_proto(r.error, item=r.id, position=position)
            yield r.id, error

    def insert(self, items: Iterable[InsertItem], upsert: bool = False
               ) -> List[Tuple[str, Optional[ItemError]]]:
        """insert_stream's answers as a list, in the items' order.

            errors = [e for _, e in ix.insert([("a", d)]) if e is not None]
        """
        return [answer for answer in self.insert_stream(items, upsert=upsert)]

    def get(self, item_id: str) -> Item:
        """The stored Item of an id (grpc.RpcError NOT_FOUND when none).

            item = ix.get("chair")
            print(item.descriptor.global_part[:3], item.metadata)
        """
        return Item.from_proto(self._stub.Get(index_pb2.GetRequest(id=item_id),
                                              timeout=self._timeout))

    def list(self, after: str = "", limit: Optional[int] = None,
             with_descriptors: bool = False, page: int = 1000) -> Iterator[Item]:
        """Yields the stored Items in id order, a List page at a time: every
        one, or `limit`, after the id `after`. Without with_descriptors
        their descriptors' arrays are empty.

            for item in ix.list(limit=10):
                print(item.id, item.metadata)
        """
        yielded = 0
        while limit is None or yielded < limit:
            want = page if limit is None else min(page, limit - yielded)
            response = self._stub.List(
                index_pb2.ListRequest(after=after, limit=want,
                                      with_descriptors=with_descriptors),
                timeout=self._timeout)
            for item in response.items:
                yield Item.from_proto(item)
                yielded += 1
            if not response.next_after:
                return
            after = response.next_after

    def delete(self, ids: Iterable[str]) -> int:
        """Deletes every id or none (an unknown id fails the call); returns
        how many were deleted.

            ix.delete(["chair", "table"])   # 2
        """
        return int(self._stub.Delete(index_pb2.DeleteRequest(ids=[i for i in ids]),
                                     timeout=self._timeout).deleted)

    def stats(self) -> Stats:
        """The index's Stats: count, identity, normalisers, profile, ...

            s = ix.stats()
            print(s.count, s.params_key, s.max_global, s.prefilter)
        """
        return Stats.from_proto(self._stub.Stats(index_pb2.StatsRequest(),
                                                 timeout=self._timeout))

    def profile(self) -> Optional[Profile]:
        """The index's Profile, or None while it has none (an empty index
        started without --profile takes its first records').

            p = ix.profile()
            print(p.name if p else "none yet")
        """
        return self.stats().profile

    def describe_params(self) -> Optional[Params]:
        """The Params that describe this index's records, for
        Extractor.describe; None for an index without a profile yet (the
        extractor's defaults then make the first records).

            d = ex.describe("q.obj", params=ix.describe_params())
        """
        p = self.profile()
        return p.params if p is not None else None

    def descriptor_kind(self) -> Optional[str]:
        """Extractor.describe's descriptor_kind for this index's records:
        "hybrid", a baseline's name, or None without a profile yet.

            d = ex.describe("q.obj", params=ix.describe_params(),
                            descriptor_kind=ix.descriptor_kind() or "")
        """
        p = self.profile()
        return p.descriptor_kind if p is not None else None

    def search(self, record: Optional[DescriptorLike] = None, id: Optional[str] = None,
               k: int = 10, exact: bool = False, *,
               normalisation: Optional[str] = None, component: Optional[str] = None,
               candidate_factor: int = 0, checks: int = 0, weight_local: float = 0.0,
               context_k: Optional[int] = None, filters: Optional[Filters] = None,
               with_payload: bool = False,
               poses: Sequence[DescriptorLike] = ()) -> Iterator[Hit]:
        """Yields Hits in rank order as they stream.

        Give exactly one of record (a Descriptor) or id (a stored model).
        exact scans everything (no pre-filter). normalisation: "global"
        or "per_query"; component: "hybrid", "global" or "local";
        candidate_factor, checks: pre-filter knobs (0: the index's);
        weight_local and context_k left out take the index's profile's;
        filters: {tag: value or [values]} every hit must match (filters());
        with_payload: each Hit carries its item's metadata; poses: more
        poses of the query record. Raises grpc.RpcError when refused.

            for hit in ix.search(id="chair", k=5, filters={"cls": "chair"}):
                print(hit.rank, hit.id, hit.distance)
        """
        request = _search_request(
            record=record, id=id, k=k, exact=exact, normalisation=normalisation,
            component=component, candidate_factor=candidate_factor, checks=checks,
            weight_local=weight_local, context_k=context_k, filters=filters,
            with_payload=with_payload, poses=poses)
        for response in self._stub.Search(request, timeout=self._timeout):
            for result in response.results:
                yield Hit.from_proto(result)

    def _search_stream(self, queries: Iterable[Query], k: int, timeout_s: Optional[float],
                       knobs: Dict[str, Any]
                       ) -> Iterator[Tuple[int, Query, Optional[List[Hit]],
                                           Optional[ItemError]]]:
        # Only the queries in flight are kept: each goes once it is answered.
        in_flight: Dict[int, Query] = {}

        def requests() -> Iterator[index_pb2.SearchStreamRequest]:
            for position, q in enumerate(queries):
                in_flight[position] = q
                by_id = isinstance(q, str)
                yield index_pb2.SearchStreamRequest(
                    tag=str(position), query=_search_request(
                        record=None if by_id else q,
                        id=q if by_id else None,  # type: ignore[arg-type]
                        k=k, **knobs))
        for r in self._stub.SearchStream(requests(), timeout=timeout_s):
            position = int(r.tag)
            query = in_flight.pop(position)
            if r.HasField("error"):
                yield position, query, None, ItemError.from_proto(r.error, query, position)
            else:
                yield position, query, [Hit.from_proto(h) for h in r.results], None

    def search_many(self, queries: Iterable[Query], k: int = 10,
                    timeout_s: Optional[float] = None, **knobs: Any
                    ) -> Iterator[Tuple[Query, Optional[List[Hit]], Optional[ItemError]]]:
        """Many queries in one SearchStream call; yields (query, hits,
        error) in the queries' order, each as soon as it is answered.

        queries: Descriptors or stored ids (str); a generator is read as the
        server takes them. hits: the query's Hits, or None with error an
        ItemError when that query was refused; the stream goes on. knobs:
        as search's (filters, with_payload, weight_local, ...).

            for q, hits, err in ix.search_many(["chair", "table"], k=5):
                print(q, err.message if err else [h.id for h in hits])
        """
        for _, query, hits, error in self._search_stream(queries, k, timeout_s, knobs):
            yield query, hits, error

    @overload
    def search_batch(self, queries: Iterable[Query], k: int = ...,
                     errors: Literal["raise"] = ..., timeout_s: Optional[float] = ...,
                     **knobs: Any) -> List[List[Hit]]: ...

    @overload
    def search_batch(self, queries: Iterable[Query], k: int = ..., *,
                     errors: Literal["return"], timeout_s: Optional[float] = ...,
                     **knobs: Any) -> List[Union[List[Hit], ItemError]]: ...

    def search_batch(self, queries: Iterable[Query], k: int = 10, errors: str = "raise",
                     timeout_s: Optional[float] = None, **knobs: Any) -> List[Any]:
        """Each query's Hits, in the queries' order, over one SearchStream
        (the server runs several at once): what one search per query gives.

        errors="raise" (the default): once every answer is in, a refused
        query raises its ItemError, the first in query order (item and
        position name it); errors="return": it stands in that query's place.

            top = ix.search_batch(["chair", ex.describe("q.obj")], k=3)
            print([[h.id for h in hits] for hits in top])
        """
        return in_input_order(
            ((position, hits, error) for position, _, hits, error
             in self._search_stream(queries, k, timeout_s, knobs)), errors)
