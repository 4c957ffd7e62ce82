#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The JSON Schema (docs/cinetrack-config.schema.json) and the parser agree on every file
of the config fuzz corpus and on every example of docs/CONFIG.md: both accept it or both
refuse it. The one allowed difference is a text the schema accepts and the parser refuses
for a rule that ties keys together, which the schema cannot express (its description
lists them); the parser's message must then name one of those rules.

usage: config_schema_test.py <config_check> <schema> <corpus dir> <CONFIG.md>"""
import json
import os
import re
import subprocess
import sys
import tempfile

try:
    import jsonschema
except ImportError:
    print("python3-jsonschema is missing (scripts/setup-deps.sh installs it)")
    sys.exit(77)

# What the parser says when a cross-key rule decides (sdk/config/PlannerConfig.cpp).
CROSS_KEY_MESSAGES = [
    r"config: costs.distance_range_m: min \(.*\) must be below max",
    r"config: adaptive_scale: min \(.*\) must not exceed max",
    r"config: evaluation.continuity_blend_s: must be at most tracks.horizon_s",
    r"must be at most 4294967295 per plan",
]


def examples(config_md, folder):
    text = open(config_md, encoding="utf-8").read()
    paths = []
    for i, block in enumerate(re.findall(r"```json\n(.*?)```", text, flags=re.S)):
        path = os.path.join(folder, "config_md_example_%d.json" % i)
        with open(path, "w", encoding="utf-8") as out:
            out.write(block)
        paths.append(path)
    return paths


def schema_verdict(validator, path):
    text = open(path, "rb").read().decode("utf-8", errors="replace")
    if text == "":
        return True, "an empty text is every default"
    try:
        document = json.loads(text)
    except ValueError as e:
        return False, "not JSON: %s" % e
    errors = sorted(validator.iter_errors(document), key=lambda e: list(e.path))
    return (not errors), "; ".join(e.message for e in errors[:3])


def main():
    config_check, schema_path, corpus, config_md = sys.argv[1:5]
    schema = json.load(open(schema_path, encoding="utf-8"))
    jsonschema.Draft7Validator.check_schema(schema)
    validator = jsonschema.Draft7Validator(schema)
    with tempfile.TemporaryDirectory() as folder:
        files = sorted(os.path.join(corpus, f) for f in os.listdir(corpus))
        files += examples(config_md, folder)
        if len(files) < 4:
            print("too few files to compare: %d" % len(files))
            return 1
        lines = subprocess.run([config_check] + files, check=True, capture_output=True,
                               text=True).stdout.splitlines()
        parser = {}
        for line in lines:
            verdict, rest = line.split(" ", 1)
            path, _, message = rest.partition(": ") if verdict == "error" else (rest, "", "")
            parser[path] = (verdict == "ok", message)
        failures = 0
        for path in files:
            parsed_ok, message = parser[path]
            schema_ok, why = schema_verdict(validator, path)
            name = os.path.basename(path)
            if parsed_ok == schema_ok:
                print("agree %s: %s" % (name, "accepted" if parsed_ok else "refused"))
            elif schema_ok and any(re.search(m, message) for m in CROSS_KEY_MESSAGES):
                print("agree %s: a cross-key rule refuses it (%s)" % (name, message))
            else:
                failures += 1
                print("DISAGREE %s: parser %s (%s), schema %s (%s)" %
                      (name, "accepts" if parsed_ok else "refuses", message,
                       "accepts" if schema_ok else "refuses", why))
        return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
