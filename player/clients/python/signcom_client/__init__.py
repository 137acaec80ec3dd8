"""Client for the SignCom Player's recognizer socket (docs/protocol.md).

Blocking API: each command method sends one request line and waits for the reply with the same
request_id; events that arrive meanwhile are kept, in order, for events().
"""

from .client import Client, SignComError, ConnectionClosed, default_socket_path

__all__ = ["Client", "SignComError", "ConnectionClosed", "default_socket_path"]
__version__ = "0.1.0"
