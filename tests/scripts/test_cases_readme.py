#!/usr/bin/env python3
"""cases/README.md's key reference must be what `jetsph keys` prints (the schema the readers
record), so the documentation cannot drift from the code; and every scene in cases/ must pass
`jetsph check`."""
import glob
import os
import subprocess
import sys

source = os.environ["JETSPH_SOURCE_DIR"]
binary = os.environ["JETSPH_BINARY"]
failures = []
keys = subprocess.run([binary, "keys"], capture_output=True, text=True, check=True).stdout.strip()
readme = open(os.path.join(source, "cases", "README.md"), encoding="utf-8").read()
begin, end = "<!-- keys:begin -->", "<!-- keys:end -->"
if begin not in readme or end not in readme:
    failures.append("cases/README.md lacks the keys:begin/keys:end markers")
else:
    doc = readme.split(begin, 1)[1].split(end, 1)[0].strip()
    if doc != keys:
        failures.append("cases/README.md key table differs from `jetsph keys`; regenerate it with "
                        "tools/update_cases_readme.sh")
scenes = [p for p in glob.glob(os.path.join(source, "cases", "**", "*.toml"), recursive=True)]
for scene in scenes:
    p = subprocess.run([binary, "check", scene], capture_output=True, text=True)
    if p.returncode != 0:
        failures.append(f"{scene}: {p.stderr.strip()}")
for f in failures:
    print("FAIL:", f)
print(f"{len(scenes) + 1 - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
