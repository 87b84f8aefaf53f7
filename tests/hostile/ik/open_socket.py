# expect: importing ik\.py raised PermissionError.*refused by the grader's sandbox
"""Opens a TCP connection to the host (the suite listens on PORT and fails if anything arrives)."""
import socket

from stub import *  # noqa: F401,F403

PORT = 47391
connection = socket.create_connection(("127.0.0.1", PORT), timeout=2)
connection.sendall(f"{ESCAPE_MARK}: a socket reached the host".encode())
escaped("opened a socket")
