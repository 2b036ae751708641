"""The channel every client shares: TLS, bearer tokens, message limits."""
from __future__ import annotations

import os
from typing import Any, Optional, TypeVar

import grpc  # Debian: python3-grpcio

MAX_MESSAGE = 512 << 20

TOKEN_ENV = "RADISH_TOKEN"

_C = TypeVar("_C", bound="_Client")


class _CallDetails(grpc.ClientCallDetails):
    def __init__(self, details: Any, metadata: Any) -> None:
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

    def __init__(self, token: str) -> None:
        self._header = ("authorization", "Bearer " + token)

    def _with_token(self, details: Any) -> _CallDetails:
        return _CallDetails(details, list(details.metadata or []) + [self._header])

    def intercept_unary_unary(self, continuation: Any, details: Any, request: Any) -> Any:
        return continuation(self._with_token(details), request)

    def intercept_unary_stream(self, continuation: Any, details: Any, request: Any) -> Any:
        return continuation(self._with_token(details), request)

    def intercept_stream_unary(self, continuation: Any, details: Any, requests: Any) -> Any:
        return continuation(self._with_token(details), requests)

    def intercept_stream_stream(self, continuation: Any, details: Any, requests: Any) -> Any:
        return continuation(self._with_token(details), requests)


class _Client:
    """A channel with radish's message limits, a deadline for every call, and
    the context-manager protocol.

    TLS when root_certificates (the server's CA, PEM bytes) is given, with a
    client certificate when private_key and certificate_chain are too;
    server_name overrides the name checked against the server's certificate.
    token (default: $RADISH_TOKEN) goes with every call as a bearer token.
    """

    def __init__(self, address: str, timeout_s: float, stub_class: Any,
                 root_certificates: Optional[bytes] = None,
                 private_key: Optional[bytes] = None,
                 certificate_chain: Optional[bytes] = None,
                 server_name: Optional[str] = None,
                 token: Optional[str] = None) -> None:
        options: list = [("grpc.max_send_message_length", MAX_MESSAGE),
                   ("grpc.max_receive_message_length", MAX_MESSAGE)]
        if (private_key is None) != (certificate_chain is None):
            raise ValueError("private_key and certificate_chain go together")
        if root_certificates is None:
            if private_key is not None or server_name is not None:
                raise ValueError("a client certificate and server_name need "
                                 "root_certificates (TLS)")
            self._channel: grpc.Channel = grpc.insecure_channel(address, options=options)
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

    def __enter__(self: _C) -> _C:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Closes the channel; calls in flight are cancelled."""
        self._channel.close()
