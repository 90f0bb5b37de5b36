"""Who is at the other end of a viser connection, for the presenter key's lock-out.

The source is the TCP peer address of the websocket (``ServerConnection.remote_address`` in websockets, which
viser 1.1.1 keeps in ``server._websock_server._live_connections``). X-Forwarded-For is never used: without a
proxy that overwrites it, any client can write any address there and so escape its own lock-out.
"""
from __future__ import annotations

import ipaddress


def source_of(host) -> str:
    """A lock-out key for a peer host: an IPv4 address, or an IPv6 /64 (one machine can use every address of
    its /64 at will); IPv4-mapped IPv6 counts as IPv4. Anything else is used as it is."""
    try:
        ip = ipaddress.ip_address(str(host).split("%")[0])
    except ValueError:
        return str(host)
    if ip.version == 6:
        if ip.ipv4_mapped is not None:
            return str(ip.ipv4_mapped)
        return str(ipaddress.ip_network(f"{ip}/64", strict=False))
    return str(ip)


def remote_source(server, client_id) -> str | None:
    """The lock-out key of a connected client (None if the connection is gone or has no peer address)."""
    conn = server._websock_server._live_connections.get(client_id)  # viser 1.1.1 internals
    peer = getattr(conn, "remote_address", None) if conn is not None else None
    if not peer:
        return None
    return source_of(peer[0])
