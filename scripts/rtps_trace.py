"""Prints the RTPS traffic on loopback with timestamps: a tcpdump for DDS discovery.

Run as root inside the loopback-only network namespace (an AF_PACKET socket on lo), in the
same namespace as the participants it is to see, e.g.
    ../shared/bin/isolated sh -c 'python3 scripts/rtps_trace.py 8 > trace.txt & \
        (start the peer, then the node) ; wait'
Prints one line per submessage: CLOCK_MONOTONIC seconds, source GUID prefix (first 4
bytes, which name the vendor's participant), destination port, submessage kind, the
writer entity (SPDP, SEDP publications / subscriptions, or user) and for DATA the sequence
number; for HEARTBEAT, ACKNACK and GAP also the reader entity (`writer>reader`, `unknown`
for ENTITYID_UNKNOWN) and the sequence numbers: HEARTBEAT `first..last`, ACKNACK
`ack<BASE` and the requested ones `nack[a..b]` (none: `nack[]`, the preemptive or the
all-received form), GAP `gap START`. Plain Python, no DDS libraries; stops after SECONDS.
Its first line, `listening`, comes once the socket is bound: a caller waits for it before
starting the participants (a loaded machine's Python can take more than a second to get
there, and what went by before is not seen).
"""
import socket
import struct
import sys
import time

KINDS = {0x15: 'DATA', 0x16: 'DATA_FRAG', 0x07: 'HEARTBEAT', 0x06: 'ACKNACK', 0x08: 'GAP',
         0x09: 'INFO_TS', 0x0e: 'INFO_DST', 0x01: 'PAD', 0x0c: 'INFO_SRC'}
ENTITIES = {0x00000000: 'unknown', 0x000100c2: 'spdp_w', 0x000100c7: 'spdp_r', 0x000003c2: 'sedp_pub_w',
            0x000003c7: 'sedp_pub_r', 0x000004c2: 'sedp_sub_w', 0x000004c7: 'sedp_sub_r',
            0x000200c2: 'p2p_msg_w', 0x000200c7: 'p2p_msg_r'}


def entity(b):
    e = struct.unpack('>I', b)[0]
    return ENTITIES.get(e, 'user:%08x' % e)


def seqnum(b, le):
    high, low = struct.unpack('<iI' if le else '>iI', b)
    return (high << 32) + low


def sequence_numbers(kind, body, le):
    """The sequence numbers a HEARTBEAT, ACKNACK or GAP body carries, as text."""
    if kind == 0x07 and len(body) >= 24:
        return ' %d..%d' % (seqnum(body[8:16], le), seqnum(body[16:24], le))
    if kind == 0x06 and len(body) >= 20:
        base = seqnum(body[8:16], le)
        nbits = struct.unpack('<I' if le else '>I', body[16:20])[0]
        words = struct.unpack(('<' if le else '>') + 'I' * ((nbits + 31) // 32),
                              body[20:20 + 4 * ((nbits + 31) // 32)])
        req = [base + i for i in range(nbits) if words[i // 32] & (1 << (31 - i % 32))]
        return ' ack<%d nack[%s]' % (base, '%d..%d' % (req[0], req[-1]) if req else '')
    if kind == 0x08 and len(body) >= 16:
        return ' gap %d' % seqnum(body[8:16], le)
    return ''


def main():
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 10.0
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(0x0003))
    # a burst of discovery traffic must not overflow the socket while Python is busy
    # (SO_RCVBUFFORCE, as root, is not capped by net.core.rmem_max)
    try:
        s.setsockopt(socket.SOL_SOCKET, getattr(socket, 'SO_RCVBUFFORCE', 33), 16 << 20)
    except OSError:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 16 << 20)
    s.bind(('lo', 0))
    s.settimeout(0.2)
    print('listening', flush=True)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        try:
            pkt, addr = s.recvfrom(65535)
        except socket.timeout:
            continue
        if addr[2] == socket.PACKET_OUTGOING:
            continue  # lo shows each packet twice: as sent and as received
        t = time.monotonic()
        # Ethernet header (14) on lo, IPv4, UDP
        if len(pkt) < 42 or pkt[12:14] != b'\x08\x00' or pkt[23] != 17:
            continue
        ihl = (pkt[14] & 0x0f) * 4
        udp = 14 + ihl
        dport = struct.unpack('>H', pkt[udp + 2:udp + 4])[0]
        r = pkt[udp + 8:]
        if r[:4] != b'RTPS':
            continue
        src = r[8:12].hex()
        i = 20
        subs = []
        while i + 4 <= len(r):
            kind, flags, length = r[i], r[i + 1], r[i + 2:i + 4]
            length = struct.unpack('<H' if flags & 1 else '>H', length)[0]
            body = r[i + 4:i + 4 + length]
            name = KINDS.get(kind, 'k%02x' % kind)
            if kind in (0x15, 0x16) and len(body) >= 20:
                sn = struct.unpack('<iI' if flags & 1 else '>iI', body[12:20])
                subs.append('%s(%s #%d)' % (name, entity(body[8:12]), (sn[0] << 32) + sn[1]))
            elif kind in (0x07, 0x08, 0x06) and len(body) >= 8:
                # HEARTBEAT, GAP, ACKNACK: readerId, then the writerId it is about
                subs.append('%s(%s>%s%s)' % (name, entity(body[4:8]), entity(body[0:4]),
                                             sequence_numbers(kind, body, flags & 1)))
            elif kind not in (0x09, 0x0e, 0x01):
                subs.append(name)
            if length == 0:
                break
            i += 4 + length
        if subs:
            print('%.6f %s ->%d %s' % (t, src, dport, ' '.join(subs)), flush=True)


if __name__ == '__main__':
    main()
