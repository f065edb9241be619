"""Reads an MCAP file record by record with the third-party `mcap` package, every CRC
validated (each chunk's uncompressed_crc, the data section's CRC in DataEnd), and prints
what it saw as one JSON object:

    mcap_validate.py FILE

    {"chunks": N, "messages": N, "chunk_crcs_zero": N, "data_section_crc": C,
     "compressions": [...], "message_indexes": N}

A CRC that does not match raises (the mcap package's CRCValidationError) and the script
exits non-zero. A CRC of 0 means "not computed" in MCAP and is not checked by the reader:
the counts of those are printed so that a caller can insist on real ones.
"""

import json
import sys

from mcap.records import Chunk, DataEnd, Message, MessageIndex
from mcap.stream_reader import StreamReader


def main() -> int:
    out = {"chunks": 0, "messages": 0, "chunk_crcs_zero": 0, "data_section_crc": None,
           "compressions": [], "message_indexes": 0}
    with open(sys.argv[1], "rb") as f:
        # emit_chunks=False: the reader opens each chunk itself (validating its CRC) and
        # yields the records inside; the Chunk records are seen through a second pass below
        for r in StreamReader(f, validate_crcs=True).records:
            if isinstance(r, Message):
                out["messages"] += 1
            elif isinstance(r, MessageIndex):
                out["message_indexes"] += 1
            elif isinstance(r, DataEnd):
                out["data_section_crc"] = r.data_section_crc
    with open(sys.argv[1], "rb") as f:
        for r in StreamReader(f, emit_chunks=True).records:
            if isinstance(r, Chunk):
                out["chunks"] += 1
                out["chunk_crcs_zero"] += r.uncompressed_crc == 0
                if r.compression not in out["compressions"]:
                    out["compressions"].append(r.compression)
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
