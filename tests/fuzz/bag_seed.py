#!/usr/bin/env python3
"""Turns a bag folder (hrisim demo --record, hrisim run --record) into a seed of fuzz_bag.

  python3 tests/fuzz/bag_seed.py BAG OUT          # metadata.yaml and the messages, split
  python3 tests/fuzz/bag_seed.py BAG OUT --raw    # metadata.yaml and the whole .db3 file

The seed is metadata.yaml's text, then one part per message ('s' /hrisim/session, 'i'
/hrisim/inputs, 'j' /hrisim/joint_states, up to --joint-states of them) or one 'D' part with the
database's bytes, parts separated by the line "--8<--" (tests/fuzz/fuzz_bag.cpp). fuzz_bag writes
the database as bag_0.db3: record into a folder named `bag` so that metadata.yaml names it.
"""
import argparse
import pathlib
import sqlite3

SEPARATOR = b"\n--8<--\n"
TAGS = {"/hrisim/session": b"s", "/hrisim/inputs": b"i", "/hrisim/joint_states": b"j"}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag", type=pathlib.Path)
    parser.add_argument("out", type=pathlib.Path)
    parser.add_argument("--raw", action="store_true", help="the whole database as one part")
    parser.add_argument("--joint-states", type=int, default=1, help="joint states to keep (1)")
    args = parser.parse_args()
    parts = [(args.bag / "metadata.yaml").read_bytes()]
    (database,) = args.bag.glob("*.db3")
    if args.raw:
        parts.append(b"D" + database.read_bytes())
    else:
        db = sqlite3.connect(f"file:{database}?mode=ro", uri=True)
        joint_states = 0
        rows = db.execute(
            "SELECT t.name, m.data FROM messages m JOIN topics t ON m.topic_id = t.id ORDER BY m.id")
        for name, data in rows:
            if name not in TAGS:
                continue
            if name == "/hrisim/joint_states":
                joint_states += 1
                if joint_states > args.joint_states:
                    continue
            parts.append(TAGS[name] + bytes(data))
    args.out.write_bytes(SEPARATOR.join(parts))


if __name__ == "__main__":
    main()
