#!/usr/bin/env python3
"""One row per sleeper run (build/examples/sleeper): the given keys of each run's summary.json,
tab-separated, written atomically (OUT.tsv.part, then renamed). A key a summary lacks is left
empty (the bonded and the rigid-stone runs have different keys).

  /usr/bin/python3 scripts/sleeper_summary_table.py OUT.tsv KEYS RUN_DIR [RUN_DIR ...]
      KEYS  comma-separated summary keys; the first column is always the run's folder name
"""
import json
import os
import sys


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    out, keys, dirs = sys.argv[1], sys.argv[2].split(","), sys.argv[3:]
    with open(out + ".part", "w") as f:
        f.write("\t".join(["run"] + keys) + "\n")
        for d in dirs:
            with open(os.path.join(d, "summary.json")) as js:
                s = json.load(js)
            f.write("\t".join([os.path.basename(os.path.normpath(d))] + [str(s.get(k, "")) for k in keys]) + "\n")
    os.replace(out + ".part", out)
    print(out)


if __name__ == "__main__":
    main()
