"""Errors: one item's failure in a stream, and the reason a call was refused."""
from __future__ import annotations

from typing import Any, Dict, Iterable, List, Optional, Tuple, Union

import grpc  # Debian: python3-grpcio

from radish_client._proto.radish.v1 import error_reason_pb2, item_error_pb2

_STATUS_OF_CODE = {s.value[0]: s for s in grpc.StatusCode}


class ItemError(Exception):
    """The failure of one item of a stream (radish.v1.ItemError); the
    stream itself went on. An exception, so a batch call can raise it.

    code: a grpc.StatusCode; message: for people; reason: a
    radish.v1.ErrorReason value (error_reason_pb2.IDENTITY_MISMATCH, ...;
    REASON_UNSPECIFIED when none applies): act on code and reason, never on
    the message. item: the input it belongs to (a path, an id, a query) and
    position its place in the input, where the call knows them.

        for path, d, err in ex.describe_many(paths):
            if err is not None and err.code == grpc.StatusCode.INVALID_ARGUMENT:
                print(path, "is not a mesh:", err.message)
    """

    def __init__(self, code: grpc.StatusCode, message: str,
                 reason: int = error_reason_pb2.REASON_UNSPECIFIED,
                 item: Any = None, position: Optional[int] = None) -> None:
        super().__init__("%s: %s" % (code.name, message))
        self.code = code
        self.message = message
        self.reason = reason
        self.item = item
        self.position = position

    @staticmethod
    def from_proto(e: item_error_pb2.ItemError, item: Any = None,
                   position: Optional[int] = None) -> "ItemError":
        """The ItemError of a radish.v1.ItemError."""
        code = _STATUS_OF_CODE.get(e.code, grpc.StatusCode.UNKNOWN)
        return ItemError(code, e.message, e.reason, item=item, position=position)

    def __repr__(self) -> str:
        return "ItemError(%s, %r, reason=%s, item=%r)" % (
            self.code.name, self.message, error_reason_pb2.ErrorReason.Name(self.reason)
            if self.reason in error_reason_pb2.ErrorReason.values() else self.reason,
            self.item)


def error_reason(error: Union[grpc.RpcError, ItemError, item_error_pb2.ItemError]) -> int:
    """The radish.v1.ErrorReason of a failed call or of an item's error.

    error: a grpc.RpcError (the reason is in its grpc-status-details-bin
    trailer, a RpcStatus holding an ErrorDetail) or an ItemError. Returns
    error_reason_pb2.REASON_UNSPECIFIED when it has none. Act on the reason
    (e.g. IDENTITY_MISMATCH: the index holds descriptors of other
    parameters), never on the message:

        try:
            hits = list(ix.search(record=d))
        except grpc.RpcError as e:
            if error_reason(e) == error_reason_pb2.IDENTITY_MISMATCH: ...
    """
    if not isinstance(error, grpc.RpcError):
        return int(error.reason)
    trailers = error.trailing_metadata() if hasattr(error, "trailing_metadata") else None
    for key, value in trailers or ():
        if key != "grpc-status-details-bin":
            continue
        for packed in error_reason_pb2.RpcStatus.FromString(value).details:
            detail = error_reason_pb2.ErrorDetail()
            if packed.Unpack(detail):
                return int(detail.reason)
    return error_reason_pb2.REASON_UNSPECIFIED


def in_input_order(answers: Iterable[Tuple[int, Any, Optional[ItemError]]],
                   errors: str) -> List[Any]:
    """The answers of a batch call, (position, value, error) in any order,
    as one list in input order: each value, or its ItemError. With
    errors="raise" the first error in input order is raised once all are in.
    """
    if errors not in ("raise", "return"):
        raise ValueError("errors must be raise or return, not %r" % (errors,))
    by_position: Dict[int, Any] = {}
    for position, value, error in answers:
        by_position[position] = error if error is not None else value
    ordered = [by_position[i] for i in range(len(by_position))]
    if errors == "raise":
        for answer in ordered:
            if isinstance(answer, ItemError):
                raise answer
    return ordered
