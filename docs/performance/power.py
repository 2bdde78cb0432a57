#!/usr/bin/env python3
"""Power of `arlequin model-check compare` against a systematic bias.

Shifts the scores of every non-constant cell of the NEW sample (an additive shift on one mission,
or a scaling of every score), writes the shifted sample to a temporary file and runs
`ARLEQUIN model-check compare OLD SHIFTED` for each shift, printing the verdict.

usage: docs/performance/power.py ARLEQUIN OLD.json NEW.json
"""
import json
import subprocess
import sys
import tempfile

SHIFTS = [
    ("+0.005 on AGGREGATION-XOR", "aggregation-xor", 0.005, 1.0),
    ("+0.01 on AGGREGATION-XOR", "aggregation-xor", 0.01, 1.0),
    ("+0.1 on FORAGING", "foraging", 0.1, 1.0),
    ("+0.2 on FORAGING", "foraging", 0.2, 1.0),
    ("x1.05 on both", None, 0.0, 1.05),
    ("x1.06 on both", None, 0.0, 1.06),
]


def main():
    binary, old, new = sys.argv[1:4]
    base = json.load(open(new))
    for label, mission, add, scale in SHIFTS:
        sample = json.loads(json.dumps(base))
        for cell in sample["cells"]:
            if len(set(cell["scores"])) > 1 and mission in (None, cell["mission"]):
                cell["scores"] = [s * scale + add for s in cell["scores"]]
        with tempfile.NamedTemporaryFile("w", suffix=".json") as f:
            json.dump(sample, f)
            f.flush()
            out = subprocess.run([binary, "model-check", "compare", old, f.name],
                                 capture_output=True, text=True).stdout.strip().splitlines()
        print(f"{label}: {out[1]}; {out[-1]}")


if __name__ == "__main__":
    main()
