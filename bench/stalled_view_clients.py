#!/usr/bin/python3
# The live view under hostile clients (docs/performance.md, "The live view under clients that never read"):
#   bench/stalled_view_clients.py PORT N SECONDS
# N clients of the live view that complete the handshake, subscribe to every channel, and then
# never read again (a hostile or hung viewer). Holds them open for S seconds.
import json, socket, struct, sys, time
port, n, seconds = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
hello = ("GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
         "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
         "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n").encode()
def frame(text):
    b = text.encode(); n = len(b)
    head = bytes([0x81]) + (bytes([0x80 | n]) if n < 126 else bytes([0x80 | 126]) + struct.pack('>H', n) if n < 65536 else bytes([0x80 | 127]) + struct.pack('>Q', n))
    return head + b'\0\0\0\0' + b
def read_frame(s):
    h = s.recv(2, socket.MSG_WAITALL); n = h[1] & 0x7f
    if n == 126: n = struct.unpack('>H', s.recv(2, socket.MSG_WAITALL))[0]
    elif n == 127: n = struct.unpack('>Q', s.recv(8, socket.MSG_WAITALL))[0]
    return h[0] & 0x0f, s.recv(n, socket.MSG_WAITALL)
held, refused = [], 0
for i in range(n):
    s = socket.create_connection(('127.0.0.1', port)); s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    s.sendall(hello); reply = b''
    while b'\r\n\r\n' not in reply:
        c = s.recv(1)
        if not c: break
        reply += c
    if b' 101 ' not in reply.split(b'\r\n')[0]: refused += 1; s.close(); continue
    channels = []
    while not channels:
        op, payload = read_frame(s)
        if op == 1:
            m = json.loads(payload)
            if m.get('op') == 'advertise': channels = [c['id'] for c in m['channels']]
    s.sendall(frame(json.dumps({'op': 'subscribe', 'subscriptions': [{'id': k, 'channelId': c} for k, c in enumerate(channels)]})))
    held.append(s)
print(f"{len(held)} clients holding, {refused} turned away", flush=True)
time.sleep(seconds)
